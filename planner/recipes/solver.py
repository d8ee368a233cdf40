"""Automatic seeding recipes: a voxel shape -> ordered, buildable seeds (docs/recipes.md).

solve_recipe checks the shape (planner.recipes.errors), lists the placements of the type that fit
(planner.recipes.placements), finds an exact cover whose support does not loop (cover), then orders the
seeds so that every stage stands on the floor and every seed can still be reached and folded into
(planner.recipes.order). When a cover cannot be ordered it is forbidden and the next cover is tried,
until the time limit.
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from planner.geometry.clouds import cloud_table
from planner.geometry.lattice import PITCH_M
from planner.geometry.metamodule import TYPE_NAMES
from planner.geometry.shapes import SHAPES
from planner.recipes.arrivals import Arrivals, seed_arrivals
from planner.recipes.cover import (
    FOUND,
    INFEASIBLE,
    CoverModel,
    CoverStatus,
    floor_distance,
    max_partial_cover,
    monotone_support,
    support_cycles,
)
from planner.recipes.errors import (
    RecipeError,
    count_error,
    floating_error,
    normalize_cells,
)
from planner.recipes.order import order_seeds
from planner.recipes.placements import CellIndex, candidates, placement_catalogue

Cell = tuple[int, int, int]
SeedCells = tuple[Cell, Cell, Cell, Cell]


def as_cell(v: Iterable[int]) -> Cell:
    """A cell (i, j, k) of Python ints from any three integers."""
    i, j, k = (int(x) for x in v)
    return (i, j, k)


def as_seed_cells(cells: Iterable[Iterable[int]]) -> SeedCells:
    """A seed's four cells as cells (foot first)."""
    a, b, c, d = (as_cell(v) for v in cells)
    return (a, b, c, d)


@dataclass(frozen=True)
class Seed:
    """One metamodule of a recipe, in build order."""

    order: int
    shape: str
    cells: SeedCells
    """The four cells, foot (cube 0, M1.A) first, head (cube 3, M2.B) last."""
    foot_face: Cell
    """Outward normal of the foot end face: (0, 0, -1) on the floor, else towards support."""
    config: int
    """Lattice configuration index (foot fixed)."""
    foot_rot: int
    """Index into lattice.ROTATIONS of the foot part."""
    support: int
    """Order of the seed whose cell the foot rests on, -1 for the floor."""
    arrival: int
    """A configuration the metamodule can arrive in (foot on the connector) and fold from."""

    @property
    def foot(self) -> Cell:
        return self.cells[0]


@dataclass(frozen=True)
class Recipe:
    name: str
    type_name: str
    pitch_m: float
    seeds: tuple[Seed, ...]
    solve_time_s: float = 0.0
    solver: str = "cp-sat"
    groups: tuple[int, ...] = ()
    """A room's recipe (planner.adaptive): the piece each seed belongs to, by seed order. The
    pieces are built at the same time, each in its own order; empty: one piece."""

    @property
    def cells(self) -> list[Cell]:
        """Every cell of the shape, sorted."""
        return sorted(c for s in self.seeds for c in s.cells)

    def shapes_used(self) -> dict[str, int]:
        counts = {s: 0 for s in SHAPES}
        for seed in self.seeds:
            counts[seed.shape] += 1
        return {s: n for s, n in counts.items() if n}


def _removable(cells: np.ndarray, count: int) -> np.ndarray:
    """Up to ``count`` cell indices, high ones first, that can go without stranding others."""
    keep = np.ones(len(cells), dtype=bool)
    out: list[int] = []
    order = np.lexsort((cells[:, 1], cells[:, 0], -cells[:, 2]))
    for i in order.tolist()[: 8 * count + 8]:
        if len(out) == count:
            break
        keep[i] = False
        rest = cells[keep]
        if len(rest) and (floor_distance(rest, CellIndex(rest)) >= 0).all():
            out.append(i)
        else:
            keep[i] = True
    return np.array(out, dtype=np.int64)


