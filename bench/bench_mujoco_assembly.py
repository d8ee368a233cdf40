"""Benchmark of the MuJoCo assembly world (issue 6): real-time factor for 4, 8 and 16 metamodules.

Templates (SRZ, strategy reserve): cube16 (4 seeds, 4 metamodules), stool (7 seeds, 8
metamodules), table (16 seeds, 16 metamodules). Each run is capped at CAP_S of physics time so
the benchmark stays short; the figure is physics time / wall time of the whole run (controllers
included) and, beside it, of the physics stepping alone. The controllers' per-seed caches are
warmed first by a lattice-world run of the same recipe (a cold first run pays them once per
process). Targets: RTF >= 10 for 4 metamodules, >= 1 for 16. The lattice world's RTF of the same
recipe, measured in the same process just before, is the side-by-side baseline (the machine is
shared: absolute figures move with its load).

    .venv/bin/python bench/bench_mujoco_assembly.py [--cap SECONDS] [--agree N]

``--agree N`` also runs both worlds over seeds 0..N-1 on cube16 and prints their agreement.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

CASES = ((4, "cube16"), (8, "stool"), (16, "table"))
CAP_S = 120.0
TARGET = {4: 10.0, 16: 1.0}


def main(cap_s: float = CAP_S, agree: int = 0) -> None:
    from planner.io.templates import load_template
    from planner.recipes.solver import solve_recipe
    from planner.worlds.assemble import run_assembly
    from planner.worlds.lattice import WorldConfig
    from planner.worlds.starts import default_starts
    from sim.assembly.params import AssemblyPhysics
    from sim.assembly.world import run_mujoco_assembly

    print(f"load average {os.getloadavg()[0]:.2f} (2 shared cores); physics capped at {cap_s} s")
    print(
        f"{'N':>3} {'template':>8} {'phys s':>7} {'wall s':>7} {'RTF':>6} {'RTF phys':>8} "
        f"{'filled':>6} {'coll':>4} {'weld mm':>7} {'target':>6} {'lattice':>7} {'lat RTF':>7}"
    )
    for n, name in CASES:
        _, cells = load_template(name)
        recipe = solve_recipe(cells, "SRZ", time_limit_s=30.0)
        starts = default_starts(recipe, n=n)
        # the lattice run, capped alike, also warms the controllers' caches
        lat = run_assembly(recipe, "reserve", 0, starts, config=WorldConfig(max_time_s=cap_s))
        r = run_mujoco_assembly(
            recipe, "reserve", 0, starts, physics=AssemblyPhysics(max_time_s=cap_s)
        )
        rtf_phys = r.physics_time_s / max(r.physics_wall_s, 1e-9)
        target = TARGET.get(n)
        mark = "" if target is None else ("ok" if r.real_time_factor >= target else "MISS")
        print(
            f"{n:>3} {name:>8} {r.physics_time_s:>7.1f} {r.wall_time_s:>7.1f} "
            f"{r.real_time_factor:>6.1f} {rtf_phys:>8.1f} {r.seeds_filled:>3}/{len(recipe.seeds):<2} "
            f"{r.collisions:>4} {r.max_weld_error_mm:>7.2f} {mark:>6} "
            f"{lat.seeds_filled:>3}/{len(recipe.seeds):<2} "
            f"{lat.sim_time_s / max(lat.wall_time_s, 1e-9):>7.1f}",
            flush=True,
        )
    if agree:
        from sim.assembly.compare import compare_worlds

        _, cells = load_template("cube16")
        recipe = solve_recipe(cells, "SRZ", time_limit_s=30.0)
        s = compare_worlds(recipe, "reserve", range(agree))
        print(
            f"cube16 SRZ reserve, {s['runs']} seeds: lattice {100 * s['lattice_success']:.0f} %,"
            f" mujoco {100 * s['mujoco_success']:.0f} %, agreement {100 * s['agreement']:.0f} %"
        )
        for row in s["rows"]:
            if not row["agree"]:
                print(f"  seed {row['seed']}: {row['why']}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cap", type=float, default=CAP_S, help="physics time cap per run (s)")
    ap.add_argument("--agree", type=int, default=0, help="also compare worlds over N seeds")
    a = ap.parse_args()
    main(a.cap, a.agree)
