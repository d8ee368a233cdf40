"""What a recipe's seed asks of an arriving metamodule: the poses it may arrive in and fold from."""

from __future__ import annotations

import functools

import numpy as np

from planner.configurations import config_table
from planner.kinematics import FOOT, HEAD
from planner.lattice import ROT_COMPOSE, ROTATIONS
from planner.moves import END_FACE, FREE_CUBE, MetamoduleState, _rotated_cells, generate_moves
from planner.occupancy import OccupancyGrid


@functools.cache
def fold_targets(type_name: str, cells: tuple, foot_face: tuple) -> dict[tuple[int, int], tuple]:
    """For a seed's cells (foot first) and foot face: every (fixed end, rotation) of a
    metamodule standing on the seed's foot connector from which some configuration covers the
    seed's cells in order, and those configurations."""
    want = np.asarray(cells, dtype=np.int64)
    rel = want - want[0]
    out: dict[tuple[int, int], tuple] = {}
    for end in (FOOT, HEAD):
        for rot in range(24):
            if not (ROTATIONS[rot] @ END_FACE[end] == np.asarray(foot_face)).all():
                continue
            c = _rotated_cells(type_name, end, rot)
            ordered = c if end == FOOT else c[:, ::-1]
            match = np.flatnonzero((ordered == rel).all(axis=(1, 2)))
            if len(match):
                out[(end, rot)] = tuple(int(m) for m in match)
    return out


def fold_plan(state, grid, targets, cache: dict | None = None) -> tuple | None:
    """How to fold a metamodule standing on a seed's connector into one of ``targets``.

    Returns (moves, index, final): move ``index`` of ``moves`` either is the fold (final) or a
    turn, foot kept, into a configuration from which the fold's cloud is free; (None, None,
    True) when the metamodule already stands in one of ``targets``. Clouds are
    symmetric, so the configurations that fold into b are those reachable from b (``cache``
    keeps those per folded state while ``grid`` does not change). None when no fold of at most
    two transitions is free in ``grid``.
    """
    targets = np.asarray(targets, dtype=np.int64)
    if state.config in targets:
        return None, None, True  # it arrived in the seed's configuration: nothing to fold
    direct = generate_moves(state, grid, targets=targets, require_landing=False)
    if len(direct):
        return direct, 0, True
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
    return here, int(np.argmin(here.duration_s)), False


def structure_grid(cells: tuple, earlier: tuple, margin: int) -> OccupancyGrid:
    """A connector floor around a seed with the ``earlier`` seeds' cells in place (dockable)."""
    every = np.array(list(cells) + list(earlier), dtype=np.int64)
    grid = OccupancyGrid.around(every, margin=margin)
    lo, hi = grid.lo, grid.lo + grid.shape
    grid.set_floor(int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1]))
    if earlier:
        grid.add(np.array(earlier, dtype=np.int64), dockable=True)
    return grid


@functools.cache
def foldable_poses(type_name: str, cells: tuple, foot_face: tuple, earlier: tuple) -> dict:
    """fold_targets restricted to the arrival poses from which the seed's cells can be folded
    into with the ``earlier`` seeds' cells already in place (and nothing else around)."""
    grid = structure_grid(cells, earlier, margin=6)
    foot = tuple(int(v) for v in cells[0])
    out = {}
    for (end, rot), targets in fold_targets(type_name, cells, foot_face).items():
        for b in targets:
            folded = MetamoduleState(type_name, b, end, rot, foot)
            if len(generate_moves(folded, grid, require_landing=False)):
                out[(end, rot)] = targets
                break
    return out


APPROACH_DEPTH = 4
"""Steps of the seed-approach map (backward search from the arrival poses)."""


@functools.cache
def approach_map(type_name: str, cells: tuple, foot_face: tuple, earlier: tuple) -> dict:
    """Fewest caterpillar steps from a fixed-end pose (end, rotation, cell) to an arrival pose on
    the seed's connector, up to APPROACH_DEPTH, with the ``earlier`` seeds in place (end poses
    only: clouds and neighbours are checked when a step is taken). Arrival poses map to 0."""
    grid = structure_grid(cells, earlier, margin=10)
    table = config_table(type_name)
    foot = tuple(int(v) for v in cells[0])
    poses = foldable_poses(type_name, cells, foot_face, earlier)
    dist = {(e, r, foot): 0 for (e, r) in poses}
    ends_faces = {e: np.einsum("nij,j->ni", ROTATIONS, END_FACE[e]) for e in (FOOT, HEAD)}
    # one step out: only landings in a configuration whose fold is free (the seed's own
    # configurations, or one a single transition from them) lead anywhere
    front = []
    for (e, r), targets in poses.items():
        good = set(targets)
        for b in targets:
            folded = MetamoduleState(type_name, b, e, r, foot)
            good |= set(generate_moves(folded, grid, require_landing=False).target.tolist())
        for b in sorted(good):
            q = MetamoduleState(type_name, b, e, r, foot).swapped()
            body = q.cells()
            if grid.blocked(body).any():
                continue
            if not grid.is_connector(np.array([q.cell]), q.fixed_face()[None])[0]:
                continue
            key = (q.fixed_end, q.rot, tuple(int(v) for v in q.cell))
            if key not in dist:
                dist[key] = 1
                front.append(key)
    for depth in range(2, APPROACH_DEPTH + 1):
        found: dict[tuple, None] = {}
        for e in (FOOT, HEAD):
            group = [(r, c) for (ee, r, c) in front if ee == e]
            if not group:
                continue
            # every pose of this end at once: (G, 1296) candidate landings
            bodies = np.stack([_rotated_cells(type_name, e, r) for r, _ in group])
            bodies = bodies + np.array([c for _, c in group])[:, None, None, :]
            ok = ~grid.blocked(bodies).any(axis=2)
            new_cell = bodies[:, :, FREE_CUBE[e]]
            rots = np.array([r for r, _ in group])
            new_rot = ROT_COMPOSE[rots[:, None], table.free_rot[e][None, :]]
            ok &= grid.is_connector(new_cell, ends_faces[1 - e][new_rot])
            key = np.concatenate([new_rot[ok][:, None], new_cell[ok]], axis=1)
            for row in np.unique(key, axis=0).tolist():
                q = (1 - e, row[0], (row[1], row[2], row[3]))
                if q not in dist:
                    found[q] = None
        for q in found:
            dist[q] = depth
        front = list(found)
    return dist
