"""Reshaping a built piece of furniture into another in place (docs/adaptive.md).

The plan, made before the run and known to every controller, as a recipe is:

1. a cover of the new shape that keeps most of the old piece's metamodules where they are,
   same cells and configuration: an objective of the exact-cover model (CoverModel.keep_most),
   a metamodule kept only if the one its foot rests on is kept;
2. the order in which the others leave: the old piece taken apart with the kept ones fixed
   (disassembly_order), so that nothing rests on a leaver or stands over it when it goes and
   its approach map opens to the floor; each leaver's way off is planned on the structure as it
   then stands (planner.navigation.way_off), clear of where the earlier leavers wait;
3. the new seeds in a build order after the kept ones (disassembly_order again, kept fixed);
4. which leaver takes which new seed (nearest first, in build order); the extra leavers park in
   storage, the missing metamodules come from it.

Metamodules are numbered: the old piece's seeds in its order, then the storage ones.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from planner.control.roles import Plan, Role
from planner.geometry.kinematics import FOOT
from planner.navigation.moves import MetamoduleState
from planner.navigation.occupancy import OccupancyGrid
from planner.navigation.way_off import Box, way_off
from planner.recipes.build_order import MapCheck, disassembly_order, reordered
from planner.recipes.errors import RecipeError
from planner.recipes.for_assembly import assembly_recipe
from planner.recipes.placements import placement_catalogue
from planner.recipes.solver import Cell, CoverSearch, Recipe, Seed, as_cell, as_seed_cells

MAX_COVERS = 6
"""Covers of the new shape that keep most tried before assembly_recipe's cover is used."""
GRID_MARGIN = 8
"""Cells of floor around everything in a way-off search's grid."""


class ReshapeError(ValueError):
    """No reshape plan: ``cells`` are the ones to highlight."""

    def __init__(self, message: str, cells: Sequence[Cell] = ()) -> None:
        super().__init__(message)
        self.message = message
        self.cells = list(cells)


@dataclass(frozen=True)
class ReshapePlan:
    """What a reshape run needs, and what the plan decided."""

    recipe: Recipe
    """The new piece: its kept seeds first (filled from the start), then the new ones."""
    starts: tuple[MetamoduleState, ...]
    """Every metamodule's start: the old piece's (folded), then storage's."""
    plan: Plan
    kept: tuple[int, ...]
    """Old seeds (orders) whose metamodules stay where they are."""
    leaving: tuple[int, ...]
    """Old seeds whose metamodules leave, in the order they go."""
    from_storage: int
    """Metamodules that come from storage (the missing ones and the spares)."""
    to_storage: int
    """Leavers that park in storage (the extra ones)."""


def folded_state(type_name: str, seed: Seed) -> MetamoduleState:
    """The metamodule folded into ``seed``, its foot on the seed's connector."""
    return MetamoduleState(type_name, seed.config, FOOT, seed.foot_rot, seed.foot)


def _matches(old: Recipe, search: CoverSearch) -> dict[int, int]:
    """Old seed order -> the candidate placement of the new shape that holds the same cells in
    the same configuration and orientation."""
    cand = search.search.cand
    cat = placement_catalogue(old.type_name)
    v = search.search.v
    want = {(s.cells, s.config, s.foot_rot): s.order for s in old.seeds}
    out: dict[int, int] = {}
    for p in range(len(cand.entry)):
        e = int(cand.entry[p])
        cells = as_seed_cells(v[c] for c in cand.cell_idx[p].tolist())
        key = (cells, int(cat.config[e]), int(cat.foot_rot[e]))
        if key in want:
            out[want[key]] = p
    return out


def _kept(old: Recipe, matches: dict[int, int], chosen: set[int]) -> set[int]:
    """The old seeds a cover keeps: chosen, and resting on the floor or on a kept seed."""
    kept: set[int] = set()
    for s in old.seeds:  # build order: a seed's support comes before it
        if matches.get(s.order) in chosen and (s.support < 0 or s.support in kept):
            kept.add(s.order)
    return kept


