"""Lattice world at scale (issue 22): rooms of 64, 256 and 1,024 metamodules building every piece
at once from storage (planner.adaptive.run_room), wall time with preparation (recipes and approach
maps, from an empty ROOMBOTS_CACHE unless `--warm`), CPU time per simulated second and its growth
exponent in N; each size also as a ``FIG`` line for bench/run_all.py's summary.

A room holds pieces of templates (table, chair, stool, cube16 in turn) in rows, MIN_GAP + 2
cells apart, in front of a storage area with a slot for every metamodule. Rooms of up to 16
pieces are written as roombots-room files (`--out`, default /tmp/roombots-scale) and read back
through planner.io.room_format; a bigger room (1,024 metamodules take more pieces than the format's
16) is built the same way in memory.

    .venv/bin/python bench/bench_scale.py [--sizes 64,256,1024] [--seeds 0,1,2,3,4] [--warm]
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import pathlib
import resource
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

CYCLE = ("table", "chair", "stool", "cube16", "stool", "cube16")
"""Pieces in turn (48 metamodules a cycle); the rest in tables and cube16 stools."""
GAP = 4
"""Free cells between pieces (the room's MIN_GAP is 2; 4 leaves a lane both ways)."""


@functools.cache
def _footprint(name: str) -> tuple[int, int, int]:
    from planner.io.templates import load_template

    _, cells = load_template(name)
    c = np.asarray(cells)
    return int(np.ptp(c[:, 0])) + 1, int(np.ptp(c[:, 1])) + 1, len(c) // 4


def room_json(n: int, type_name: str = "SRZ") -> dict:
    """A roombots-room object whose pieces take exactly ``n`` metamodules (a multiple of 4:
    CYCLE in turn, then tables and cube16 stools) and whose storage has a slot for each."""
    if n <= 0 or n % 4:
        raise ValueError(f"--sizes: {n} is not a positive multiple of 4")
    names: list[str] = []
    left = n
    while left >= 48:
        names += CYCLE
        left -= 48
    names += ["table"] * (left // 16) + ["cube16"] * (left % 16 // 4)
    pieces = [(name, *_footprint(name)[:2]) for name in names]
    row = max(8, int(np.ceil(np.sqrt(len(pieces)))))
    width = 0
    placed = []
    j = 0
    for r in range(0, len(pieces), row):
        i, depth = 1, 0
        for name, w, d in pieces[r : r + row]:
            placed.append((name, i, j, d))
            i += w + GAP
            depth = max(depth, d)
        width = max(width, i)
        j += depth + GAP
    slots_per_row = max(width, 24) // 3
    storage_rows = -(-n // slots_per_row)
    storage_j = storage_rows * 3
    pieces_j0 = storage_j + GAP
    floor_j = pieces_j0 + j
    out = {
        "format": "roombots-room",
        "version": 1,
        "name": f"scale {n}",
        "type": type_name,
        "floor": {"min": [0, 0], "max": [max(width, 24), floor_j]},
        "walls": [],
        "obstacles": [],
        "storage": {"min": [0, 0], "max": [slots_per_row * 3, storage_j]},
        "pieces": [
            {
                "name": f"{name}{q}",
                "design": {"template": name},
                "at": [i, pieces_j0 + jj],
                "yaw": 0,
            }
            for q, (name, i, jj, _) in enumerate(placed)
        ],
    }
    return out


def load_scale_room(n: int, out: pathlib.Path):
    """The room of ``n`` metamodules, through a room file where the format allows."""
    from planner.io.room_format import load_room, room_from_json

    obj = room_json(n)
    if len(obj["pieces"]) <= 16:
        out.mkdir(parents=True, exist_ok=True)
        path = out / f"scale_{n}.json"
        path.write_text(json.dumps(obj, indent=1))
        return load_room(path), str(path)
    pieces = obj["pieces"]
    obj["pieces"] = pieces[:16]
    small = room_from_json(obj)
    import dataclasses

    from planner.adaptive.room import PlacedPiece, place_cells
    from planner.io.templates import load_template

    more = []
    for p in pieces[16:]:
        _, cells = load_template(p["design"]["template"])
        placed = tuple(sorted(place_cells(cells, tuple(p["at"]), 0)))
        more.append(
            PlacedPiece(
                name=p["name"],
                source=f"template:{p['design']['template']}",
                design=p["design"],
                at=tuple(p["at"]),
                yaw=0,
                cells=placed,
            )
        )
    return dataclasses.replace(small, pieces=small.pieces + tuple(more)), "(in memory)"


def run_size(n: int, seed: int, out: pathlib.Path) -> dict:
    from planner.adaptive import piece_recipes, run_room
    from planner.worlds.prepare import prepare_room

    t0 = time.perf_counter()
    c0 = time.process_time()
    room, where = load_scale_room(n, out)
    # the distinct designs' maps on both cores, then the pieces' recipes read them
    prepare_room(room, workers=2)
    recipes = piece_recipes(room)
    prep = time.perf_counter() - t0
    t1 = time.perf_counter()
    c1 = time.process_time()
    r = run_room(room, "reserve", seed, recipes=recipes)
    run_wall = time.perf_counter() - t1
    run_cpu = time.process_time() - c1
    res = r.result
    filled = sum(p["seeds_filled"] for p in r.fields["pieces"].values())
    seeds = sum(p["seeds"] for p in r.fields["pieces"].values())
    cpu_children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return {
        "n": n,
        "prep_pool_cpu_s": cpu_children.ru_utime + cpu_children.ru_stime,
        "seed": seed,
        "room": where,
        "pieces": len(room.pieces),
        "prep_s": prep,
        "wall_s": time.perf_counter() - t0,
        "run_wall_s": run_wall,
        "run_cpu_s": run_cpu,
        "cpu_s": time.process_time() - c0,
        "sim_s": res.sim_time_s,
        "moves": res.moves_total,
        "filled": filled,
        "seeds": seeds,
        "success": bool(res.success),
        "collisions": res.collisions,
    }


def growth_exponent(rows: list[dict]) -> float:
    """Slope of log(run CPU per simulated second) against log N (needs two sizes)."""
    n = np.array([r["n"] for r in rows], float)
    cost = np.array([r["run_cpu_s"] / max(r["sim_s"], 1e-9) for r in rows])
    return float(np.polyfit(np.log(n), np.log(cost), 1)[0])


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--sizes", default="64,256,1024")
    ap.add_argument("--seeds", default="0", help="comma separated")
    ap.add_argument("--warm", action="store_true", help="use ROOMBOTS_CACHE as it is")
    ap.add_argument("--out", default="/tmp/roombots-scale", help="room files and rows.json")
    a = ap.parse_args(argv)
    if not a.warm:
        os.environ["ROOMBOTS_CACHE"] = tempfile.mkdtemp(prefix="rb-scale-cache-")
    out = pathlib.Path(a.out)
    rows = []
    print(
        f"{'N':>5} {'seed':>4} {'pieces':>6} {'prep s':>7} {'wall s':>8} {'cpu/sim s':>9} "
        f"{'sim s':>7} {'moves':>7} {'filled':>9} {'coll':>4}  "
        f"(load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)",
        flush=True,
    )
    for n in [int(v) for v in a.sizes.split(",") if v]:
        for s in [int(v) for v in a.seeds.split(",") if v]:
            r = run_size(n, s, out)
            rows.append(r)
            print(
                f"{n:>5} {s:>4} {r['pieces']:>6} {r['prep_s']:>7.1f} {r['wall_s']:>8.1f} "
                f"{r['run_cpu_s'] / max(r['sim_s'], 1e-9):>9.4f} {r['sim_s']:>7.0f} "
                f"{r['moves']:>7} {r['filled']:>4}/{r['seeds']:<4} {r['collisions']:>4}",
                flush=True,
            )
            print(
                f"FIG lattice {n} seed {s:<10} {'warm' if a.warm else 'cold'} {r['wall_s']:8.1f} s "
                f"wall (prep {r['prep_s']:.1f} s), {r['filled']}/{r['seeds']} seeds filled"
                + (" (target 1,024: < 600 s, >= 99 %)" if n == 1024 else ""),
                flush=True,
            )
    out.mkdir(parents=True, exist_ok=True)
    (out / "rows.json").write_text(json.dumps(rows, indent=1))
    if len({r["n"] for r in rows}) >= 2:
        print(
            f"FIG lattice growth exponent  run CPU per simulated second ~ "
            f"N^{growth_exponent(rows):.2f} (N log N over 64..1024 ~ N^1.15)"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
