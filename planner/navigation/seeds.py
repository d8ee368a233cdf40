"""What a recipe's seed asks of an arriving metamodule: the poses it may arrive in and fold from."""

from __future__ import annotations

import contextlib
import functools
import hashlib
import time
from collections.abc import Callable, Iterator
from typing import NamedTuple

import numpy as np

from planner.geometry.kinematics import FOOT, HEAD
from planner.geometry.lattice import ROTATIONS
from planner.navigation.approach import expand
from planner.navigation.moves import (
    END_FACE,
    MetamoduleState,
    Moves,
    generate_moves,
    rotated_cells,
)
from planner.navigation.occupancy import OccupancyGrid

Cell = tuple[int, int, int]
Pose = tuple[int, int, Cell]
"""Where a metamodule's fixed end stands: (fixed end, rotation index, cell)."""
FoldTargets = dict[tuple[int, int], tuple[int, ...]]
"""(fixed end, rotation) -> the configurations that cover a seed's cells from there."""


@functools.cache
def fold_targets(type_name: str, cells: tuple, foot_face: tuple) -> FoldTargets:
    """For a seed's cells (foot first) and foot face: every (fixed end, rotation) of a
    metamodule standing on the seed's foot connector from which some configuration covers the
    seed's cells in order, and those configurations."""
    want = np.asarray(cells, dtype=np.int64)
    rel = want - want[0]
    out: FoldTargets = {}
    for end in (FOOT, HEAD):
        for rot in range(24):
            if not (ROTATIONS[rot] @ END_FACE[end] == np.asarray(foot_face)).all():
                continue
            c = rotated_cells(type_name, end, rot)
            ordered = c if end == FOOT else c[:, ::-1]
            match = np.flatnonzero((ordered == rel).all(axis=(1, 2)))
            if len(match):
                out[(end, rot)] = tuple(int(m) for m in match)
    return out


class FoldPlan(NamedTuple):
    """fold_plan's answer."""

    moves: Moves | None
    """The moves from where the metamodule stands; None when it already stands folded."""
    index: int
    """Which of them to take (0, unused, when ``moves`` is None)."""
    final: bool
    """Whether that move is the fold itself (else a turn into a configuration that folds)."""


FoldCache = dict[MetamoduleState, dict[int, float]]
"""fold_plan's cache: per folded state, the configurations one free step away and its time
(s)."""


def fold_plan(
    state: MetamoduleState,
    grid: OccupancyGrid,
    targets: np.ndarray | tuple[int, ...],
    cache: FoldCache | None = None,
) -> FoldPlan | None:
    """How to fold a metamodule standing on a seed's connector into one of ``targets``.

    Returns (moves, index, final): move ``index`` of ``moves`` either is the fold (final) or a
    turn, foot kept, into a configuration from which the fold's cloud is free; (None, 0,
    True) when the metamodule already stands in one of ``targets``. Clouds are
    symmetric, so the configurations that fold into b are those reachable from b (``cache``
    keeps those per folded state while ``grid`` does not change). None when no fold of at most
    two transitions is free in ``grid``.
    """
    targets = np.asarray(targets, dtype=np.int64)
    if state.config in targets:
        # it arrived in the seed's configuration: nothing to fold
        return FoldPlan(moves=None, index=0, final=True)
    direct = generate_moves(state, grid, targets=targets, require_landing=False)
    if len(direct):
        return FoldPlan(moves=direct, index=0, final=True)
    cache = {} if cache is None else cache
    entry = set()
    for b in targets.tolist():
        folded = MetamoduleState(state.type_name, b, state.fixed_end, state.rot, state.cell)
        if folded not in cache:
            back = generate_moves(folded, grid, require_landing=False)
            cache[folded] = dict(zip(back.target.tolist(), back.duration_s.tolist(), strict=True))
        entry |= set(cache[folded])
    if not entry:
        return None
    here = generate_moves(state, grid, targets=np.array(sorted(entry)), require_landing=False)
    if not len(here):
        return None
    return FoldPlan(moves=here, index=int(np.argmin(here.duration_s)), final=False)