def check_shape(cells) -> np.ndarray:
    """Normalised cells, or the first RecipeError a shape fails regardless of type."""
    v = normalize_cells(cells)
    dist = floor_distance(v, CellIndex(v))
    err = floating_error(v, dist)
    if err is None:
        err = count_error(v, _removable(v, len(v) % 4) if len(v) % 4 else np.empty(0, int))
    if err is not None:
        raise err
    return v


@dataclass(frozen=True)
class _Attempt:
    recipe: Recipe | None
    status: CoverStatus
    stuck_cells: tuple[Cell, ...] = ()
    covers_rejected: int = 0
    """Covers found whose seeds could not be put in a buildable order."""
    placements: tuple[int, ...] = ()
    """The recipe's placements (candidate indices), one per seed in the recipe's order."""


def _make_recipe(v, cand, chosen, order, arrival, type_name, name, t0) -> Recipe:
    cat = placement_catalogue(type_name)
    rank = {chosen[s]: k for k, s in enumerate(order)}
    owner = {}
    for p in chosen:
        for c in cand.cell_idx[p].tolist():
            owner[c] = p
    seeds = []
    for k, s in enumerate(order):
        p = chosen[s]
        e = int(cand.entry[p])
        sup = int(cand.support[p])
        face = cat.foot_face[e]
        seeds.append(
            Seed(
                order=k,
                shape=SHAPES[int(cat.shape[e])],
                cells=as_seed_cells(v[c] for c in cand.cell_idx[p]),
                foot_face=as_cell(face),
                config=int(cat.config[e]),
                foot_rot=int(cat.foot_rot[e]),
                support=-1 if sup < 0 else rank[owner[sup]],
                arrival=int(arrival[k]),
            )
        )
    return Recipe(
        name=name,
        type_name=type_name,
        pitch_m=PITCH_M,
        seeds=tuple(seeds),
        solve_time_s=time.perf_counter() - t0,
    )


class _Search:
    """What one solve learns across its cover attempts (explicit state, one per solve)."""

    def __init__(self, v: np.ndarray, type_name: str, deadline: float) -> None:
        self.v = v
        self.type_name = type_name
        self.deadline = deadline
        self.index = CellIndex(v)
        self.cand = candidates(v, type_name, self.index)
        self.nogoods: list[list[int]] = []
        """Covers that could not be ordered: never tried again, whichever model runs."""
        self.arrivals: dict[int, Arrivals] = {}
        self.stuck: tuple[Cell, ...] = ()

    def seed_arrivals(self, p: int) -> Arrivals:
        if p not in self.arrivals:
            cat = placement_catalogue(self.type_name)
            e = int(self.cand.entry[p])
            self.arrivals[p] = seed_arrivals(
                self.type_name,
                self.cand.foot[p],
                int(cat.foot_rot[e]),
                int(cat.config[e]),
                self.cand.cell_idx[p],
                self.index,
            )
        return self.arrivals[p]

    def try_covers(
        self,
        keep,
        name: str,
        t0: float,
        prefer: Sequence[int] = (),
        keep_most: Mapping[int, int] | None = None,
        reward: Mapping[int, int] | None = None,
    ) -> _Attempt:
        """Covers from one candidate set, each ordered, until one orders or none is left;
        ``prefer``: placements to keep most of (CoverModel.prefer); ``keep_most``: a standing
        structure's placements to keep most of (CoverModel.keep_most); ``reward``: a weight per
        placement, the cover of the largest total weight first (CoverModel.reward)."""
        cand, v = self.cand, self.v
        model = CoverModel(len(v), cand, keep)
        if reward is not None:
            model.reward(reward)
        elif keep_most is not None:
            model.keep_most(keep_most)
        else:
            model.prefer(prefer)
        allowed = set(np.flatnonzero(keep).tolist()) if keep is not None else None
        for bad in self.nogoods:
            if allowed is None or allowed.issuperset(bad):
                model.add_nogood(bad)
        while True:
            res = model.solve(self.deadline - time.perf_counter())
            if res.status != FOUND:
                return _Attempt(
                    recipe=None,
                    status=res.status,
                    stuck_cells=self.stuck,
                    covers_rejected=len(self.nogoods),
                )
            cycles = support_cycles(cand, res.chosen, len(v))
            if cycles:
                for cyc in cycles:
                    model.add_nogood(cyc)
                continue
            chosen = list(res.chosen)
            arr = [self.seed_arrivals(p) for p in chosen]
            order = order_seeds(v, cand.cell_idx[chosen], cand.support[chosen], arr, self.deadline)
            if order.order:
                recipe = _make_recipe(
                    v, cand, chosen, order.order, order.arrival, self.type_name, name, t0
                )
                placements = tuple(chosen[s] for s in order.order)
                return _Attempt(
                    recipe=recipe,
                    status=FOUND,
                    stuck_cells=(),
                    covers_rejected=len(self.nogoods),
                    placements=placements,
                )
            self.stuck = tuple(as_cell(v[c]) for s in order.stuck for c in cand.cell_idx[chosen[s]])
            if order.timed_out:
                return _Attempt(
                    recipe=None,
                    status="timeout",
                    stuck_cells=self.stuck,
                    covers_rejected=len(self.nogoods),
                )
            self.nogoods.append(chosen)
            model.add_nogood(chosen)


