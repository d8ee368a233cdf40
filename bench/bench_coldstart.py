"""Cold against warm (issue 22): what a fresh install waits for, beside the same with the cache
filled, each in a fresh process.

Rows: `roombots table1` (wall and CPU, its pool included); the first studio assembly of the
chair and of the sofa, from the click to the first streamed pose (the assembly job's own path:
buildable_recipe, then the lattice world until its first transition record, timed in a fresh
process; the browser's round trip is not in it); `roombots recipe --template NAME` of every
template; `roombots reshape FROM TO` of the template pairs whose maps ship (planner.worlds.
prepare.RESHAPE_PAIRS: its plan, its run and the baseline's, seed 0). Cold: an empty
ROOMBOTS_CACHE; warm: the same cache again. Each row is printed as a ``FIG`` line that
bench/run_all.py gathers into its summary.

    .venv/bin/python bench/bench_coldstart.py [--only table1,first,recipe,reshape]
        [--templates chair,sofa] [--reshapes bench:sofa,chair:table]
"""

from __future__ import annotations

import argparse
import os
import pathlib
import resource
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
PY = sys.executable
TARGETS = {"table1": 30.0, "first chair": 5.0, "first sofa": 15.0}
"""Cold wall-time targets (s) of issue 22."""

FIRST_POSE = """
import sys, time
t0 = time.perf_counter()
from planner.io.templates import load_template
from planner.recipes.for_assembly import buildable_recipe
from planner.recipes.solver import solve_recipe
from planner.worlds.assemble import default_starts, run_assembly

name = sys.argv[1]
_, cells = load_template(name)
recipe = solve_recipe(cells, "SRZ", time_limit_s=60.0)
class First(Exception):
    pass
def first(rec):
    raise First()
recipe = buildable_recipe(recipe)[0]
try:
    run_assembly(recipe, "reserve", seed=0, starts=default_starts(recipe), on_transition=first,
                 reorder=False)
except First:
    pass
print(f"first pose {time.perf_counter() - t0:.3f}")
"""
"""The studio's design -> Assemble path without the browser: the design's recipe (the studio
solves it as the design is edited, so it is counted here too), buildable_recipe (job_kinds'
_buildable), the lattice world up to its first record."""


def fig(name: str, cold: float, warm: float, unit: str = "s", note: str = "") -> None:
    """One figure row, cold beside warm; bench/run_all.py collects the FIG lines."""
    target = TARGETS.get(name)
    goal = f" (target cold < {target:g} {unit})" if target else ""
    print(
        f"FIG {name:<24} cold {cold:8.1f} {unit}  warm {warm:8.1f} {unit}{goal} {note}", flush=True
    )


def _timed(cmd: list[str], env: dict) -> tuple[float, float, str]:
    """Wall and CPU time (user + system of the command and its children) and its stdout."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    out = subprocess.run(cmd, env=env, cwd=ROOT, capture_output=True, text=True)
    if out.returncode:
        raise RuntimeError(f"{' '.join(cmd[:4])}... failed:\n{out.stderr[-2000:]}")
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return wall, cpu, out.stdout


def _env(cache: str) -> dict:
    return dict(os.environ, ROOMBOTS_CACHE=cache, PYTHONPATH=str(ROOT))


def cold_warm(cmd: list[str]) -> tuple[tuple[float, float, str], tuple[float, float, str]]:
    """The command in an empty cache, then again in the cache it filled."""
    cache = tempfile.mkdtemp(prefix="rb-cold-")
    try:
        return _timed(cmd, _env(cache)), _timed(cmd, _env(cache))
    finally:
        shutil.rmtree(cache, ignore_errors=True)


def _load() -> str:
    return f"load {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"


def bench_table1() -> None:
    out = tempfile.mkdtemp(prefix="table1-")
    (cw, cc, _), (ww, wc, _) = cold_warm([PY, "-m", "studio.cli", "table1", "--out", out])
    shutil.rmtree(out, ignore_errors=True)
    fig("table1", cw, ww, note=f"CPU cold {cc:.0f} s, warm {wc:.0f} s; {_load()}")


def bench_first(templates: list[str]) -> None:
    for name in templates:
        (cw, cc, co), (ww, wc, wo) = cold_warm([PY, "-c", FIRST_POSE, name])
        first_c = float(co.split()[-1])
        first_w = float(wo.split()[-1])
        fig(f"first {name}", first_c, first_w, note=f"process CPU cold {cc:.0f} s; {_load()}")


def bench_recipes(names: list[str] | None = None) -> None:
    """`roombots recipe --template NAME --type SRZ` (a generous solver limit: on a busy machine
    the default 10 s runs out, and the row would time the give-up)."""
    from planner.io.templates import list_templates

    for name in names or list_templates():
        cmd = [PY, "-m", "studio.cli", "recipe", "--template", name, "--type", "SRZ"]
        (cw, cc, _), (ww, wc, _) = cold_warm([*cmd, "--time-limit", "120"])
        fig(f"recipe {name}", cw, ww, note=f"CPU cold {cc:.1f} s, warm {wc:.1f} s; {_load()}")


RESHAPE = """
import sys, time
t0 = time.perf_counter()
from planner.worlds.prepare import reshape_step
reshape_step("SRZ", sys.argv[1], sys.argv[2])()
print(f"reshape {time.perf_counter() - t0:.3f}")
"""


def bench_reshapes(pairs: list[tuple[str, str]]) -> None:
    for a, b in pairs:
        (cw, cc, _), (ww, wc, _) = cold_warm([PY, "-c", RESHAPE, a, b])
        fig(f"reshape {a}->{b}", cw, ww, note=f"CPU cold {cc:.0f} s, warm {wc:.0f} s; {_load()}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--only", default="table1,first,recipe,reshape")
    ap.add_argument("--templates", default="chair,sofa", help="first assemblies")
    ap.add_argument("--recipes", default="", help="templates of the recipe rows (default all)")
    ap.add_argument("--reshapes", default="", help="FROM:TO pairs (default RESHAPE_PAIRS)")
    a = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    parts = set(a.only.split(","))
    if "table1" in parts:
        bench_table1()
    if "first" in parts:
        bench_first([v for v in a.templates.split(",") if v])
    if "recipe" in parts:
        bench_recipes([v for v in a.recipes.split(",") if v])
    if "reshape" in parts:
        from planner.worlds.prepare import RESHAPE_PAIRS

        pairs = [tuple(p.split(":", 1)) for p in a.reshapes.split(",") if p] or RESHAPE_PAIRS
        bench_reshapes([(str(x), str(y)) for x, y in pairs])
    return 0


if __name__ == "__main__":
    sys.exit(main())