def structure_grid(
    cells: tuple, earlier: tuple, margin: int, blocked: tuple = (), z_top: int | None = None
) -> OccupancyGrid:
    """A connector floor around a seed with the ``earlier`` seeds' cells in place (dockable)
    and the ``blocked`` cells taken (not dockable: metamodules presumed dead). ``z_top``: the
    highest cell the grid's height is counted from (default: the highest of these cells)."""
    every = np.array(list(cells) + list(earlier), dtype=np.int64)
    top = int(every[:, 2].max()) if z_top is None else z_top
    grid = OccupancyGrid.around(every, margin=margin, height=max(12, top + margin + 1))
    lo, hi = grid.lo, grid.lo + grid.shape
    grid.set_floor(int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1]))
    if earlier:
        grid.add(np.array(earlier, dtype=np.int64), dockable=True)
    if blocked:
        cut = np.array(blocked, dtype=np.int64).reshape(-1, 3)
        grid.add(cut[grid.inside(cut)], dockable=False)
    return grid


@functools.cache
def foldable_poses(
    type_name: str, cells: tuple, foot_face: tuple, earlier: tuple, blocked: tuple = ()
) -> FoldTargets:
    """fold_targets restricted to the arrival poses from which the seed's cells can be folded
    into with the ``earlier`` seeds' cells already in place (and nothing else around but the
    ``blocked`` cells)."""
    grid = structure_grid(cells, earlier, margin=6, blocked=blocked)
    foot = (int(cells[0][0]), int(cells[0][1]), int(cells[0][2]))
    out: FoldTargets = {}
    for (end, rot), targets in fold_targets(type_name, cells, foot_face).items():
        for b in targets:
            folded = MetamoduleState(type_name, b, end, rot, foot)
            if len(generate_moves(folded, grid, require_landing=False)):
                out[(end, rot)] = targets
                break
    return out


MAP_MARGIN = 3
"""The approach map covers fixed-end cells within this many cells (x, y) of the seed's cells."""
MAP_HEADROOM = 3
"""... and up to this many cells above the highest cell of the seed and the earlier seeds."""


def approach_map(
    type_name: str, cells: tuple, foot_face: tuple, earlier: tuple, blocked: tuple = ()
) -> dict[Pose, int]:
    """approach_states' distances: pose -> fewest steps to an arrival pose."""
    return approach_states(type_name, cells, foot_face, earlier, blocked).steps


MAP_VERSION = "approach-v1"


class ApproachStates(NamedTuple):
    """A seed's approach map (see search_approach_states)."""

    steps: dict[Pose, int]
    """Pose -> fewest caterpillar steps to an arrival pose (0 for the arrival poses)."""
    configs: dict[Pose, tuple[int, ...]]
    """Pose -> the configurations kept for it (approach.PER_POSE at most)."""


_WATCHERS: list[Callable[[float], None]] = []


@contextlib.contextmanager
def watch_map_searches(on_search: Callable[[float], None]) -> Iterator[None]:
    """While inside, ``on_search(seconds)`` after each approach map this process searches (a
    map read from the disk cache is not a search): what a long first run reports as progress."""
    _WATCHERS.append(on_search)
    try:
        yield
    finally:
        _WATCHERS.remove(on_search)


def _searched(type_name: str, cells: tuple, foot_face: tuple, earlier: tuple, **kw):
    t0 = time.perf_counter()
    out = search_approach_states(type_name, cells, foot_face, earlier, **kw)
    for fn in list(_WATCHERS):
        fn(time.perf_counter() - t0)
    return out


MAP_WINDOW = MAP_MARGIN + 4
"""Cells further than this (x or y) from a seed's cells cannot touch its approach map: the map
expands poses within MAP_MARGIN of the seed, and a step's body and cloud stay within
clouds.LOCAL_R (4) of the fixed cell."""


