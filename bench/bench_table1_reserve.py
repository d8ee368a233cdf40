"""Our strategy on Table I's setup with fresh seeds: 4 types x 3 initial conditions x 3 seeds
(10, 11, 12; Table I itself uses seed = condition) = 36 runs, counted for assembly and
collisions, with the wall time. Target (issue 4): 36 of 36 assembled, zero collisions.

    .venv/bin/python bench/bench_table1_reserve.py
"""

from __future__ import annotations

import pathlib
import sys
import time
from concurrent.futures import ProcessPoolExecutor

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent))

from planner.experiments.table1 import CONDITIONS, goal_recipe  # noqa: E402
from planner.worlds.assemble import run_assembly  # noqa: E402

SEEDS = (10, 11, 12)


def _runs_of_type(type_name: str) -> list[tuple]:
    recipe = goal_recipe(type_name)
    out = []
    for condition in CONDITIONS:
        for seed in SEEDS:
            r = run_assembly(recipe, "reserve", seed=seed, condition=condition, reorder=False)
            out.append((type_name, condition, seed, r.success, r.collisions, r.deadlock))
    return out


def main() -> None:
    t0 = time.perf_counter()
    with ProcessPoolExecutor(2) as pool:
        rows = [
            row for part in pool.map(_runs_of_type, ["PAR", "PER", "SRS", "SRZ"]) for row in part
        ]
    for type_name, condition, seed, ok, collisions, deadlock in rows:
        print(
            f"{type_name} condition {condition} seed {seed}: {'assembled' if ok else deadlock}, {collisions} collisions"
        )
    print(
        f"reserve on Table I, fresh seeds: assembled {sum(r[3] for r in rows)} of {len(rows)}, "
        f"collisions {sum(r[4] for r in rows)}, wall {time.perf_counter() - t0:.1f} s (target 36 of 36, 0)"
    )


if __name__ == "__main__":
    main()
