"""One layer of the seed-approach search, over many poses at once.

The approach map (planner.navigation.seeds.approach_map) is a breadth-first search over fixed-end poses;
doing it one pose at a time with generate_moves costs ~1 ms per pose in numpy call overhead.
Here a whole front is expanded in a few array operations: every candidate step of every pose,
the landing and end-pose check, the novelty test against the poses already found, and only for
the new ones the collision cloud.
"""

from __future__ import annotations

import functools
from typing import NamedTuple

import numpy as np

from planner.geometry.clouds import N_LOCAL, any_per_segment, cloud_table
from planner.geometry.configurations import config_table
from planner.geometry.lattice import ROT_COMPOSE
from planner.navigation.moves import (
    FREE_CUBE,
    face_down,
    local_body,
    rotated_cells,
    rotated_faces,
    rotated_local,
    rows_from,
)
from planner.navigation.occupancy import OccupancyGrid

PER_POSE = 4
"""States (configurations) kept per newly found pose."""
CHUNK = 128
"""Poses expanded per array batch (bounds the memory of one batch to some tens of MB)."""


class PoseStates(NamedTuple):
    """Poses held by a fixed end, one state each: expand's answer."""

    rot: np.ndarray
    """(n,) orientation of the fixed part's frame, index into lattice.ROTATIONS."""
    cell: np.ndarray
    """(n, 3) cell of the fixed cube."""
    config: np.ndarray
    """(n,) lattice configuration index."""


def _no_poses() -> PoseStates:
    return PoseStates(
        rot=np.zeros(0, np.int64), cell=np.zeros((0, 3), np.int64), config=np.zeros(0, np.int64)
    )


@functools.cache
def _stacks(type_name: str, end: int) -> tuple[np.ndarray, np.ndarray]:
    """(24, 1296, 4, 3) cells and (24, 1296, 3) free faces of every configuration, per rotation."""
    cells = np.stack([rotated_cells(type_name, end, r) for r in range(24)])
    faces = np.stack([rotated_faces(type_name, end, r) for r in range(24)])
    return cells, faces


@functools.cache
def _local_stack() -> np.ndarray:
    return np.stack([rotated_local(r) for r in range(24)])


def expand(
    type_name: str,
    end: int,
    rots: np.ndarray,
    cells: np.ndarray,
    configs: np.ndarray,
    grid: OccupancyGrid,
    seen: np.ndarray,
) -> PoseStates:
    """The poses one feasible step away from the poses (``end`` fixed, ``rots`` (F,), ``cells``
    (F, 3), ``configs`` (F,)) that ``seen`` (2, 24, *grid.shape) does not hold yet.

    Returns their (rot, cell, config), held by the other end, one per new pose (the first
    found), and marks them in ``seen``. A step is feasible when its free end lands on a
    connector, its end pose and its collision cloud miss the blocked cells of ``grid``.
    """
    out = []
    for a in range(0, len(rots), CHUNK):
        out.append(
            _expand(
                type_name,
                end,
                rots[a : a + CHUNK],
                cells[a : a + CHUNK],
                configs[a : a + CHUNK],
                grid,
                seen,
            )
        )
    if not out:
        return _no_poses()
    rot, cell, config = (np.concatenate(x) for x in zip(*out, strict=True))
    return PoseStates(rot=rot, cell=cell, config=config)


def _expand(
    type_name: str,
    end: int,
    rots: np.ndarray,
    cells: np.ndarray,
    configs: np.ndarray,
    grid: OccupancyGrid,
    seen: np.ndarray,
) -> PoseStates:
    """One chunk of ``expand``: the same result as reference_expand, with the grid looked up
    once around each pose (OccupancyGrid.near, as planner.navigation.moves does) and every candidate's
    end pose, landing and cloud read from those arrays by local cell index."""
    table = config_table(type_name)
    per = [rows_from(type_name, end, int(c)) for c in configs.tolist()]
    lens = np.array([len(p[2]) for p in per])
    owner = np.repeat(np.arange(len(per)), lens)
    tgt = np.concatenate([p[2] for p in per])
    rot = rots[owner]
    near = [
        grid.near(c, rotated_local(r), ("moves.local", r))
        for r, c in zip(rots.tolist(), cells.tolist(), strict=True)
    ]
    blocked = np.stack([n[0] for n in near]).reshape(-1)
    dock = np.stack([n[1] for n in near]).reshape(-1)
    floor = np.stack([n[2] for n in near]).reshape(-1)
    body_idx, free_idx, ahead_idx = local_body(type_name, end)
    at = owner * N_LOCAL
    ok = dock[at + ahead_idx[tgt]] | (
        _down_stack(type_name, end)[rot, tgt] & floor[at + free_idx[tgt]]
    )
    ok &= ~blocked[at[:, None] + body_idx[tgt]].any(axis=1)
    idx = np.flatnonzero(ok)
    owner, tgt, rot = owner[idx], tgt[idx], rot[idx]
    free = _stacks(type_name, end)[0][rot, tgt, FREE_CUBE[end]] + cells[owner]
    loc = free - grid.lo
    keep = (loc >= 0).all(axis=1) & (loc < grid.shape).all(axis=1)
    owner, tgt, rot, free, loc = owner[keep], tgt[keep], rot[keep], free[keep], loc[keep]
    new_rot = ROT_COMPOSE[rot, table.free_rot[end][tgt]]
    keep = ~seen[1 - end, new_rot, loc[:, 0], loc[:, 1], loc[:, 2]]
    if not keep.any():
        return _no_poses()
    owner, tgt, free, loc, new_rot = owner[keep], tgt[keep], free[keep], loc[keep], new_rot[keep]
    # collision clouds of the surviving candidates only
    rows = np.stack([p[0] for p in per])[owner, tgt]
    local, seg = cloud_table(type_name).gather(end, rows)
    bad = any_per_segment(blocked[np.repeat(owner * N_LOCAL, np.diff(seg)) + local], seg)
    tgt, free, loc, new_rot = tgt[~bad], free[~bad], loc[~bad], new_rot[~bad]
    # up to PER_POSE states per new pose (the first candidates that reach it, in distinct
    # configurations): the configuration a metamodule lands in decides which steps it has next
    flat = np.ravel_multi_index((new_rot, loc[:, 0], loc[:, 1], loc[:, 2]), seen.shape[1:])
    _, distinct = np.unique(flat * 1296 + tgt, return_index=True)
    pick = np.sort(distinct)
    flat = flat[pick]
    order = np.argsort(flat, kind="stable")
    sf = flat[order]
    start = np.flatnonzero(np.r_[True, sf[1:] != sf[:-1]])
    rank = np.arange(len(sf)) - np.repeat(start, np.diff(np.r_[start, len(sf)]))
    pick = pick[np.sort(order[rank < PER_POSE])]
    li = loc[pick]
    seen[1 - end, new_rot[pick], li[:, 0], li[:, 1], li[:, 2]] = True
    return PoseStates(rot=new_rot[pick], cell=free[pick], config=tgt[pick])


