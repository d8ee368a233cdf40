"""The paper's Table I experiment: 4 metamodules ~20 cells from a 16-cell cube-like goal, 3
initial conditions, 4 types x the paper's 3 strategies, in two modes, plus ours beside them.

Modes (docs/assembly.md, "Paper mode"): ``paper``, the paper's strategies as the paper
describes them (planner.control.paper_mode); ``augmented``, the paper's force fields on our
navigation (planner.control.controller); ``ours``, our strategy. Collisions are counted the same
way in every mode (planner.worlds.collisions)."""

from __future__ import annotations

import functools
import hashlib
import os
import pathlib
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import TYPE_CHECKING, Any, Literal

from planner.control.force import OUR_STRATEGY, PAPER_STRATEGIES, StrategyName
from planner.geometry.metamodule import TYPE_NAMES

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe

CONDITIONS = (0, 1, 2)
STRATEGY_COLUMNS: tuple[StrategyName, ...] = (*PAPER_STRATEGIES, OUR_STRATEGY)
Mode = Literal["paper", "augmented", "ours"]
MODES: tuple[Mode, ...] = ("paper", "augmented", "ours")
MODE_STRATEGIES: dict[Mode, tuple[StrategyName, ...]] = {
    "paper": PAPER_STRATEGIES,
    "augmented": PAPER_STRATEGIES,
    "ours": (OUR_STRATEGY,),
}
"""The strategies each mode runs."""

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
Job = tuple[Mode, str, StrategyName, int]
"""(mode, type, strategy, condition)."""


def goal_recipe(type_name: str) -> Recipe:
    """Table I's goal (the cube16 template) as a recipe of ``type_name``, seeds in approach order:
    every mode's one fixed order per type (docs/assembly.md, "Paper mode").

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


def prepare_type(type_name: str, modes: tuple[Mode, ...] = MODES) -> None:
    """A type's recipe, into the disk cache (building, when cold, its cloud table and its seeds'
    approach maps), and for our strategy its open-floor step table (built here once rather than
    by both processes at once in the middle of the runs)."""
    from planner.navigation.floor_steps import floor_table

    goal_recipe(type_name)
    if "ours" in modes:
        floor_table(type_name)


@functools.cache
def _recipe(type_name: str) -> Recipe:
    """goal_recipe once per process (from the disk cache that prepare_type filled)."""
    return goal_recipe(type_name)


def run_one(job: Job) -> Table1Run:
    """One run of the experiment: (mode, type, strategy, condition)."""
    from planner.control.controller import Controller
    from planner.control.paper_mode import PaperController
    from planner.worlds.assemble import assembly_world
    from planner.worlds.collisions import colliding_pairs

    mode, type_name, strategy, condition = job
    if strategy not in MODE_STRATEGIES[mode]:
        raise ValueError(f"mode {mode!r} runs {', '.join(MODE_STRATEGIES[mode])}, not {strategy!r}")
    paper = mode == "paper"
    recipe = _recipe(type_name)
    world = assembly_world(
        recipe,
        strategy,
        seed=condition,
        condition=condition,
        controller=PaperController if paper else Controller,
    )
    r = world.run()
    pairs = colliding_pairs(world.collision_log)
    n = len(r.moves_per_metamodule)
    return {
        "mode": mode,
        "type": type_name,
        "strategy": strategy,
        "condition": condition,
        "success": r.success,
        "moves_mean": r.moves_total / n,
        "moves_total": r.moves_total,
        "collisions": len(pairs),
        "colliding_pairs": [list(pair) for pair in pairs],
        "bumps": r.collisions,
        "deadlock": r.deadlock,
        "sim_time_s": r.sim_time_s,
        "wall_time_s": r.wall_time_s,
        "seed_feet": [list(s.foot) for s in recipe.seeds],
        "folds": [
            {"t": round(t.t_end, 3), "mm": t.metamodule}
            for t in r.trace
            if t.kind == "fold" and not t.collided
        ],
        "bump_log": [
            {"t": round(e["time"], 3), "mm": e["metamodules"][0]} for e in world.collision_log
        ],
        "trace": [
            {"t": t.t_start, "mm": t.metamodule, "cell": t.start["cell"], "force": t.force}
            for t in r.trace
            if t.kind == "step" and not t.collided
        ],
    }


def table_jobs(modes: tuple[Mode, ...] = MODES) -> list[Job]:
    """Every run of ``modes``, in table order: mode, type, strategy, condition."""
    return [
        (m, t, s, c)
        for m in modes
        for t in TYPE_NAMES
        for s in MODE_STRATEGIES[m]
        for c in CONDITIONS
    ]


def run_table1(
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    modes: tuple[Mode, ...] = MODES,
) -> list[Table1Run]:
    """Every run of ``modes`` (paper 36, augmented 36, ours 12), in table order (table_jobs).

    Each type's recipes (and with them, for our navigation, its seeds' approach maps) and floor
    step table are built once, into the disk cache, the four types on the pool; then the runs
    go to ``workers`` processes one at a time, longest first (LONGEST_FIRST), so that neither
    process waits for the other at the end (PAR's runs are the longest)."""
    for m in modes:
        if m not in MODES:
            raise ValueError(f"unknown mode {m!r}; valid: {', '.join(MODES)}")
    workers = workers or min(2, os.cpu_count() or 1)
    rank = {t: i for i, t in enumerate(LONGEST_FIRST)}
    order = table_jobs(modes)
    jobs = sorted(order, key=lambda j: rank[j[1]])
    total = len(jobs)
    done: dict[Job, Table1Run] = {}

    def collect(res: Table1Run) -> None:
        done[(res["mode"], res["type"], res["strategy"], res["condition"])] = res
        if progress:
            progress(len(done), total)

    prepare = functools.partial(prepare_type, modes=modes)
    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            # the recipes stay in the processes (the parent would have to load the solver to
            # unpickle them): each run's process reads its type's recipe from the disk cache
            list(pool.map(prepare, LONGEST_FIRST))
            futures = [pool.submit(run_one, j) for j in jobs]
            for f in as_completed(futures):
                collect(f.result())
    else:
        for j in jobs:
            collect(run_one(j))
    return [done[k] for k in order]