def _solve(v: np.ndarray, type_name: str, deadline: float, name: str, t0: float) -> _Attempt:
    search = _Search(v, type_name, deadline)
    mono = monotone_support(search.cand, floor_distance(v, search.index))
    first = search.try_covers(mono, name, t0)
    if first.status != INFEASIBLE:
        return first
    # the monotone restriction may have cut every cover: try all placements, loops cut lazily
    return search.try_covers(None, name, t0)


def _check_arguments(type_name: str, time_limit_s) -> None:
    """RecipeError "invalid" for a bad type or time limit; then the one-time load (or first
    build) of the cloud table, which is not part of the search."""
    if not isinstance(time_limit_s, int | float) or not 0 <= time_limit_s <= 3600:
        raise RecipeError("invalid", f"time_limit_s must be 0 to 3600 s, got {time_limit_s!r}")
    if type_name not in TYPE_NAMES:
        raise RecipeError(
            "invalid", f"unknown metamodule type {type_name!r}; valid: {', '.join(TYPE_NAMES)}"
        )
    cloud_table(type_name)


class Cover(NamedTuple):
    """CoverSearch.next's answer."""

    recipe: Recipe
    placements: tuple[int, ...]
    """The recipe's placements (candidate indices), one per seed in the recipe's order."""


class CoverSearch:
    """Recipes of one shape, one cover after another, for a caller that checks more than
    planner.recipes.order does and forbids what fails (planner.recipes.for_assembly checks the approach
    maps). The first is solve_recipe's recipe."""

    def __init__(self, cells, type_name: str, time_limit_s: float, name: str = "design") -> None:
        _check_arguments(type_name, time_limit_s)
        self.t0 = time.perf_counter()
        self.name = name
        v = check_shape(cells)
        self.search = _Search(v, type_name, self.t0 + float(time_limit_s))
        self.keep = monotone_support(self.search.cand, floor_distance(v, self.search.index))
        self.last_status: CoverStatus = FOUND
        """How the last ``next`` ended: FOUND, INFEASIBLE (no cover is left: proved) or a
        timeout."""

    def next(
        self,
        prefer: Sequence[int] = (),
        keep_most: Mapping[int, int] | None = None,
        reward: Mapping[int, int] | None = None,
    ) -> Cover | None:
        """The next recipe and its placements (candidate indices, one per seed), keeping most
        of ``prefer`` (or of a standing structure, ``keep_most``: CoverModel.keep_most; or of
        the largest total ``reward``: CoverModel.reward); None when no cover is left or the
        time is up."""
        att = self.search.try_covers(self.keep, self.name, self.t0, prefer, keep_most, reward)
        if att.recipe is None and att.status == INFEASIBLE and self.keep is not None:
            self.keep = None  # as _solve: every placement, loops cut lazily
            att = self.search.try_covers(None, self.name, self.t0, prefer, keep_most, reward)
        self.last_status = att.status
        return None if att.recipe is None else Cover(recipe=att.recipe, placements=att.placements)

    def forbid(self, placements: Sequence[int]) -> None:
        """Never choose all of ``placements`` together again."""
        self.search.nogoods.append(list(placements))