def map_surroundings(cells: tuple, earlier: tuple) -> tuple[tuple, int]:
    """The ``earlier`` cells within MAP_WINDOW (x, y) of the seed's ``cells``, and the highest
    cell (k) of the seed and every earlier cell: what a seed's approach map depends on (the
    height bounds the search). Seeds of the same shape with the same surroundings (a room's
    identical pieces, a piece far from the others) share one map."""
    seed = np.asarray(cells, dtype=np.int64)
    z_top = int(seed[:, 2].max())
    if not earlier:
        return (), z_top
    e = np.asarray(earlier, dtype=np.int64)
    z_top = max(z_top, int(e[:, 2].max()))
    lo = seed.min(axis=0) - MAP_WINDOW
    hi = seed.max(axis=0) + MAP_WINDOW
    near = ((e[:, :2] >= lo[:2]) & (e[:, :2] <= hi[:2])).all(axis=1)
    if near.all():
        return tuple(earlier), z_top
    return tuple(c for c, k in zip(earlier, near.tolist(), strict=True) if k), z_top


def forget_maps() -> None:
    """Drop the approach maps this process holds in memory (the disk cache keeps its own): the
    next look-up reads the disk cache, or the shipped maps, or searches, as a fresh process."""
    approach_states.cache_clear()
    _stored_states.cache_clear()


@functools.cache
def approach_states(
    type_name: str, cells: tuple, foot_face: tuple, earlier: tuple, blocked: tuple = ()
) -> ApproachStates:
    """search_approach_states, cached on disk beside the cloud tables (a map takes seconds to build
    and a recipe's maps are the same every run). The map is searched with the earlier cells that
    can touch it only (map_surroundings), and the floor looks the same everywhere, so a map is
    computed with the seed and those cells moved (i, j) to the origin and moved back: a piece of
    furniture placed elsewhere in a room, or moved, has the maps it had, and identical pieces
    share theirs. A map with ``blocked`` cells (metamodules presumed dead: a fault) is searched
    anew, in about a second, and kept in memory only."""
    near, z_top = map_surroundings(cells, earlier)
    if blocked:
        steps, configs = _searched(type_name, cells, foot_face, near, blocked=blocked, z_top=z_top)
        return ApproachStates(steps=steps, configs=configs)
    every = list(cells) + list(near)
    di = min(int(c[0]) for c in every)
    dj = min(int(c[1]) for c in every)
    if di == 0 and dj == 0:
        return _stored_states(type_name, cells, foot_face, near, z_top)

    def back(c) -> Cell:
        return (int(c[0]) - di, int(c[1]) - dj, int(c[2]))

    local = _stored_states(
        type_name, tuple(map(back, cells)), foot_face, tuple(map(back, near)), z_top
    )
    steps = {(e, r, (c[0] + di, c[1] + dj, c[2])): d for (e, r, c), d in local.steps.items()}
    configs = {(e, r, (c[0] + di, c[1] + dj, c[2])): v for (e, r, c), v in local.configs.items()}
    return ApproachStates(steps=steps, configs=configs)


@functools.cache
def _stored_states(
    type_name: str, cells: tuple, foot_face: tuple, earlier: tuple, z_top: int
) -> ApproachStates:
    from planner.geometry.clouds import cache_dir, cached_pickle, kinematics_key
    from planner.navigation.approach import PER_POSE

    key: tuple = (
        MAP_VERSION,
        MAP_MARGIN,
        MAP_HEADROOM,
        PER_POSE,
        kinematics_key(type_name),
        type_name,
        cells,
        foot_face,
        tuple(sorted(earlier)),
    )
    own = max(int(c[2]) for c in list(cells) + list(earlier))
    if z_top != own:
        # taller structure out of the window raises the search's ceiling (a map of its own)
        key += (("z_top", z_top),)
    blob = repr(key)
    path = cache_dir() / "approach" / (hashlib.sha256(blob.encode()).hexdigest()[:24] + ".pkl")

    # the disk cache holds plain tuples
    def found() -> tuple:
        from planner.navigation.shipped_maps import shipped_map

        shipped = shipped_map(type_name, path.stem)
        return shipped or _searched(type_name, cells, foot_face, earlier, z_top=z_top)

    steps, configs = cached_pickle(path, found)
    return ApproachStates(steps=steps, configs=configs)