def _new_recipe(
    old: Recipe, cells, time_limit_s: float, keep: bool
) -> tuple[Recipe, dict[int, int]]:
    """The new piece's recipe, kept seeds first, and old seed -> its order in it: covers that
    keep most (a seed closed in by its neighbours forbidden with them, as assembly_recipe
    does), then assembly_recipe's cover keeping what it can (fewer and fewer), then nothing."""
    search = CoverSearch(cells, old.type_name, time_limit_s, name="reshape")
    matches = _matches(old, search) if keep else {}
    if search.keep is not None and matches:  # the monotone cut must not drop a kept placement
        search.keep = search.keep.copy()
        search.keep[list(matches.values())] = True
    supported_by = {
        matches[s.order]: (-1 if s.support < 0 else matches.get(s.support, -2))
        for s in old.seeds
        if s.order in matches
    }
    supported_by = {p: q for p, q in supported_by.items() if q != -2}
    for _ in range(MAX_COVERS if matches else 0):
        found = search.next(keep_most=supported_by)
        if found is None:
            break
        recipe, placements = found
        kept = _kept(old, matches, set(placements))
        where = {p: k for k, p in enumerate(placements)}
        check = MapCheck(recipe)
        stuck = disassembly_order(
            recipe, check=check, fixed=frozenset(where[matches[o]] for o in kept)
        )
        if stuck.order is not None:
            at = {index: i for i, index in enumerate(stuck.order)}
            return reordered(recipe, list(stuck.order)), {o: at[where[matches[o]]] for o in kept}
        left = set(stuck.left)
        for k in stuck.closed:
            near = [j for j in sorted(left - {k}) if check.touching(k, j)]
            search.forbid([placements[k]] + [placements[j] for j in near])
        search.forbid(placements)
    return _fallback(old, cells, time_limit_s)


def _fallback(old: Recipe, cells, time_limit_s: float) -> tuple[Recipe, dict[int, int]]:
    """assembly_recipe's recipe (buildable from scratch) with the old seeds it holds kept,
    dropping the latest kept one while the rest cannot be built around them."""
    base = assembly_recipe(cells, old.type_name, time_limit_s, name="reshape")
    index = {(s.cells, s.config, s.foot_rot): s.order for s in base.seeds}
    held: dict[int, int] = {}
    for s in old.seeds:
        o = index.get((s.cells, s.config, s.foot_rot))
        if o is not None:
            held[s.order] = o
    kept = sorted(_kept(old, held, set(held.values())))
    check = MapCheck(base)
    while True:
        fixed = frozenset(held[o] for o in kept)
        order = disassembly_order(base, check=check, fixed=fixed).order if fixed else None
        if order is not None:
            at = {index: i for i, index in enumerate(order)}
            return reordered(base, list(order)), {o: at[held[o]] for o in kept}
        if not kept:
            return base, {}
        kept = kept[:-1]  # the last built: no kept seed rests on it


def _fallback_none(
    old: Recipe, cells, time_limit_s: float
) -> tuple[Recipe, dict[int, int], list[int]]:
    """The new piece built from scratch in place: assembly_recipe's recipe, nothing kept."""
    return assembly_recipe(cells, old.type_name, time_limit_s, name="reshape"), {}, []


WAIT_GAP = 5
"""Leavers wait for their new seed this many cells clear of the old and new piece's box ..."""
WAIT_SPACING = 3
"""... this many cells apart: a ring of them at the structure's foot would close every way in
(table -> shelf: 16 leavers round the shelf's first seed)."""


