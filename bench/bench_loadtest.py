"""Load test of every template's finished piece (SRZ, its default recipe) under its natural load.

chair, stool, bench, sofa: person (80 kg seat + 15 kg backrest); table, cube16: table (20 kg on
the top); shelf: shelf (10 kg per shelf). One load test each (0.5 s settle, 1 s ramp, 5 s hold);
"s" is its wall time (model build and simulation, the recipe solve not included). Figure to
reach: under 30 s each. The worst part is the overloaded joint or connector with the largest
ratio (docs/loadtest.md).
"""

from __future__ import annotations

import sys

from planner.io.templates import load_template
from planner.recipes.solver import solve_recipe
from sim.assembly.loads import builtin_load
from sim.assembly.loadtest import load_test
from sim.assembly.stands import recipe_states

NATURAL = {
    "chair": "person",
    "stool": "person",
    "bench": "person",
    "sofa": "person",
    "table": "table",
    "cube16": "table",
    "shelf": "shelf",
}


def main(names: list[str]) -> int:
    print(
        "| template | metamodules | load | verdict | torque ratio | connector ratio | "
        "deflection mm | tipped | overloaded parts | worst | s |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for name in names or list(NATURAL):
        _, cells = load_template(name)
        recipe = solve_recipe(cells, "SRZ", time_limit_s=30.0)
        res = load_test(recipe_states(recipe), builtin_load(NATURAL[name], recipe.cells))
        worst = res.overloaded[0] if res.overloaded else None
        worst_s = "-" if worst is None else f"{worst.name} {worst.what} x{worst.ratio:.2f}"
        print(
            f"| {name} | {len(recipe.seeds)} | {res.load} | {res.verdict} | "
            f"{res.max_torque_ratio:.2f} | {res.max_connector_ratio:.2f} | "
            f"{res.max_deflection_mm:.1f} | {'yes' if res.tipped else 'no'} | "
            f"{len(res.overloaded)} | {worst_s} | {res.wall_s:.1f} |",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
