"""Seeding-recipe solve times: every template with every type, and a scale curve 16..400 cells.

Times are one solve each (wall clock, s) after a warm-up solve per type (the placement catalogue
and the cloud table are loaded once per process, as in the studio). "-" means the type cannot
build the shape (proved), "t/o" that the time limit stopped the solver. Figures to reach: chair
(<= 40 cells) under 0.5 s, 200 cells under 10 s.
"""

from __future__ import annotations

import sys
import time

from planner.geometry.metamodule import TYPE_NAMES
from planner.io.templates import list_templates, load_template
from planner.recipes.errors import RecipeError
from planner.recipes.solver import solve_recipe

LIMIT_S = 30.0


def box(nx: int, ny: int, nz: int) -> list[tuple[int, int, int]]:
    return [(i, j, k) for i in range(nx) for j in range(ny) for k in range(nz)]


def table(w: int, d: int, h: int) -> list[tuple[int, int, int]]:
    """A table: w x d top at layer h - 1 on four corner legs."""
    top = [(i, j, h - 1) for i in range(w) for j in range(d)]
    legs = [(i, j, k) for i in (0, w - 1) for j in (0, d - 1) for k in range(h - 1)]
    return top + legs


BOXES = [
    (4, 2, 2),
    (4, 4, 2),
    (4, 4, 3),
    (5, 4, 4),
    (6, 5, 4),
    (8, 5, 4),
    (10, 5, 4),
    (10, 7, 4),
    (10, 10, 4),
]
TABLES = [
    (2, 2, 4),
    (4, 5, 4),
    (6, 6, 4),
    (6, 10, 6),
    (10, 10, 6),
    (10, 14, 6),
    (12, 15, 6),
    (16, 15, 6),
    (19, 20, 6),
]


def timed(cells, type_name: str) -> tuple[str, float]:
    t0 = time.perf_counter()
    try:
        solve_recipe(cells, type_name, LIMIT_S)
        status = "ok"
    except RecipeError as e:
        status = {"type": "-", "timeout": "t/o"}.get(e.code, e.code)
    return status, time.perf_counter() - t0


def cell(status: str, dt: float) -> str:
    return f"{dt:7.3f}" if status == "ok" else f"{status} {dt:.2f}".rjust(7)


def main() -> int:
    warm = {}
    for t in TYPE_NAMES:
        t0 = time.perf_counter()
        solve_recipe(load_template("cube16")[1], t)
        warm[t] = time.perf_counter() - t0
    print(
        "first solve per type (loads catalogue and clouds): "
        + ", ".join(f"{t} {s:.2f} s" for t, s in warm.items())
    )

    print("\ntemplates: solve time (s) per type")
    print(f"{'template':10s} {'cells':>5s} " + " ".join(f"{t:>7s}" for t in TYPE_NAMES))
    results = {}
    for name in list_templates():
        cells = load_template(name)[1]
        row = {t: timed(cells, t) for t in TYPE_NAMES}
        results[name] = row
        print(
            f"{name:10s} {len(cells):5d} " + " ".join(cell(*row[t]) for t in TYPE_NAMES), flush=True
        )

    print("\nscale curve, SRZ: solve time (s)")
    print(f"{'shape':22s} {'cells':>5s} {'time':>7s}")
    curve = []
    for label, maker, dims in [("box", box, BOXES), ("table", table, TABLES)]:
        for d in dims:
            cells = maker(*d)
            status, dt = timed(cells, "SRZ")
            curve.append((len(cells), status, dt))
            shape = f"{label} {'x'.join(map(str, d))}"
            print(f"{shape:22s} {len(cells):5d} {cell(status, dt)}", flush=True)

    chair = min(s[1] for s in results["chair"].values() if s[0] == "ok")
    worst_small = max(dt for n, st, dt in curve if n <= 40 and st == "ok")
    at_200 = [dt for n, st, dt in curve if n == 200]
    print("\nfigures:")
    print(
        f"  chair (40 cells), fastest type: {chair:.3f} s (target < 0.5 s); "
        f"slowest shape <= 40 cells in the curve: {worst_small:.3f} s"
    )
    print(f"  200 cells: {', '.join(f'{t:.2f} s' for t in at_200)} (target < 10 s)")
    ok = chair < 0.5 and all(t < 10 for t in at_200)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