def _waiting(
    ways: Sequence[tuple[MetamoduleState, ...]],
    who: Sequence[int],
    clear_of: Sequence[Box],
    obstacles: np.ndarray,
    floor: tuple[int, int, int, int] | None,
) -> dict[int, Cell]:
    """Leaver index -> the floor cell it waits on after leaving, the free one nearest to where
    its way ends, on a ring WAIT_GAP cells round the pieces' box."""
    lo = np.min([b[0] for b in clear_of], axis=0) - WAIT_GAP
    hi = np.max([b[1] for b in clear_of], axis=0) + WAIT_GAP
    ring = [(int(i), int(lo[1])) for i in range(int(lo[0]), int(hi[0]) + 1, WAIT_SPACING)]
    ring += [(int(i), int(hi[1])) for i in range(int(lo[0]), int(hi[0]) + 1, WAIT_SPACING)]
    ring += [
        (int(lo[0]), int(j)) for j in range(int(lo[1]) + WAIT_SPACING, int(hi[1]), WAIT_SPACING)
    ]
    ring += [
        (int(hi[0]), int(j)) for j in range(int(lo[1]) + WAIT_SPACING, int(hi[1]), WAIT_SPACING)
    ]
    blocked = {(int(c[0]), int(c[1])) for c in np.asarray(obstacles).reshape(-1, 3)}

    def free(c: tuple[int, int]) -> bool:
        if floor is not None and not (floor[0] <= c[0] < floor[2] and floor[1] <= c[1] < floor[3]):
            return False
        return not any((c[0] + a, c[1] + b) in blocked for a in range(-2, 3) for b in range(-2, 3))

    spots = [c for c in dict.fromkeys(ring) if free(c)]
    out: dict[int, Cell] = {}
    for n in who:
        if not spots:
            break
        end = np.asarray(ways[n][-1].cell[:2], dtype=float)
        k = int(np.argmin([np.abs(end - np.asarray(c)).sum() for c in spots]))
        c = spots.pop(k)
        out[n] = (c[0], c[1], 0)
    return out


def floor_box(cells) -> Box:
    """The (i, j) box of ``cells``, inclusive."""
    c = np.asarray(cells)
    return (int(c[:, 0].min()), int(c[:, 1].min())), (int(c[:, 0].max()), int(c[:, 1].max()))


def _grid(every: np.ndarray, floor: tuple[int, int, int, int] | None) -> OccupancyGrid:
    grid = OccupancyGrid.around(every, margin=GRID_MARGIN, height=14)
    if floor is None:
        lo, hi = grid.lo, grid.lo + grid.shape
        grid.set_floor(int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1]))
    else:
        grid.set_floor(*floor)
    return grid


def leaving_ways(
    old: Recipe,
    leaving: Sequence[int],
    stay: Sequence[int],
    clear_of: Sequence[Box],
    obstacles: np.ndarray,
    floor: tuple[int, int, int, int] | None = None,
) -> list[tuple[MetamoduleState, ...]]:
    """Each leaver's way off, in the leaving order: planned with the seeds still in place
    (``stay`` and the leavers after it) as structure, the obstacles, and the metamodules that
    left before standing where their ways ended."""
    seeds = old.seeds
    every = np.concatenate(
        [np.array(old.cells), obstacles.reshape(-1, 3)]
        + [np.array([[b[0][0], b[0][1], 0], [b[1][0], b[1][1], 0]]) for b in clear_of]
    )
    ways: list[tuple[MetamoduleState, ...]] = []
    waiting: list[np.ndarray] = []
    for n, k in enumerate(leaving):
        grid = _grid(every, floor)
        if len(obstacles):
            grid.add(obstacles, dockable=False)
        standing = list(stay) + list(leaving[n + 1 :])
        if standing:
            grid.add(np.array([c for o in standing for c in seeds[o].cells]), dockable=True)
        for w in waiting:
            grid.add(w, dockable=False)
        start = folded_state(old.type_name, seeds[k])
        way = way_off(start, grid, clear_of)
        if way is None and waiting:
            # no way round where the earlier ones wait: they will have moved on (or it
            # plans anew when its way stays blocked: planner.control.leaving)
            for w in waiting:
                grid.remove(w, dockable=False)
            way = way_off(start, grid, clear_of)
        if way is None:
            raise ReshapeError(
                f"old seed {k} has no way off the structure once the seeds before it have left",
                seeds[k].cells,
            )
        ways.append(way)
        waiting.append(way[-1].cells())
    return ways


