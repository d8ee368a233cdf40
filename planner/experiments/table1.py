"""The paper's Table I experiment: 4 metamodules ~20 cells from a 16-cell cube-like goal, 3
initial conditions, 4 types x the paper's 3 strategies (36 runs), plus ours beside them."""

from __future__ import annotations

import functools
import hashlib
import os
import pathlib
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import TYPE_CHECKING, Any

import numpy as np

from planner.control.force import OUR_STRATEGY, PAPER_STRATEGIES, StrategyName
from planner.geometry.metamodule import TYPE_NAMES

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe

CONDITIONS = (0, 1, 2)
STRATEGY_COLUMNS: tuple[StrategyName, ...] = (*PAPER_STRATEGIES, OUR_STRATEGY)

PAPER = {
    # (moves per metamodule, result) per condition; result: "ok", "*" dead-lock, or collisions
    ("PAR", "greedy"): [(33, "*"), (27, "ok"), (44, "*")],
    ("PAR", "slope"): [(66, "*"), (38, 2), (31, "*")],
    ("PAR", "step"): [(61, "*"), (37, 2), (47, "*")],
    ("PER", "greedy"): [(31, "*"), (23, "ok"), (25, "*")],
    ("PER", "slope"): [(39, "*"), (24, 1), (26, "ok")],
    ("PER", "step"): [(29, "ok"), (27, 1), (20, "ok")],
    ("SRS", "greedy"): [(18, "ok"), (22, "ok"), (22, "ok")],
    ("SRS", "slope"): [(38, "*"), (26, 3), (28, 5)],
    ("SRS", "step"): [(26, "ok"), (27, "ok"), (27, 1)],
    ("SRZ", "greedy"): [(24, "ok"), (23, 1), (22, "ok")],
    ("SRZ", "slope"): [(23, "ok"), (24, "ok"), (26, "ok")],
    ("SRZ", "step"): [(34, 1), (23, "ok"), (25, "ok")],
}
"""Table I of the paper (blank result cells of the source read as successes)."""

Table1Run = dict[str, Any]
"""One run's JSON record (type, strategy, condition, success, moves, collisions, trace, ...), as
tests/golden/table1_runs.json and docs/results/ keep them."""
Job = tuple[str, StrategyName, int]
"""(type, strategy, condition)."""


def goal_recipe(type_name: str) -> Recipe:
    """Table I's goal (the cube16 template) as a recipe of ``type_name``, seeds in approach order.

    Cached on disk ($ROOMBOTS_CACHE/recipes/) under a hash of the template, the type's
    kinematics and the source of every planner module (any change to the solver or the seed
    order rebuilds it): a warm table then neither loads the solver nor solves."""
    from planner.geometry.clouds import cache_dir, cached_pickle, kinematics_key
    from planner.io.templates import load_template, template_path

    blob = repr(
        (
            "table1-recipe-v1",
            type_name,
            kinematics_key(type_name),
            template_path("cube16").read_bytes(),
            _planner_source_hash(),
        )
    )
    path = (
        cache_dir()
        / "recipes"
        / f"cube16-{type_name}-{hashlib.sha256(blob.encode()).hexdigest()[:20]}.pkl"
    )

    def build() -> Recipe:
        from planner.recipes.build_order import approach_order
        from planner.recipes.solver import solve_recipe

        _, cells = load_template("cube16")
        # a generous limit: on a loaded machine the default 5 s can run out
        return approach_order(solve_recipe(cells, type_name, time_limit_s=60.0))

    return cached_pickle(path, build)


