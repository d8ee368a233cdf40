"""What a first assembly computes before its first move, computed ahead into the disk cache: a
type's cloud table and open-floor step table, then each template's recipe in a buildable order
with its seeds' approach maps. The studio runs it in a low-priority process when it starts
(studio.core.warmup), so that a newcomer's first Assemble finds the caches filled; every step
is skipped where the cache already holds it.

    python -m planner.worlds.prepare [TYPE] [TEMPLATE ...]
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from planner.adaptive.room import Room

FIRST_TEMPLATES = ("chair", "table", "stool", "cube16", "bench", "shelf", "sofa")
"""The order templates are prepared in: the studio's first look (the chair) first, the sofa
(the longest) last."""

RESHAPE_PAIRS: tuple[tuple[str, str], ...] = (
    ("bench", "sofa"),
    ("chair", "table"),
    ("stool", "bench"),
    ("table", "shelf"),
    ("chair", "stool"),
)
"""Template reshapes whose maps are shipped (planner.navigation.shipped_maps): the benchmark's
pairs and the MuJoCo one, as `roombots reshape FROM TO` plans and runs them, the longest
first (the sofa's covers that keep bench seeds take about 37 min of map searches on a fresh
install)."""

Step = tuple[str, Callable[[], object]]


def prepare_steps(type_name: str = "SRZ", templates: Sequence[str] = FIRST_TEMPLATES) -> list[Step]:
    """(name, call) of each step, in order: cloud table, floor steps, then per template its
    recipe (solve_recipe, as the studio's editor solves a design) made buildable
    (buildable_recipe, as the assembly job does), which fills its approach maps."""
    from planner.geometry.clouds import cloud_table
    from planner.navigation.floor_steps import floor_table

    def recipe(name: str) -> Callable[[], object]:
        def run() -> object:
            from planner.io.templates import load_template
            from planner.recipes.for_assembly import buildable_recipe
            from planner.recipes.solver import solve_recipe

            _, cells = load_template(name)
            # a generous limit: the machine may be busy, and the default 5 s run out
            return buildable_recipe(solve_recipe(cells, type_name, time_limit_s=60.0))[0]

        return run

    steps: list[Step] = [
        (f"{type_name} clouds", lambda: cloud_table(type_name)),
        (f"{type_name} floor steps", lambda: floor_table(type_name)),
    ]
    return steps + [(f"{type_name} {n}", recipe(n)) for n in templates]


def prepare(
    type_name: str = "SRZ",
    templates: Sequence[str] = FIRST_TEMPLATES,
    progress: Callable[[str, int, int, float], None] | None = None,
) -> dict[str, float]:
    """Every step of prepare_steps; its wall time (s) per step. ``progress(name, done, total,
    seconds)`` after each. A step that fails (a template the type cannot build) is left out:
    the user's own run reports it."""
    from planner.recipes.errors import RecipeError

    steps = prepare_steps(type_name, templates)
    times: dict[str, float] = {}
    for k, (name, call) in enumerate(steps):
        t0 = time.perf_counter()
        try:
            call()
        except RecipeError:
            continue
        times[name] = time.perf_counter() - t0
        if progress is not None:
            progress(name, k + 1, len(steps), times[name])
    return times


def reshape_step(type_name: str, old_name: str, new_name: str) -> Callable[[], object]:
    """The reshape `roombots reshape OLD NEW` runs (seed 0, the baseline too): the old
    template's assembly recipe, the new one at its place, the storage strip beside them."""

    def run() -> object:
        import numpy as np

        from planner.adaptive import place_cells, run_reshape, storage_beside
        from planner.io.templates import load_template
        from planner.recipes.for_assembly import assembly_recipe

        old = assembly_recipe(load_template(old_name).cells, type_name, name=old_name)
        lo = np.array(old.cells).min(axis=0)
        new = list(place_cells(load_template(new_name).cells, (int(lo[0]), int(lo[1])), 0))
        return run_reshape(old, new, storage_beside(old, new))

    return run


def _reshape_job(args: tuple[str, str, str]) -> tuple[str, float]:
    t0 = time.perf_counter()
    reshape_step(*args)()
    return f"{args[1]} -> {args[2]}", time.perf_counter() - t0


def prepare_reshapes(
    type_name: str = "SRZ",
    pairs: Sequence[tuple[str, str]] = RESHAPE_PAIRS,
    progress: Callable[[str, int, int, float], None] | None = None,
    workers: int = 1,
) -> dict[str, float]:
    """Each reshape of ``pairs`` run once (reshape_step), so its maps are in the disk cache,
    on ``workers`` processes; its wall time (s) per pair."""
    import contextlib

    jobs = [(type_name, a, b) for a, b in pairs]
    times: dict[str, float] = {}
    with contextlib.ExitStack() as stack:
        run = map
        if workers > 1 and len(jobs) > 1:
            from concurrent.futures import ProcessPoolExecutor

            run = stack.enter_context(ProcessPoolExecutor(min(workers, len(jobs)))).map
        for k, (name, seconds) in enumerate(run(_reshape_job, jobs)):
            times[name] = seconds
            if progress is not None:
                progress(f"{type_name} {name}", k + 1, len(jobs), seconds)
    return times


def _shape_job(args: tuple[tuple, str, float]) -> bool:
    from planner.recipes.errors import RecipeError
    from planner.recipes.for_assembly import assembly_recipe

    cells, type_name, limit = args
    try:
        assembly_recipe(list(cells), type_name, limit)
    except RecipeError:
        return False
    return True


def prepare_room(room: Room, workers: int = 2, time_limit_s: float = 60.0) -> int:
    """The approach maps of every distinct design of ``room`` (its shape designs, at the
    origin, as piece_recipes solves them) into the disk cache, the designs shared out over
    ``workers`` processes: a room's preparation is a few designs' map searches, on every core.
    Returns how many distinct designs it prepared; piece_recipes then reads their maps."""
    from concurrent.futures import ProcessPoolExecutor

    from planner.adaptive.room import place_cells

    shapes = sorted(
        {tuple(place_cells(p.cells, (0, 0), 0)) for p in room.pieces if p.recipe is None},
        key=len,
        reverse=True,
    )
    jobs = [(s, room.type_name, time_limit_s) for s in shapes]
    if workers > 1 and len(jobs) > 1:
        # the type's clouds and floor steps first, once, not by every process at once
        for _, call in prepare_steps(room.type_name, ())[:2]:
            call()
        with ProcessPoolExecutor(min(workers, len(jobs))) as pool:
            list(pool.map(_shape_job, jobs))
    else:
        for j in jobs:
            _shape_job(j)
    return len(jobs)


def main(argv: Sequence[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    type_name = args[0] if args else "SRZ"
    templates = tuple(args[1:]) or FIRST_TEMPLATES

    def say(name: str, done: int, total: int, seconds: float) -> None:
        print(f"prepared {name} ({done}/{total}, {seconds:.1f} s)", flush=True)

    prepare(type_name, templates, say)
    return 0


if __name__ == "__main__":
    sys.exit(main())