def search_approach_states(
    type_name: str,
    cells: tuple,
    foot_face: tuple,
    earlier: tuple,
    blocked: tuple = (),
    z_top: int | None = None,
) -> tuple[dict[Pose, int], dict[Pose, tuple[int, ...]]]:
    """(distances, configurations). Distances: fewest caterpillar steps from a fixed-end pose (end, rotation, cell) to an arrival pose on
    the seed's connector, with the ``earlier`` seeds in place and nothing else around.

    A breadth-first search outward from the arrival poses in their fold-ready configurations,
    over feasible moves (landing on a connector, collision cloud free of the structure: clouds
    are symmetric, so a step found outward can be taken inward), one representative
    configurations per pose (approach.PER_POSE; configurations[pose] holds them: from one of them
    a step to a pose one closer is free). It covers every pose reachable within MAP_MARGIN cells of the seed
    (poses found just outside are kept, not expanded). Computed once per seed and cached; a
    recipe may carry it, a controller only reads it. Arrival poses map to 0. ``blocked``:
    cells taken besides (not dockable). ``z_top``: the highest cell of the structure (default:
    of ``cells`` and ``earlier``), MAP_HEADROOM below the search's ceiling.
    """
    every = np.array(list(cells) + list(earlier), dtype=np.int64)
    z_top = int(every[:, 2].max()) if z_top is None else z_top
    grid = structure_grid(cells, earlier, MAP_WINDOW, blocked, z_top=z_top)
    seed = np.asarray(cells, dtype=np.int64)
    lo = seed.min(axis=0) - MAP_MARGIN
    hi = seed.max(axis=0) + MAP_MARGIN
    top = z_top + MAP_HEADROOM
    foot = (int(cells[0][0]), int(cells[0][1]), int(cells[0][2]))
    poses = foldable_poses(type_name, cells, foot_face, earlier, blocked)
    dist: dict[Pose, int] = {(e, r, foot): 0 for (e, r) in poses}
    # the fold-ready states: the seed's own configurations, or one turn (foot kept) from them
    ready: list[MetamoduleState] = []
    for (e, r), targets in poses.items():
        good = set(targets)
        for b in targets:
            folded = MetamoduleState(type_name, b, e, r, foot)
            good |= set(generate_moves(folded, grid, require_landing=False).target.tolist())
        ready += [MetamoduleState(type_name, b, e, r, foot) for b in sorted(good)]
    # visited poses in a dense array over the grid box: most landings of a step are poses
    # already found, and only the new ones need their collision clouds checked
    seen = np.zeros((2, 24, *(int(v) for v in grid.shape)), dtype=bool)
    for e, r, c in dist:
        seen[(e, r, *(np.asarray(c) - grid.lo))] = True
    front = {
        e: (
            np.array([q.rot for q in ready if q.fixed_end == e], dtype=np.int64),
            np.array([q.cell for q in ready if q.fixed_end == e], dtype=np.int64).reshape(-1, 3),
            np.array([q.config for q in ready if q.fixed_end == e], dtype=np.int64),
        )
        for e in (FOOT, HEAD)
    }
    held: dict[Pose, list[int]] = {}
    depth = 0
    while any(len(f[0]) for f in front.values()):
        depth += 1
        found: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        for e, (rots, at, configs) in front.items():
            if depth > 1:
                keep = (
                    (at[:, :2] >= lo[:2]).all(axis=1)
                    & (at[:, :2] <= hi[:2]).all(axis=1)
                    & (at[:, 2] <= top)
                )
                rots, at, configs = rots[keep], at[keep], configs[keep]
            found[1 - e] = expand(type_name, e, rots, at, configs, grid, seen)
        for e, (rots, at, cfg) in found.items():
            for r, c, b in zip(rots.tolist(), at.tolist(), cfg.tolist(), strict=True):
                key = (e, r, (c[0], c[1], c[2]))
                dist[key] = depth
                held.setdefault(key, []).append(b)
        front = found
    return dist, {k: tuple(v) for k, v in held.items()}