def _uncovered_hint(v: np.ndarray, type_name: str, limit_s: float) -> list[Cell]:
    index = CellIndex(v)
    cand = candidates(v, type_name, index)
    hit = np.zeros(len(v), dtype=bool)
    hit[cand.cell_idx.ravel()] = True
    if not hit.all():
        return [as_cell(c) for c in v[~hit]]
    mono = monotone_support(cand, floor_distance(v, index))
    left = max_partial_cover(len(v), cand, mono, limit_s)
    return [] if left is None else [as_cell(c) for c in v[left]]


def solve_recipe(cells, type_name: str, time_limit_s: float = 5.0, name: str = "design") -> Recipe:
    """A seeding recipe for the voxel set ``cells`` built from ``type_name`` metamodules.

    Raises RecipeError (code, message, cells, other_types) when there is none, or when the time
    limit stopped the search first (code "timeout"). The limit bounds the search; a shape the
    type cannot build takes longer, since the other types are tried and the cells to highlight
    are computed (up to about 2 s per type and 0.5 s more).
    """
    _check_arguments(type_name, time_limit_s)
    t0 = time.perf_counter()
    v = check_shape(cells)
    deadline = t0 + float(time_limit_s)
    att = _solve(v, type_name, deadline, name, t0)
    if att.recipe is not None:
        return att.recipe
    if att.status != INFEASIBLE:
        raise RecipeError(
            "timeout",
            f"the solver ran out of time ({time_limit_s:g} s) before finding a recipe for "
            f"{type_name}; that does not mean there is none: allow more time, or simplify "
            "the shape",
            att.stuck_cells,
        )
    # no recipe with this type: proved when no cover exists; when covers exist but none could
    # be ordered within the search budget, strong evidence. Which cells, and who can build it?
    others, unknown = [], []
    for t in TYPE_NAMES:
        if t == type_name:
            continue
        start = time.perf_counter()
        limit = min(2.0, max(0.5, time_limit_s / 3))
        other = _solve(v, t, start + limit, name, start)
        if other.recipe is not None:
            others.append(t)
        elif other.status != INFEASIBLE:
            unknown.append(t)
    if att.covers_rejected:
        hint = list(att.stuck_cells)
        why = (
            f"{att.covers_rejected} way(s) to cut it into {type_name} metamodules were found, "
            "but each leaves a seed that cannot be folded into once the seeds before it are "
            "in place (highlighted)"
        )
    else:
        hint = _uncovered_hint(v, type_name, min(0.5, max(0.2, time_limit_s / 10)))
        why = (
            f"the shape cannot be cut into {type_name} metamodules standing on the floor or "
            "on earlier seeds; the highlighted cells are left over by the largest partial "
            "cover"
        )
    if others:
        alt = f"; types that can build it: {', '.join(others)}"
    else:
        alt = "; no other type can build it either: change the highlighted cells"
        if unknown:
            alt = (
                f"; no other type found a recipe ({', '.join(unknown)} ran out of time): "
                "change the highlighted cells"
            )
    raise RecipeError("type", f"{type_name} cannot build this shape: {why}{alt}", hint, others)
