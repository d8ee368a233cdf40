"""Benchmark of the kinematic core (issue 2): cloud table build and load, move generation.

Prints: time to build the whole table for the four types (both fixed ends, 2 processes), time
to load it from the cache, and move-generator calls and moves per second for one metamodule
on a connector floor, beside the obvious per-target loop as a baseline.
"""

from __future__ import annotations

import os
import pathlib
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))


def main() -> None:
    tmp = tempfile.mkdtemp(prefix="roombots-bench-")
    os.environ["ROOMBOTS_CACHE"] = tmp
    from planner.geometry import clouds
    from planner.geometry.metamodule import TYPE_NAMES

    t0 = time.perf_counter()
    clouds.build_tables(TYPE_NAMES, workers=2)
    build = time.perf_counter() - t0
    t0 = time.perf_counter()
    tables = [clouds.cloud_table(t) for t in TYPE_NAMES]  # built above: this only loads
    load = time.perf_counter() - t0
    rows = sum(len(t.self_hit[0]) + len(t.self_hit[1]) for t in tables)
    size_mb = sum(f.stat().st_size for f in pathlib.Path(tmp).rglob("*.npy")) / 1e6
    print(f"cloud table, 4 types x 2 ends: {rows} rows, {size_mb:.0f} MB on disk")
    print(f"  build: {build:6.2f} s   (target < 60 s)")
    print(f"  load : {load * 1000:6.1f} ms  (target < 1 s)")

    from planner.geometry.kinematics import FOOT
    from planner.navigation.moves import (
        MetamoduleState,
        generate_moves,
        self_collides,
        transition_cloud,
    )
    from planner.navigation.occupancy import OccupancyGrid

    grid = OccupancyGrid((-20, -20, 0), (40, 40, 12))
    grid.set_floor(-20, -20, 20, 20)
    start = MetamoduleState("SRZ", 84, FOOT, 6, (0, 0, 0))  # a U standing on the floor
    moves = generate_moves(start, grid)
    n = 0
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < 2.0:
        generate_moves(start, grid)
        n += 1
    per_call = (time.perf_counter() - t0) / n

    def baseline() -> int:
        found = 0
        for b in range(1296):
            if b == start.config or self_collides(start, b):
                continue
            after = MetamoduleState("SRZ", b, FOOT, start.rot, start.cell)
            if not grid.is_connector(after.free_cell()[None], after.free_face()[None])[0]:
                continue
            found += not grid.blocked(transition_cloud(start, b)).any()
        return found

    t0 = time.perf_counter()
    assert baseline() == len(moves)
    base = time.perf_counter() - t0
    print(f"move generation, one SRZ metamodule on the floor: {len(moves)} moves")
    print(
        f"  ours    : {per_call * 1e3:7.3f} ms/call, {len(moves) / per_call:9.0f} moves/s (target < 1 ms)"
    )
    print(f"  baseline: {base * 1e3:7.3f} ms/call (per-target loop), ratio {base / per_call:.0f}x")


if __name__ == "__main__":
    main()
