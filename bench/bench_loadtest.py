"""Load test of every template's finished piece (SRZ) under its natural load: its default recipe,
then (``--strong``) the strong recipe of ``roombots recipe --strength`` beside it.

chair, stool, bench, sofa: person (80 kg seat + 15 kg backrest); table, cube16: table (20 kg on
the top); shelf: shelf (10 kg per shelf). One load test each (0.5 s settle, 1 s ramp, 5 s hold);
"s" is its wall time (model build and simulation, the recipe solve not included). Figure to
reach: under 30 s each. The worst part is the overloaded joint or connector with the largest
ratio (docs/loadtest.md).

With ``--strong``, a second table: per template the default recipe's verdict and ratios, and the
strong search's (sim.assembly.strong: at most --max-candidates covers by the strength model,
each load-tested, the first that holds; else the least overloaded), with the covers tried, the whole search's time
and the longest single load test of it.

    python bench/bench_loadtest.py [--strong] [--time-limit S] [--max-candidates N] [TEMPLATE ...]

``--time-limit`` bounds each template's strong search (default 600 s), ``--max-candidates`` the
covers it load-tests (default 12).
"""

from __future__ import annotations

import argparse
import sys

from planner.io.templates import load_template
from planner.recipes.solver import solve_recipe
from sim.assembly.loads import builtin_load
from sim.assembly.loadtest import LoadResult, load_test
from sim.assembly.stands import recipe_states
from sim.assembly.strong import strong_recipe

NATURAL = {
    "chair": "person",
    "stool": "person",
    "bench": "person",
    "sofa": "person",
    "table": "table",
    "cube16": "table",
    "shelf": "shelf",
}


def _worst(res: LoadResult) -> str:
    w = res.overloaded[0] if res.overloaded else None
    return "-" if w is None else f"{w.name} {w.what} x{w.ratio:.2f}"


def _ratios(res: LoadResult) -> str:
    return f"{res.verdict} | {res.max_torque_ratio:.2f} | {res.max_connector_ratio:.2f}"


def default_table(names: list[str]) -> dict[str, LoadResult]:
    print(
        "| template | metamodules | load | verdict | torque ratio | connector ratio | "
        "deflection mm | tipped | overloaded parts | worst | s |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    out = {}
    for name in names:
        _, cells = load_template(name)
        recipe = solve_recipe(cells, "SRZ", time_limit_s=30.0)
        res = load_test(recipe_states(recipe), builtin_load(NATURAL[name], recipe.cells))
        out[name] = res
        print(
            f"| {name} | {len(recipe.seeds)} | {res.load} | {res.verdict} | "
            f"{res.max_torque_ratio:.2f} | {res.max_connector_ratio:.2f} | "
            f"{res.max_deflection_mm:.1f} | {'yes' if res.tipped else 'no'} | "
            f"{len(res.overloaded)} | {_worst(res)} | {res.wall_s:.1f} |",
            flush=True,
        )
    return out


def strong_table(
    names: list[str], default: dict[str, LoadResult], limit_s: float, most: int
) -> None:
    print()
    print(
        "| template | load | default: verdict | torque | connector | strong: verdict | torque | "
        "connector | deflection mm | covers tried | all covers tried | worst part | search s | "
        "longest test s |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name in names:
        _, cells = load_template(name)
        found = strong_recipe(
            cells, "SRZ", NATURAL[name], time_limit_s=limit_s, max_candidates=most, name=name
        )
        res = found.result
        longest = max((c.result.wall_s for c in found.tried), default=0.0)
        strong = "- | - | - | -" if res is None else f"{_ratios(res)} | {res.max_deflection_mm:.1f}"
        print(
            f"| {name} | {NATURAL[name]} | {_ratios(default[name])} | {strong} | "
            f"{len(found.tried)} | {'yes' if found.exhausted else 'no'} | "
            f"{'-' if res is None else _worst(res)} | {found.wall_s:.0f} | {longest:.1f} |",
            flush=True,
        )


def main(argv: list[str]) -> int:
    p = argparse.ArgumentParser(description="load test of every template, default vs strong")
    p.add_argument("templates", nargs="*", help=f"of {', '.join(NATURAL)} (default all)")
    p.add_argument("--strong", action="store_true")
    p.add_argument("--time-limit", type=float, default=600.0)
    p.add_argument("--max-candidates", type=int, default=24)
    args = p.parse_args(argv)
    names = args.templates or list(NATURAL)
    for n in names:
        if n not in NATURAL:
            p.error(f"unknown template {n!r}")
    default = default_table(names)
    if args.strong:
        strong_table(names, default, args.time_limit, args.max_candidates)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
