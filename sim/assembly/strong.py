"""Strong recipes: covers chosen by the strength model and checked by the load test
(docs/loadtest.md, "Strong recipes").

``strong_recipe`` asks the recipe solver for the cover of a shape that scores best under the
strength model (planner.recipes.strength: both ends latched, feet on what is below, columns,
no hanging metamodules; the loaded cells count double), load-tests it, and returns the first
that holds. A cover that fails is forbidden, and the placements of the metamodules that held
its overloaded parts lose reward in proportion to how far they were over, so the next cover
differs where the last one broke. When the solver has no cover left, every cover of the shape
was tested and none holds: that is the proof, and the weakest cells are those of the parts the
best of them overloads.
"""

from __future__ import annotations

import re
import time
from collections.abc import Callable
from dataclasses import dataclass

from planner.recipes.cover import INFEASIBLE
from planner.recipes.solver import CoverSearch, Recipe
from planner.recipes.strength import StrengthWeights, placement_features, strength_reward
from sim.assembly.loads import LoadCase, builtin_load
from sim.assembly.loadtest import LoadResult, Ratings, load_test
from sim.assembly.stands import recipe_states

Cell = tuple[int, int, int]

MAX_CANDIDATES = 24
"""Covers load-tested before giving up (each a few seconds, the sofa's 13 s): the shelf holds at
the 19th."""

PENALTY = 8
"""Reward taken from a metamodule's placement per unit of ratio over 1 of a part it holds."""

_MM = re.compile(r"mm(\d+)\.")


@dataclass(frozen=True)
class Candidate:
    """One cover the strong search load-tested."""

    recipe: Recipe
    result: LoadResult
    score: int
    """The cover's total reward in the strength model, before any penalties."""


@dataclass(frozen=True)
class StrongResult:
    recipe: Recipe | None
    """The first candidate that holds, or None."""
    result: LoadResult | None
    """Its load test (or the least overloaded candidate's when none holds)."""
    tried: tuple[Candidate, ...]
    exhausted: bool
    """The solver had no cover left: every cover of the shape was tested."""
    weakest_cells: tuple[Cell, ...]
    """When none holds: the cells of the parts the least overloaded candidate overloads."""
    wall_s: float

    @property
    def holds(self) -> bool:
        return self.recipe is not None


def loaded_cells(case: LoadCase) -> list[Cell]:
    """The cells a load case presses on."""
    out = [f.cell for f in case.forces]
    for b in case.bodies:
        out.extend(b.cells)
    for p in case.plates:
        out.extend(p.cells)
    return sorted(set(out))


def _worst(c: Candidate) -> float:
    return max(c.result.max_torque_ratio, c.result.max_connector_ratio)


def strong_recipe(
    cells,
    type_name: str,
    load: str | LoadCase,
    time_limit_s: float = 600.0,
    max_candidates: int = MAX_CANDIDATES,
    ratings: Ratings | None = None,
    weights: StrengthWeights | None = None,
    name: str = "design",
    progress: Callable[[int, Candidate], None] | None = None,
) -> StrongResult:
    """The first cover of ``cells`` by the strength model that holds ``load`` (a built-in name or
    a LoadCase), trying at most ``max_candidates`` covers within ``time_limit_s`` (the load tests
    count). ``progress(k, candidate)`` is called after each load test."""
    t0 = time.perf_counter()
    search = CoverSearch(cells, type_name, time_limit_s, name)
    case = load if isinstance(load, LoadCase) else builtin_load(load, search.search.v)
    s = search.search
    features = placement_features(s.v, type_name, s.cand, s.index, loaded_cells(case))
    base = strength_reward(features, weights)
    reward = dict(base)
    tried: list[Candidate] = []
    exhausted = False
    while len(tried) < max_candidates and time.perf_counter() - t0 < time_limit_s:
        cover = search.next(reward=reward)
        if cover is None:
            exhausted = search.last_status == INFEASIBLE
            break
        res = load_test(recipe_states(cover.recipe), case, ratings=ratings)
        cand = Candidate(cover.recipe, res, sum(base.get(p, 0) for p in cover.placements))
        tried.append(cand)
        if progress is not None:
            progress(len(tried), cand)
        if res.verdict == "holds":
            return StrongResult(
                cover.recipe, res, tuple(tried), False, (), time.perf_counter() - t0
            )
        search.forbid(cover.placements)
        for part in res.overloaded:
            for m in {int(k) for k in _MM.findall(part.name)}:
                p = cover.placements[m]
                reward[p] = reward.get(p, 0) - int(round(PENALTY * (part.ratio - 1.0))) - 1
    best = min(tried, key=_worst) if tried else None
    weakest: tuple[Cell, ...] = ()
    if best is not None:
        weakest = tuple(sorted({c for p in best.result.overloaded for c in p.cells}))
    return StrongResult(
        None,
        None if best is None else best.result,
        tuple(tried),
        exhausted,
        weakest,
        time.perf_counter() - t0,
    )


__all__ = ["MAX_CANDIDATES", "Candidate", "StrongResult", "loaded_cells", "strong_recipe"]