def _assign(
    new: Recipe, first_new: int, ways: Sequence[tuple[MetamoduleState, ...]]
) -> dict[int, int]:
    """Leaver index (in leaving order) -> the new seed it takes: seed after seed in build
    order, the nearest leaver not yet given one."""
    ends = np.array([w[-1].cell for w in ways], dtype=float).reshape(-1, 3)
    free = list(range(len(ways)))
    out: dict[int, int] = {}
    for s in new.seeds[first_new:]:
        if not free:
            break
        d = np.linalg.norm(ends[free] - np.asarray(s.foot, dtype=float), axis=1)
        out[free.pop(int(np.argmin(d)))] = s.order
    return out


def plan_reshape(
    old: Recipe,
    new_cells,
    storage: Sequence[MetamoduleState],
    slots: Sequence[Cell],
    spares: int = 0,
    keep: bool = True,
    obstacles: np.ndarray | None = None,
    floor: tuple[int, int, int, int] | None = None,
    time_limit_s: float = 1800.0,
) -> ReshapePlan:
    """The plan that turns the built piece ``old`` into ``new_cells``: ``storage`` the standing
    metamodules storage can give (the first ones are used), ``slots`` the free storage slots
    (fixed-end cells) the extra ones park in; ``spares`` more from storage (faults).
    ``keep=False`` keeps nothing (the old piece taken apart entirely: the baseline)."""
    obstacles = np.zeros((0, 3), np.int64) if obstacles is None else np.asarray(obstacles)
    try:
        new, by_seed = _new_recipe(old, new_cells, time_limit_s, keep)
    except RecipeError as exc:
        raise ReshapeError(
            f"the new shape: {exc.message}", [as_cell(c) for c in exc.cells]
        ) from exc
    kept = sorted(by_seed)
    order = disassembly_order(old, fixed=frozenset(kept)).order
    if order is None and kept:
        # the old piece cannot be taken apart around them: keep none
        new, by_seed, kept = _fallback_none(old, new_cells, time_limit_s)
        order = disassembly_order(old).order
    if order is None:
        raise ReshapeError("the old piece cannot be taken apart (no seed's map opens)")
    leaving = [o for o in order if o not in by_seed][::-1]
    clear_of = [floor_box(old.cells), floor_box(new.cells)]
    ways = leaving_ways(old, leaving, kept, clear_of, obstacles, floor)
    claims = _assign(new, len(kept), ways)
    n_new = len(new.seeds) - len(kept)
    from_storage = max(0, n_new - len(leaving)) + spares
    extra = [n for n in range(len(leaving)) if n not in claims]
    if from_storage > len(storage):
        raise ReshapeError(f"storage holds {len(storage)} metamodules, {from_storage} are needed")
    if len(extra) > len(slots):
        raise ReshapeError(f"storage has {len(slots)} free slots, {len(extra)} are needed")
    roles: list[Role] = []
    starts: list[MetamoduleState] = []
    turn = {k: n for n, k in enumerate(leaving)}
    park = dict(zip(extra, slots, strict=False))
    wait = _waiting(
        ways, [n for n in range(len(leaving)) if n in claims], clear_of, obstacles, floor
    )
    for s in old.seeds:
        if s.order in by_seed:
            roles.append(Role(built=by_seed[s.order]))
            starts.append(folded_state(old.type_name, s))
        else:
            n = turn[s.order]
            way = ways[n]
            roles.append(
                Role(claim=claims.get(n), leave=way, turn=n, park=park.get(n), wait=wait.get(n))
            )
            starts.append(way[0])
    for st in storage[:from_storage]:
        roles.append(Role(park=None))
        starts.append(st)
    return ReshapePlan(
        recipe=new,
        starts=tuple(starts),
        plan=Plan(roles=tuple(roles), leavers=len(leaving), clear_of=tuple(clear_of)),
        kept=tuple(kept),
        leaving=tuple(leaving),
        from_storage=from_storage,
        to_storage=len(extra),
    )


__all__ = [
    "ReshapeError",
    "ReshapePlan",
    "floor_box",
    "folded_state",
    "leaving_ways",
    "plan_reshape",
]