@functools.cache
def _down_stack(type_name: str, end: int) -> np.ndarray:
    """(24, 1296) whether the free end face points straight down, per rotation."""
    return np.stack([face_down(type_name, end, r) for r in range(24)])


def reference_expand(
    type_name: str,
    end: int,
    rots: np.ndarray,
    cells: np.ndarray,
    configs: np.ndarray,
    grid: OccupancyGrid,
    seen: np.ndarray,
) -> PoseStates:
    """expand written the plain way (world cells of every candidate looked up in the grid), for
    fronts of at most CHUNK poses: the oracle of tests/planner/navigation/test_moves.py."""
    body_of, face_of = _stacks(type_name, end)
    table = config_table(type_name)
    per = [rows_from(type_name, end, int(c)) for c in configs.tolist()]
    lens = np.array([len(p[2]) for p in per])
    owner = np.repeat(np.arange(len(per)), lens)
    tgt = np.concatenate([p[2] for p in per])
    rot = rots[owner]
    base = cells[owner]
    body = body_of[rot, tgt] + base[:, None, :]
    free = body[:, FREE_CUBE[end]]
    ok = grid.is_connector(free, face_of[rot, tgt]) & ~grid.blocked(body).any(axis=1)
    new_rot = ROT_COMPOSE[rot, table.free_rot[end][tgt]]
    loc = free - grid.lo
    ok &= (loc >= 0).all(axis=1) & (loc < grid.shape).all(axis=1)
    idx = np.flatnonzero(ok)
    li = loc[idx]
    novel = ~seen[1 - end, new_rot[idx], li[:, 0], li[:, 1], li[:, 2]]
    idx = idx[novel]
    if not len(idx):
        return _no_poses()
    # collision clouds of the surviving candidates only
    rows = np.stack([p[0] for p in per])[owner[idx], tgt[idx]]
    tab = cloud_table(type_name)
    indptr, local = tab.indptr[end], tab.cells[end]
    starts = np.asarray(indptr[rows])
    n = np.asarray(indptr[rows + 1]) - starts
    seg = np.zeros(len(idx) + 1, dtype=np.int64)
    np.cumsum(n, out=seg[1:])
    gather = np.arange(int(seg[-1])) - np.repeat(seg[:-1] - starts, n)
    world = _local_stack()[np.repeat(rot[idx], n), np.asarray(local[gather])]
    world = world + np.repeat(base[idx], n, axis=0)
    hit = grid.blocked(world).astype(np.int64)
    bad = np.zeros(len(idx), dtype=bool)
    if len(world):
        sums = np.add.reduceat(hit, seg[:-1].clip(max=len(world) - 1))
        bad = (sums > 0) & (n > 0)
    idx = idx[~bad]
    # up to PER_POSE states per new pose (the first candidates that reach it, in distinct
    # configurations): the configuration a metamodule lands in decides which steps it has next
    li = loc[idx]
    flat = np.ravel_multi_index((new_rot[idx], li[:, 0], li[:, 1], li[:, 2]), seen.shape[1:])
    _, distinct = np.unique(flat * 1296 + tgt[idx], return_index=True)
    idx, flat = idx[np.sort(distinct)], flat[np.sort(distinct)]
    order = np.argsort(flat, kind="stable")
    sf = flat[order]
    start = np.flatnonzero(np.r_[True, sf[1:] != sf[:-1]])
    rank = np.arange(len(sf)) - np.repeat(start, np.diff(np.r_[start, len(sf)]))
    idx = idx[np.sort(order[rank < PER_POSE])]
    li = loc[idx]
    seen[1 - end, new_rot[idx], li[:, 0], li[:, 1], li[:, 2]] = True
    return PoseStates(rot=new_rot[idx], cell=free[idx], config=tgt[idx])
