"""Benchmark of the lattice-world assembly (issue 4): Table I wall time and scaling in N.

Prints the wall time of `roombots table1` (48 runs on 2 processes) and, for 4, 8, 16, 32 and
64 metamodules assembling a two-layer slab with our strategy, the wall time, simulated time,
moves and the growth rate of wall time per simulated second against N.
"""

from __future__ import annotations

import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

SLABS = {4: (4, 2), 8: (4, 4), 16: (8, 4), 32: (8, 8), 64: (16, 8)}


def main(sizes=(4, 8, 16, 32, 64), table1: bool = True) -> None:
    from planner.assembly import run_assembly
    from planner.recipes import solve_recipe

    if table1:
        out = tempfile.mkdtemp(prefix="table1-")
        t0 = time.perf_counter()
        subprocess.run([str(ROOT / ".venv/bin/roombots"), "table1", "--out", out],
                       check=True, capture_output=True)
        print(f"roombots table1: {time.perf_counter() - t0:.1f} s wall (target < 30 s)")
    rows = []
    print(f"{'N':>4} {'cells':>6} {'solve s':>8} {'wall s':>8} {'sim s':>8} {'moves':>6} {'ok':>3} {'coll':>4}")
    for n in sizes:
        w, d = SLABS[n]
        cells = [(i, j, k) for i in range(w) for j in range(d) for k in range(2)]
        t0 = time.perf_counter()
        recipe = solve_recipe(cells, "SRZ", time_limit_s=30.0)
        solve = time.perf_counter() - t0
        r = run_assembly(recipe, "reserve", seed=0)
        rows.append((n, r.wall_time_s, r.sim_time_s))
        print(f"{n:>4} {len(cells):>6} {solve:>8.2f} {r.wall_time_s:>8.2f} {r.sim_time_s:>8.0f} "
              f"{r.moves_total:>6} {'y' if r.success else 'n':>3} {r.collisions:>4}", flush=True)
    if len(rows) >= 2:
        n = np.array([r[0] for r in rows], float)
        cost = np.array([r[1] / max(r[2], 1e-9) for r in rows])
        slope = np.polyfit(np.log(n), np.log(cost), 1)[0]
        print(f"wall time per simulated second grows as N^{slope:.2f} (N log N ~ N^1.1-1.2)")


if __name__ == "__main__":
    main()
