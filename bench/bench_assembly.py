"""Benchmark of the lattice-world assembly (issue 4): Table I wall time, scaling in N, templates.

Default: the wall time of `roombots table1` (48 runs on 2 processes; recipes and approach maps
cached on disk after the first run, so it is timed twice: cold cache, then warm; `--baseline
REV` times the code of git revision REV the same way right after ours, e.g. `--baseline
a954d7f`, the code before the speed work; `--empty-cache`: cold = an empty cache, every cloud,
floor and map table built) and, for 4, 8, 16, 32 and 64 metamodules (SRZ, our strategy, in
each layout below), the wall time, simulated time, moves, success and the growth exponent of
wall time per simulated second against N.

The scaling layouts (`--layouts`): `room`, a room of cube stools (Table I's goal, 4 x 2 x 2
cells each, 4 cells apart; 64 metamodules are 16 stools in 4 x 4), and `slab`, one two-layer
slab. `--baseline REV` also runs each series on REV's planner right after ours.

`--templates`: success rate of our strategy over `--seeds` seeds (default 100) for every
furniture template and every type in `--types` (default SRZ) that has a recipe for it (the
recipe of planner.recipes.for_assembly; seeds run on `--jobs` processes, default every core).

    .venv/bin/python bench/bench_assembly.py [--sizes 4,8,16] [--no-table1]
    .venv/bin/python bench/bench_assembly.py --sizes "" --baseline a954d7f [--empty-cache]
    .venv/bin/python bench/bench_assembly.py --templates [--seeds 100] [--types SRZ,SRS]
        [--names table,shelf]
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

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
# ROOMBOTS_PLANNER_TREE: run the scaling series on another revision's code (--baseline)
sys.path.insert(0, os.environ.get("ROOMBOTS_PLANNER_TREE", str(ROOT)))

SLABS = {4: (4, 2), 8: (4, 4), 16: (8, 4), 32: (8, 8), 64: (16, 8)}
"""Metamodules -> (x, y) extent of a two-layer slab of 4N cells."""
ROOMS = {4: (1, 1), 8: (2, 1), 16: (2, 2), 32: (4, 2), 64: (4, 4)}
"""Metamodules -> (x, y) count of cube stools (Table I's 16-cell goal, 4 x 2 x 2 cells) in a
room, ROOM_GAP cells apart."""
ROOM_GAP = 4


def layout_cells(layout: str, n: int) -> list[tuple[int, int, int]]:
    """The goal cells of ``n`` metamodules: a two-layer slab, or a room of cube stools."""
    if layout == "slab":
        w, d = SLABS[n]
        return [(i, j, k) for i in range(w) for j in range(d) for k in range(2)]
    nx, ny = ROOMS[n]
    return [
        (cx * (4 + ROOM_GAP) + i, cy * (2 + ROOM_GAP) + j, k)
        for cx in range(nx)
        for cy in range(ny)
        for i in range(4)
        for j in range(2)
        for k in range(2)
    ]


def _load() -> str:
    return f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores"


def _table1_tree(rev: str) -> pathlib.Path:
    """The code of git revision ``rev`` (planner, studio, templates) in a temporary folder."""
    tree = pathlib.Path(tempfile.mkdtemp(prefix=f"rb-{rev[:10]}-"))
    archive = subprocess.run(
        ["git", "-C", str(ROOT), "archive", rev, "planner", "studio", "web_assets"],
        check=True,
        capture_output=True,
    ).stdout
    subprocess.run(["tar", "-x", "-C", str(tree)], input=archive, check=True)
    return tree


def _time_table1(tree: pathlib.Path, env: dict) -> tuple[float, float, str]:
    """Wall time, CPU time (user + system, the command and its pool) and the summary table."""
    out = tempfile.mkdtemp(prefix="table1-")
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    # python -m from the tree's root: its planner and studio, not the installed ones
    subprocess.run(
        [str(ROOT / ".venv/bin/python"), "-m", "studio.cli", "table1", "--out", out],
        check=True,
        capture_output=True,
        env=env,
        cwd=tree,
    )
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    summary = pathlib.Path(out, "table1.md").read_text().split("## Summary")[1].split("\n\n")[1]
    shutil.rmtree(out, ignore_errors=True)
    return wall, cpu, summary


def bench_table1(cold: bool = True, baseline: str | None = None, empty: bool = False) -> None:
    """Wall time of `roombots table1`: ours (this tree) and, with ``baseline``, the code of that
    git revision, one after the other in the same run. Cold: a fresh cache without approach
    maps and recipes (the cloud and floor tables stay: they are one-time), or with ``empty``
    an empty cache (every table built). Warm: the same cache again."""
    from planner.geometry.clouds import cache_dir

    trees = [("ours", ROOT)]
    if baseline:
        trees.append((f"baseline {baseline}", _table1_tree(baseline)))
    summaries = {}
    for name, tree in trees:
        env = dict(os.environ)
        tmp = None
        if cold:
            tmp = tempfile.mkdtemp(prefix="rb-cache-")
            if not empty:
                for p in cache_dir().iterdir():
                    if p.name not in ("approach", "recipes"):
                        os.symlink(p, pathlib.Path(tmp) / p.name)
            env["ROOMBOTS_CACHE"] = tmp
        labels = ("empty cache" if empty else "cold maps", "warm") if cold else ("warm",)
        for label in labels:
            load = _load()
            wall, cpu, summaries[name] = _time_table1(tree, env)
            print(
                f"roombots table1, {name:22} ({label}): {wall:6.1f} s wall, {cpu:6.1f} s CPU "
                f"(target < 30 s wall warm; {load} before, {os.getloadavg()[0]:.1f} after)",
                flush=True,
            )
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)
        if tree != ROOT:
            shutil.rmtree(tree, ignore_errors=True)
    for name, summary in summaries.items():
        print(f"\nTable I summary, {name}:\n{summary}")
    if len(summaries) == 2:
        same = len(set(summaries.values())) == 1
        print("same summary as the baseline" if same else "SUMMARY DIFFERS from the baseline")


def bench_scaling(sizes, layout: str = "room", seed: int = 0) -> None:
    from planner.recipes.build_order import approach_order
    from planner.recipes.solver import solve_recipe
    from planner.worlds.assemble import run_assembly

    rows = []
    print(
        f"{layout} ({'code of ' + os.environ['ROOMBOTS_PLANNER_TREE'] if 'ROOMBOTS_PLANNER_TREE' in os.environ else 'ours'}, seed {seed}, {_load()})"
    )
    print(
        f"{'N':>4} {'cells':>6} {'prep s':>7} {'wall s':>8} {'cpu s':>7} {'sim s':>8} {'moves':>6} "
        f"{'ok':>3} {'coll':>4}  deadlock"
    )
    for n in sizes:
        cells = layout_cells(layout, n)
        t0 = time.perf_counter()
        recipe = approach_order(solve_recipe(cells, "SRZ", time_limit_s=30.0))
        prep = time.perf_counter() - t0
        c0 = time.process_time()
        r = run_assembly(recipe, "reserve", seed=seed, reorder=False)
        cpu = time.process_time() - c0
        rows.append((n, cpu, r.sim_time_s))
        why = "" if r.success else str(r.deadlock)[:90]
        print(
            f"{n:>4} {len(cells):>6} {prep:>7.1f} {r.wall_time_s:>8.2f} {cpu:>7.2f} {r.sim_time_s:>8.0f} "
            f"{r.moves_total:>6} {'y' if r.success else 'n':>3} {r.collisions:>4}  {why}",
            flush=True,
        )
    if len(rows) >= 2:
        n = np.array([r[0] for r in rows], float)
        cost = np.array([r[1] / max(r[2], 1e-9) for r in rows])
        slope = np.polyfit(np.log(n), np.log(cost), 1)[0]
        print(
            f"CPU time per simulated second grows as N^{slope:.2f} "
            f"(N log N over this range ~ N^1.2; {_load()})"
        )
    print("prep: recipe and approach maps (cached on disk after the first time)")


def _run_seed(args) -> tuple:
    from planner.worlds.assemble import run_assembly

    recipe, seed = args
    r = run_assembly(recipe, "reserve", seed=seed, reorder=False)
    return seed, r.success, r.collisions, r.moves_total, str(r.deadlock)


def bench_templates(seeds: int, types, names=None, jobs: int | None = None) -> None:
    """Success rate per template: the recipe of planner.recipes.for_assembly (every seed reachable
    in its order; for most templates approach_order(solve_recipe(...))), seeds 0..N-1 run on
    ``jobs`` processes (default: every core), the failures printed as they come."""
    from concurrent.futures import ProcessPoolExecutor

    from tqdm import tqdm

    from planner.io.templates import list_templates, load_template
    from planner.recipes.for_assembly import assembly_recipe
    from planner.recipes.solver import RecipeError

    jobs = jobs or os.cpu_count() or 1
    rows = []
    for name in names or list_templates():
        _, cells = load_template(name)
        for t in types:
            t0 = time.perf_counter()
            try:
                recipe = assembly_recipe(cells, t)
            except RecipeError as exc:
                print(f"{name:<8} {t:<4} no recipe: {str(exc)[:60]}")
                continue
            prep = time.perf_counter() - t0
            t0 = time.perf_counter()
            res = []
            with ProcessPoolExecutor(jobs) as pool:
                work = pool.map(_run_seed, [(recipe, s) for s in range(seeds)])
                for row in tqdm(work, total=seeds, desc=f"{name} {t}", leave=False):
                    res.append(row)
                    if not row[1]:
                        tqdm.write(f"  {name} {t} seed {row[0]}: {row[4][:150]}")
            wall = time.perf_counter() - t0
            ok = [r[1] for r in res]
            moves = np.array([r[3] for r in res])
            fails = [r[0] for r in res if not r[1]]
            collided = {r[0]: r[2] for r in res if r[2]}
            rows.append(
                f"{name:<8} {t:<4} {seeds:>5} {100 * np.mean(ok):>7.0f}% "
                f"{sum(r[2] for r in res):>10} {moves.mean():>6.0f}±{moves.std():<4.0f}"
                f"  {fails[:8]}  (recipe {prep:.0f} s, runs {wall:.0f} s wall on {jobs}; "
                f"{_load()}; collisions by seed {collided})"
            )
            print(rows[-1], flush=True)
    print(
        f"\n{'template':<8} {'type':<4} {'seeds':>5} {'success':>8} {'collisions':>10} "
        f"{'moves':>10}  failures"
    )
    print("\n".join(rows))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="4,8,16,32,64")
    ap.add_argument(
        "--layouts", default="room,slab", help="room (cube stools), slab (two layers), or both"
    )
    ap.add_argument("--seed", type=int, default=0, help="the scaling runs' seed")
    ap.add_argument("--no-table1", action="store_true")
    ap.add_argument("--warm-only", action="store_true", help="time table1 with the cache as is")
    ap.add_argument("--baseline", help="also time table1 at this git revision (e.g. a954d7f)")
    ap.add_argument("--empty-cache", action="store_true", help="cold = an empty cache")
    ap.add_argument("--templates", action="store_true")
    ap.add_argument("--seeds", type=int, default=100)
    ap.add_argument("--types", default="SRZ")
    ap.add_argument("--names", default="", help="templates, comma separated (default: all)")
    ap.add_argument("--jobs", type=int, default=None, help="processes for --templates")
    a = ap.parse_args(argv)
    if a.templates:
        bench_templates(a.seeds, a.types.split(","), [v for v in a.names.split(",") if v], a.jobs)
        return
    if not a.no_table1:
        bench_table1(not a.warm_only, a.baseline, a.empty_cache)
    sizes = [int(v) for v in a.sizes.split(",") if v]
    for layout in [v for v in a.layouts.split(",") if v] if sizes else []:
        bench_scaling(sizes, layout, a.seed)
        if a.baseline and "ROOMBOTS_PLANNER_TREE" not in os.environ:
            # the same series on the baseline's planner, right after ours
            env = dict(os.environ, ROOMBOTS_PLANNER_TREE=str(_table1_tree(a.baseline)))
            cmd = [sys.executable, __file__, "--no-table1", "--sizes", a.sizes]
            cmd += ["--layouts", layout, "--seed", str(a.seed)]
            subprocess.run(cmd, env=env, check=True)


if __name__ == "__main__":
    main()
