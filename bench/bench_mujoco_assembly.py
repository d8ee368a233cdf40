"""Benchmark of the MuJoCo assembly world (issues 6, 22): real-time factor for 4, 16 and 64
metamodules, the baseline physics beside today's.

Cases (SRZ, strategy reserve, seed 0): cube16 (4 seeds, 4 metamodules), table (16 seeds, 16
metamodules), four tables side by side (64 seeds, 64 metamodules, one recipe). Each run is
capped at CAP_S of physics time so the benchmark stays short. Every case runs twice in the same
process, one after the other: ``baseline`` (``AssemblyPhysics(sleep=False, batch_steps=False)``:
every metamodule stepped all the time, one Python call per physics step) and ``ours`` (the
defaults: resting metamodules sleep, the steps between two checks taken in one call). RTF is
physics time / wall time of the whole run (controllers included), ``RTF phys`` the same for the
stepping alone, ``RTF cpu`` physics time / this process's CPU time for the run (what a quiet
machine's RTF would be: the shared machine's load moves wall time, much less CPU time); ``x``
is ours / baseline of RTF and, in brackets, of RTF cpu. Weld error (largest distance of a latched end
from its weld pose) and placement error (largest distance of a placed cube from its recipe
cell) are printed for both. The controllers' per-seed caches are warmed first by a
lattice-world run of the same recipe (a cold first run pays them once per process). Targets:
RTF >= 10 for 16 metamodules and >= 1 for 64 (a quiet machine), weld error < 1 mm. The machine
is shared: absolute figures move with its load (printed), the ratio much less.

    .venv/bin/python bench/bench_mujoco_assembly.py [--cap SECONDS] [--sizes 4 16 64] [--agree N]

``--agree N`` also runs both worlds over seeds 0..N-1 on cube16 and prints their agreement.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import sys
import time
from typing import TYPE_CHECKING

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe

SIZES = (4, 16, 64)
CAP_S = 60.0
TARGET = {16: 10.0, 64: 1.0}
TABLE_OFFSETS = ((0, 0, 0), (12, 0, 0), (0, 9, 0), (12, 9, 0))
"""Where the four tables of the 64 case stand (cells): 4 cells apart in x and y."""


def case_recipe(n: int) -> tuple[str, Recipe]:
    """The recipe of the case with ``n`` metamodules (4, 16 or 64) and its label."""
    from planner.adaptive.pieces import joined, translated
    from planner.io.templates import load_template
    from planner.recipes.for_assembly import buildable_recipe
    from planner.recipes.solver import solve_recipe

    def solved(name: str) -> Recipe:
        # in the order the studio's assembly job builds it (every seed reachable in its turn)
        return buildable_recipe(solve_recipe(load_template(name).cells, "SRZ", time_limit_s=30.0))[
            0
        ]

    if n == 4:
        return "cube16", solved("cube16")
    if n == 16:
        return "table", solved("table")
    if n == 64:
        table = solved("table")
        return "4 tables", joined([translated(table, off) for off in TABLE_OFFSETS], "tables4")
    raise ValueError(f"no benchmark case with {n} metamodules; cases: {', '.join(map(str, SIZES))}")


def main(cap_s: float = CAP_S, sizes: tuple[int, ...] = SIZES, agree: int = 0) -> None:
    from planner.worlds.assemble import run_assembly
    from planner.worlds.lattice import WorldConfig
    from planner.worlds.starts import default_starts
    from sim.assembly.params import AssemblyPhysics
    from sim.assembly.world import run_mujoco_assembly

    physics = {
        "baseline": AssemblyPhysics(max_time_s=cap_s, sleep=False, batch_steps=False),
        "ours": AssemblyPhysics(max_time_s=cap_s),
    }
    print(f"physics capped at {cap_s} s; SRZ, reserve, seed 0; 2 shared cores")
    print(
        f"{'N':>3} {'case':>8} {'physics':>8} {'phys s':>7} {'wall s':>7} {'RTF':>6} "
        f"{'RTF phys':>8} {'RTF cpu':>7} {'x':>11} {'filled':>6} {'coll':>4} {'weld mm':>7} {'place mm':>8} "
        f"{'target':>6} {'load':>5}"
    )
    for n in sizes:
        label, recipe = case_recipe(n)
        starts = default_starts(recipe, n=n)
        # the lattice run, capped alike, warms the controllers' caches
        run_assembly(recipe, "reserve", 0, starts, config=WorldConfig(max_time_s=cap_s))
        base: tuple[float, float] | None = None
        for name, phys in physics.items():
            cpu = time.process_time()
            r = run_mujoco_assembly(recipe, "reserve", 0, starts, physics=phys)
            rtf_cpu = r.physics_time_s / max(time.process_time() - cpu, 1e-9)
            rtf_phys = r.physics_time_s / max(r.physics_wall_s, 1e-9)
            if base is None:
                base, ratio = (r.real_time_factor, rtf_cpu), ""
            else:
                ratio = f"{r.real_time_factor / base[0]:.2f} ({rtf_cpu / base[1]:.2f})"
            target = TARGET.get(n)
            ok = target is None or (r.real_time_factor >= target and r.max_weld_error_mm < 1.0)
            mark = "" if target is None else ("ok" if ok else "MISS")
            place = "-" if r.placement_error_mm is None else f"{r.placement_error_mm:.2f}"
            print(
                f"{n:>3} {label:>8} {name:>8} {r.physics_time_s:>7.1f} {r.wall_time_s:>7.1f} "
                f"{r.real_time_factor:>6.1f} {rtf_phys:>8.1f} {rtf_cpu:>7.1f} {ratio:>11} "
                f"{r.seeds_filled:>3}/{len(recipe.seeds):<2} {r.collisions:>4} "
                f"{r.max_weld_error_mm:>7.2f} {place:>8} {mark:>6} {os.getloadavg()[0]:>5.1f}",
                flush=True,
            )
    if agree:
        from sim.assembly.compare import compare_worlds

        _, recipe = case_recipe(4)
        s = compare_worlds(recipe, "reserve", range(agree))
        print(
            f"cube16 SRZ reserve, {s['runs']} seeds: lattice {100 * s['lattice_success']:.0f} %,"
            f" mujoco {100 * s['mujoco_success']:.0f} %, agreement {100 * s['agreement']:.0f} %"
        )
        for row in s["rows"]:
            if not row["agree"]:
                print(f"  seed {row['seed']}: {row['why']}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--cap", type=float, default=CAP_S, help="physics time cap per run (s)")
    ap.add_argument(
        "--sizes", type=int, nargs="+", default=list(SIZES), help="metamodule counts (4 16 64)"
    )
    ap.add_argument("--agree", type=int, default=0, help="also compare worlds over N seeds")
    a = ap.parse_args()
    main(a.cap, tuple(a.sizes), a.agree)