@functools.cache
def _planner_source_hash() -> str:
    here = pathlib.Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for p in sorted(here.rglob("*.py")) + sorted((here / "io" / "schemas").glob("*")):
        h.update(p.relative_to(here).as_posix().encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()


LONGEST_FIRST = ("PAR", "PER", "SRZ", "SRS")
"""The types in the order their runs are handed out: PAR's take longest (its dead-locks run
the full dead-lock time), SRS's are the shortest; with the short runs last, the two processes
finish within about one run of each other."""


def prepare_type(type_name: str) -> None:
    """A type's recipe, into the disk cache (building, when cold, its cloud table and its seeds'
    approach maps), and its open-floor step table (our strategy's; built here once rather than
    by both processes at once in the middle of the runs)."""
    from planner.navigation.floor_steps import floor_table

    goal_recipe(type_name)
    floor_table(type_name)


@functools.cache
def _recipe(type_name: str) -> Recipe:
    """goal_recipe once per process (from the disk cache that prepare_type filled)."""
    return goal_recipe(type_name)


def run_one(job: Job) -> Table1Run:
    """One run of the experiment: (type, strategy, condition)."""
    from planner.worlds.assemble import run_assembly

    type_name, strategy, condition = job
    recipe = _recipe(type_name)
    r = run_assembly(recipe, strategy, seed=condition, condition=condition, reorder=False)
    n = len(r.moves_per_metamodule)
    return {
        "type": type_name,
        "strategy": strategy,
        "condition": condition,
        "success": r.success,
        "moves_mean": r.moves_total / n,
        "moves_total": r.moves_total,
        "collisions": r.collisions,
        "deadlock": r.deadlock,
        "sim_time_s": r.sim_time_s,
        "wall_time_s": r.wall_time_s,
        "trace": [
            {"t": t.t_start, "mm": t.metamodule, "cell": t.start["cell"], "force": t.force}
            for t in r.trace
            if t.kind == "step" and not t.collided
        ],
    }


def run_table1(
    workers: int | None = None, progress: Callable[[int, int], None] | None = None
) -> list[Table1Run]:
    """Every run of the experiment (48: 4 types x 4 strategies x 3 conditions), in table order.

    Each type's recipe (and with it its seeds' approach maps) and floor step table are built
    once, into the disk cache, the four types on the pool; then the 48 runs go to ``workers``
    processes one at a time, longest first (LONGEST_FIRST), so that neither process waits for
    the other at the end (PAR's runs are the longest)."""
    workers = workers or min(2, os.cpu_count() or 1)
    jobs: list[Job] = [
        (t, s, c) for t in LONGEST_FIRST for s in STRATEGY_COLUMNS for c in CONDITIONS
    ]
    total = len(jobs)
    done: dict[Job, Table1Run] = {}

    def collect(res: Table1Run) -> None:
        done[(res["type"], res["strategy"], res["condition"])] = res
        if progress:
            progress(len(done), total)

    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            # the recipes stay in the processes (the parent would have to load the solver to
            # unpickle them): each run's process reads its type's recipe from the disk cache
            list(pool.map(prepare_type, LONGEST_FIRST))
            futures = [pool.submit(run_one, j) for j in jobs]
            for f in as_completed(futures):
                collect(f.result())
    else:
        for j in jobs:
            collect(run_one(j))
    order: list[Job] = [(t, s, c) for t in TYPE_NAMES for s in STRATEGY_COLUMNS for c in CONDITIONS]
    return [done[k] for k in order]


def _cell(success: bool, collisions: int, deadlock: bool) -> str:
    if not success:
        return "*"
    return str(collisions) if collisions else "ok"


def table1_markdown(runs: list[Table1Run]) -> str:
    """The table laid out like the paper's: per type, per strategy, per condition, moves per
    metamodule and the result (ok, * for a dead-lock, or the number of collisions)."""
    by = {(r["type"], r["strategy"], r["condition"]): r for r in runs}
    lines = [
        "# Table I, regenerated",
        "",
        "Each cell: average moves per metamodule / result (`ok` = assembled without collision,",
        "a number = assembled with that many collisions, `*` = dead-lock). Ours and the paper's",
        "(in brackets) side by side; `reserve` is our strategy, which the paper does not have.",
        "",
    ]
    header = (
        "| type | "
        + " | ".join(
            f"{s} exp{3 * k + c + 1}" for k, s in enumerate(STRATEGY_COLUMNS) for c in CONDITIONS
        )
        + " |"
    )
    lines += [header, "|" + "---|" * (1 + len(STRATEGY_COLUMNS) * len(CONDITIONS))]
    for t in TYPE_NAMES:
        cells = []
        for s in STRATEGY_COLUMNS:
            for c in CONDITIONS:
                r = by.get((t, s, c))
                ours = (
                    f"{r['moves_mean']:.0f} / {_cell(r['success'], r['collisions'], r['deadlock'])}"
                    if r
                    else "-"
                )
                paper = PAPER.get((t, s))
                if paper:
                    m, res = paper[c]
                    ours += f" ({m} / {res})"
                cells.append(ours)
        lines.append(f"| {t} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "## Summary",
        "",
        "| strategy | assembled | collision-free | moves/metamodule | collisions | paper assembled |",
        "|---|---|---|---|---|---|",
    ]
    for s in STRATEGY_COLUMNS:
        rs = [r for r in runs if r["strategy"] == s]
        ok = sum(r["success"] for r in rs)
        free = sum(r["success"] and r["collisions"] == 0 for r in rs)
        moves = np.mean([r["moves_mean"] for r in rs if r["success"]]) if ok else float("nan")
        coll = sum(r["collisions"] for r in rs)
        paper = [res for (t, st), v in PAPER.items() if st == s for (_, res) in v]
        pap = f"{sum(x != '*' for x in paper)} of {len(paper)}" if paper else "-"
        lines.append(
            f"| {s} | {ok} of {len(rs)} | {free} of {len(rs)} | {moves:.1f} | {coll} | {pap} |"
        )
    lines += ["", "| type | assembled (paper's 3 strategies) | paper |", "|---|---|---|"]
    for t in TYPE_NAMES:
        rs = [r for r in runs if r["type"] == t and r["strategy"] in PAPER_STRATEGIES]
        paper = [res for (tt, st), v in PAPER.items() if tt == t for (_, res) in v]
        lines.append(
            f"| {t} | {sum(r['success'] for r in rs)} of {len(rs)} | {sum(x != '*' for x in paper)} of {len(paper)} |"
        )
    return "\n".join(lines) + "\n"
