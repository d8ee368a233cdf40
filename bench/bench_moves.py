"""The move generator, ours against its first version, side by side (issue 4, Table I speed).

generate_moves is the controllers' hot path (every decision, every node of the exact last-steps
search, every fold check). Its first version (planner.navigation.moves.reference_generate_moves, kept as
the tests' oracle) looked up the world cells of every candidate's collision cloud in the grid;
ours looks the grid up once around the fixed cell (OccupancyGrid.near) and indexes that with the
cloud table's local cells, makes world cells only for the clouds asked for, and builds the
states after the moves in one pass. Both run here on the same states, in one process, and the
results are checked equal.

States: metamodules of each type standing on the floor of Table I's world (the cube16 goal's
cells in place as structure), in random poses whose cells are free, seeded.

    .venv/bin/python bench/bench_moves.py [--states 300]
"""

from __future__ import annotations

import argparse
import os
import pathlib
import sys
import time

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))

from planner.geometry.configurations import config_table  # noqa: E402
from planner.geometry.lattice import ROTATIONS  # noqa: E402
from planner.geometry.metamodule import TYPE_NAMES  # noqa: E402
from planner.io.templates import load_template  # noqa: E402
from planner.navigation.moves import (  # noqa: E402
    END_FACE,
    MetamoduleState,
    generate_moves,
    landing_cells,
    reference_generate_moves,
    reference_landing_cells,
)
from planner.navigation.occupancy import OccupancyGrid  # noqa: E402


def _world() -> OccupancyGrid:
    _, cells = load_template("cube16")
    cells = np.asarray(cells, dtype=np.int64)
    grid = OccupancyGrid.around(np.concatenate([cells, [[-24, 0, 0], [-24, 10, 0]]]), 8, 14)
    lo, hi = grid.lo, grid.lo + grid.shape
    grid.set_floor(int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1]))
    grid.add(cells, dockable=True)
    return grid


def _states(type_name: str, grid: OccupancyGrid, n: int, rng) -> list[MetamoduleState]:
    table = config_table(type_name)
    out = []
    while len(out) < n:
        end = int(rng.integers(2))
        rots = [r for r in range(24) if (ROTATIONS[r] @ END_FACE[end] == (0, 0, -1)).all()]
        rot = int(rng.choice(rots))
        cell = rng.integers(grid.lo + (4, 4, 0), grid.lo + grid.shape - (4, 4, 0)) * (1, 1, 0)
        s = MetamoduleState(type_name, int(rng.integers(1296)), end, rot, tuple(cell.tolist()))
        if (table.cells[end][s.config] @ ROTATIONS[rot].T)[:, 2].min() < 0:
            continue
        if not grid.blocked(s.cells()).any():
            out.append(s)
    return out


def _time(fn, states, repeat: int = 3) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for s in states:
            fn(s)
        best = min(best, time.perf_counter() - t0)
    return best / len(states) * 1e6


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--states", type=int, default=300)
    a = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    grid = _world()
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; microseconds per call")
    print(f"{'type':5} {'call':34} {'first version':>14} {'ours':>8} {'speed-up':>9}")
    for t in TYPE_NAMES:
        states = _states(t, grid, a.states, rng)
        for s in states:  # warm the per-configuration caches, and check equality
            m = generate_moves(s, grid)
            ref = reference_generate_moves(s, grid)
            assert np.array_equal(m.target, ref[0]) and np.array_equal(m.cloud_cells, ref[5])
            assert np.array_equal(landing_cells(s, grid), reference_landing_cells(s, grid))
            generate_moves(s, grid, require_landing=False)
            reference_generate_moves(s, grid, require_landing=False)

        def new_step(s):
            m = generate_moves(s, grid)
            [m.state(i) for i in range(len(m))]

        def old_step(s):
            m = reference_generate_moves(s, grid)
            [
                MetamoduleState(s.type_name, int(b), s.fixed_end, s.rot, s.cell).swapped()
                for b in m[0]
            ]

        rows = [
            ("steps + states after", old_step, new_step),
            (
                "turns (require_landing=False)",
                lambda s: reference_generate_moves(s, grid, require_landing=False),
                lambda s: generate_moves(s, grid, require_landing=False),
            ),
            ("landing_cells (look-ahead)", lambda s: reference_landing_cells(s, grid),
             lambda s: landing_cells(s, grid)),
        ]  # fmt: skip
        for name, old, new in rows:
            t_old, t_new = _time(old, states), _time(new, states)
            print(f"{t:5} {name:34} {t_old:14.0f} {t_new:8.0f} {t_old / t_new:8.1f}x", flush=True)
    print(f"load average {os.getloadavg()[0]:.1f} after")


if __name__ == "__main__":
    main()
