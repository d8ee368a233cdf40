"""Fix suggestions (`roombots recipe --suggest`) on unbuildable shapes of our own.

Eleven shapes no type builds as they are (each checked first: every type's solve_recipe refuses
it), from a bar of 5 to a ring-topped table on two-cell legs. For each: the suggestion's type and
edits, its wall time under a 10 s limit, and the oracle: the edited shape gets a recipe of the
suggested type from solve_recipe. Figure to reach (issue 18): every shape a fix within 10 s.

Run: .venv/bin/python bench/bench_suggest.py [--limit 10] [--only NAME]
"""

from __future__ import annotations

import argparse
import sys
import time

from planner.geometry.metamodule import TYPE_NAMES
from planner.recipes.errors import RecipeError
from planner.recipes.solver import solve_recipe
from planner.recipes.suggest import suggest_fix

Cell = tuple[int, int, int]


def _legs(w: int, d: int, h: int) -> list[Cell]:
    return [(i, j, k) for i in (0, w - 1) for j in (0, d - 1) for k in range(h)]


def _top(w: int, d: int, k: int, ring: bool = False) -> list[Cell]:
    return [
        (i, j, k)
        for i in range(w)
        for j in range(d)
        if not ring or i in (0, w - 1) or j in (0, d - 1)
    ]


SHAPES: dict[str, list[Cell]] = {
    "bar of 5": [(i, 0, 0) for i in range(5)],
    "3x3 plate": _top(3, 3, 0),
    "tower of 6": [(0, 0, k) for k in range(6)],
    "cross": [(1, 1, 0), (0, 1, 0), (2, 1, 0), (1, 0, 0), (1, 2, 0)]
    + [(1, 1, k) for k in (1, 2, 3)],
    "T on one leg": [(2, 0, 0), (2, 0, 1)] + [(i, 0, 2) for i in range(5)],
    "arch": [(0, 0, 0), (0, 0, 1), (4, 0, 0), (4, 0, 1)] + [(i, 0, 2) for i in range(5)],
    "L shelf": [(0, 0, k) for k in range(4)]
    + [(i, 0, 0) for i in range(1, 4)]
    + [(i, 0, 2) for i in range(1, 3)],
    "ring-topped table, two-cell legs": _legs(4, 4, 2) + _top(4, 4, 2, ring=True),
    "3x3 stool, 3-cell legs": _legs(3, 3, 3) + _top(3, 3, 3),
    "2x2 side table, one 2-cell leg": [(0, 0, 0), (0, 0, 1)] + _top(2, 2, 2),
    "3x3 side table, one leg (13 cells)": [(1, 1, k) for k in range(3)]
    + [(0, 1, 0)]
    + _top(3, 3, 3),
}


def _unbuildable(cells: list[Cell]) -> bool:
    for t in TYPE_NAMES:
        try:
            solve_recipe(cells, t, 5.0)
            return False
        except RecipeError:
            pass
    return True


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--limit", type=float, default=10.0)
    ap.add_argument("--only", default=None)
    args = ap.parse_args()
    t0 = time.perf_counter()
    for t in TYPE_NAMES:  # the placement catalogues, once per process (the studio warms them)
        solve_recipe([(i, 0, 0) for i in range(4)], t, 60.0)
    print(f"warm-up (catalogues of {len(TYPE_NAMES)} types): {time.perf_counter() - t0:.2f} s")
    found_all = 0
    names = [n for n in SHAPES if args.only is None or args.only in n]
    for name in names:
        cells = SHAPES[name]
        if not _unbuildable(cells):
            print(f"{name:38s} buildable as it is: not a test shape")
            continue
        t0 = time.perf_counter()
        fix = suggest_fix(cells, args.limit)
        wall = time.perf_counter() - t0
        if fix is None:
            print(f"{name:38s} {len(cells):3d} cells  none in {wall:5.2f} s")
            continue
        edited = (set(cells) - set(fix.remove)) | set(fix.add)
        try:
            solve_recipe(sorted(edited), fix.type_name, 10.0)
            oracle = "recipe ok"
        except RecipeError as exc:
            oracle = f"ORACLE FAILS: {exc}"
        found_all += oracle == "recipe ok" and wall <= args.limit + 0.5
        print(
            f"{name:38s} {len(cells):3d} cells  {fix.type_name} +{len(fix.add)} -{len(fix.remove)}"
            f"  {wall:5.2f} s  {oracle}"
        )
    print(f"fixed within {args.limit:g} s: {found_all} of {len(names)}")
    return 0 if found_all == len(names) else 1


if __name__ == "__main__":
    sys.exit(main())
