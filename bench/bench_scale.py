"""Lattice world at scale (issue 22): rooms of 64, 256 and 1,024 metamodules building every piece
at once from storage (planner.adaptive.run_room), wall time with preparation (recipes and approach
maps, from an empty ROOMBOTS_CACHE unless `--warm`), CPU time per simulated second and its growth
exponent in N; each size also as a ``FIG`` line for bench/run_all.py's summary.

A room holds pieces of templates (table, chair, stool, cube16 in turn), MIN_GAP + 2 cells
apart, and a storage area with a slot for every metamodule, laid out one of two ways:

- ``strip`` (the default): a storage strip along the room's length with a row of pieces on
  each side of it. The room grows in length with N, so the walk from a slot to its piece and
  the crowd on the way stay as they are: a home's rooms each have their furniture near where
  the modules are kept.
- ``grid``: the pieces in a square grid behind a storage block in front of it. The walk and
  the queue out of storage grow with the square root of N (the farthest pieces of the 1,024
  room lie some 180 cells from the back of the storage).

Rooms of up to 16 pieces on a floor the format allows are written as roombots-room files
(`--out`, default /tmp/roombots-scale) and read back through planner.io.room_format; a bigger
room (1,024 metamodules take more pieces than the format's 16) is built the same way in memory.

    .venv/bin/python bench/bench_scale.py [--sizes 64,256,1024] [--seeds 0,1,2,3,4] [--warm]
        [--layout strip|grid]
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


def _piece_names(n: int) -> list[str]:
    """Pieces that take exactly ``n`` metamodules (a multiple of 4): CYCLE in turn, then
    tables and cube16 stools."""
    if n <= 0 or n % 4:
        raise ValueError(f"--sizes: {n} is not a positive multiple of 4")
    names: list[str] = []
    left = n
    while left >= 48:
        names += CYCLE
        left -= 48
    return names + ["table"] * (left // 16) + ["cube16"] * (left % 16 // 4)


def _room(n: int, type_name: str, floor, storage, placed) -> dict:
    return {
        "format": "roombots-room",
        "version": 1,
        "name": f"scale {n}",
        "type": type_name,
        "floor": {"min": [0, 0], "max": list(floor)},
        "walls": [],
        "obstacles": [],
        "storage": {"min": list(storage[:2]), "max": list(storage[2:])},
        "pieces": [
            {"name": f"{name}{q}", "design": {"template": name}, "at": [i, j], "yaw": 0}
            for q, (name, i, j) in enumerate(placed)
        ],
    }


def strip_room_json(n: int, type_name: str = "SRZ") -> dict:
    """The ``strip`` layout: a storage strip with a slot for each of ``n`` metamodules along the
    room, half the pieces in a row on one side of it, half on the other."""
    pieces = [(name, *_footprint(name)[:2]) for name in _piece_names(n)]
    rows = [pieces[0::2], pieces[1::2]]
    width = max(24, max(sum(w + GAP for _, w, _ in row) + GAP for row in rows))
    slots_per_row = width // 3
    storage_depth = -(-n // slots_per_row) * 3
    near_depth = max((d for _, _, d in rows[1]), default=0)
    far_depth = max(d for _, _, d in rows[0])
    storage_j = GAP + near_depth + GAP  # a lane behind each row as in front of it
    pieces_j = storage_j + storage_depth + GAP
    placed = []
    for row, j_of in ((rows[1], lambda d: storage_j - GAP - d), (rows[0], lambda d: pieces_j)):
        i = GAP  # a lane at each end of the room too
        for name, w, d in row:
            placed.append((name, i, j_of(d)))
            i += w + GAP
    floor = (width, pieces_j + far_depth + GAP)
    storage = (0, storage_j, slots_per_row * 3, storage_j + storage_depth)
    return _room(n, type_name, floor, storage, placed)


def room_json(n: int, type_name: str = "SRZ") -> dict:
    """The ``grid`` layout: a roombots-room object whose pieces take exactly ``n`` metamodules
    in a square grid of rows behind a storage block with a slot for each."""
    pieces = [(name, *_footprint(name)[:2]) for name in _piece_names(n)]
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
    floor = (max(width, 24), pieces_j0 + j)
    storage = (0, 0, slots_per_row * 3, storage_j)
    return _room(n, type_name, floor, storage, [(m, i, pieces_j0 + jj) for m, i, jj, _ in placed])


LAYOUTS = {"strip": strip_room_json, "grid": room_json}


def load_scale_room(n: int, out: pathlib.Path, layout: str = "strip"):
    """The room of ``n`` metamodules, through a room file where the format allows."""
    from planner.io.room_format import MAX_FLOOR, MAX_PIECES, load_room

    obj = LAYOUTS[layout](n)
    if len(obj["pieces"]) <= MAX_PIECES and max(obj["floor"]["max"]) <= MAX_FLOOR:
        out.mkdir(parents=True, exist_ok=True)
        path = out / f"scale_{n}.json"
        path.write_text(json.dumps(obj, indent=1))
        return load_room(path), str(path)
    # beyond the format's limits: the same room in memory, checked as a loaded one is
    from planner.adaptive.room import PlacedPiece, Room, check_room, place_cells
    from planner.io.templates import load_template

    pieces = []
    for p in obj["pieces"]:
        _, cells = load_template(p["design"]["template"])
        pieces.append(
            PlacedPiece(
                name=p["name"],
                source=f"template:{p['design']['template']}",
                design=p["design"],
                at=tuple(p["at"]),
                yaw=0,
                cells=tuple(sorted(place_cells(cells, tuple(p["at"]), 0))),
            )
        )
    rect = lambda r: (*r["min"], *r["max"])  # noqa: E731
    room = Room(
        obj["name"], obj["type"], rect(obj["floor"]), (), (), rect(obj["storage"]), tuple(pieces)
    )
    check_room(room)
    return room, "(in memory)"


def run_size(n: int, seed: int, out: pathlib.Path, layout: str = "strip") -> dict:
    from planner.adaptive import piece_recipes, run_room
    from planner.worlds.prepare import prepare_room

    t0 = time.perf_counter()
    c0 = time.process_time()
    room, where = load_scale_room(n, out, layout)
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
        "layout": layout,
        "floor": list(room.floor),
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
        "deadlock": res.deadlock,
        "unfinished": [name for name, p in r.fields["pieces"].items() if not p["success"]],
    }


def growth_exponent(rows: list[dict]) -> float:
    """Slope of log(run CPU per simulated second) against log N (needs two sizes)."""
    n = np.array([r["n"] for r in rows], float)
    cost = np.array([r["run_cpu_s"] / max(r["sim_s"], 1e-9) for r in rows])
    return float(np.polyfit(np.log(n), np.log(cost), 1)[0])


def n_log_n(lo: int, hi: int) -> float:
    """The exponent that N log N grows with from N = lo to hi."""
    return float(np.log(hi * np.log(hi) / (lo * np.log(lo))) / np.log(hi / lo))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--sizes", default="64,256,1024")
    ap.add_argument("--seeds", default="0", help="comma separated")
    ap.add_argument("--warm", action="store_true", help="use ROOMBOTS_CACHE as it is")
    ap.add_argument("--out", default="/tmp/roombots-scale", help="room files and rows.json")
    ap.add_argument("--layout", choices=sorted(LAYOUTS), default="strip", help="(strip)")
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
            r = run_size(n, s, out, a.layout)
            rows.append(r)
            print(
                f"{n:>5} {s:>4} {r['pieces']:>6} {r['prep_s']:>7.1f} {r['wall_s']:>8.1f} "
                f"{r['run_cpu_s'] / max(r['sim_s'], 1e-9):>9.4f} {r['sim_s']:>7.0f} "
                f"{r['moves']:>7} {r['filled']:>4}/{r['seeds']:<4} {r['collisions']:>4}"
                + (f"  {r['deadlock']} ({', '.join(r['unfinished'])})" if r["deadlock"] else ""),
                flush=True,
            )
            print(
                f"FIG lattice {a.layout} {n} seed {s:<4} {'warm' if a.warm else 'cold'} {r['wall_s']:8.1f} s "
                f"wall (prep {r['prep_s']:.1f} s), {r['filled']}/{r['seeds']} seeds filled"
                + (" (target 1,024: < 600 s, >= 99 %)" if n == 1024 else ""),
                flush=True,
            )
    out.mkdir(parents=True, exist_ok=True)
    (out / "rows.json").write_text(json.dumps(rows, indent=1))
    if len({r["n"] for r in rows}) >= 2:
        lo, hi = min(r["n"] for r in rows), max(r["n"] for r in rows)
        print(
            f"FIG lattice growth exponent  run CPU per simulated second ~ "
            f"N^{growth_exponent(rows):.2f} (N log N over {lo}..{hi} ~ N^{n_log_n(lo, hi):.2f})"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
