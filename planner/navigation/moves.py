"""The move generator: every caterpillar step a metamodule can take from where it stands.

A metamodule stands on the connector under its fixed end. A move is a transition to another
lattice configuration whose free end face lands on a connector (a floor plate or a dockable
cell), with no part passing through a blocked cell or below the floor (the transition's
collision cloud is free) and no self-collision. After the move the free end latches and the
fixed end lets go: the roles swap (``Moves.state``). This is the hot path of the controllers
and the recipe solver, so everything is vectorised over the 1295 target configurations.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from planner.geometry.clouds import (
    LOCAL_OFFSETS,
    LOCAL_R,
    any_per_segment,
    cloud_table,
    local_index,
    row_index,
)
from planner.geometry.configurations import all_steps, config_table
from planner.geometry.kinematics import FIXED_CUBE, FOOT, HEAD
from planner.geometry.lattice import ROT_COMPOSE, ROTATIONS
from planner.geometry.metamodule import FOOT_FACE, HEAD_FACE, SPEED_RAD_S, STEP_RAD, STEPS_PER_TURN
from planner.geometry.motion import step_delta
from planner.navigation.occupancy import OccupancyGrid

N_CONFIGS = 1296
"""Lattice configurations per metamodule (planner.geometry.configurations)."""
FREE_CUBE = (3, 0)
"""Chain index of the free end's cube, by fixed end."""
END_FACE = {FOOT: FOOT_FACE, HEAD: HEAD_FACE}


@dataclass(frozen=True)
class MetamoduleState:
    """Where a metamodule stands: its configuration and the pose of its fixed end."""

    type_name: str
    config: int
    """Lattice configuration index (planner.geometry.configurations)."""
    fixed_end: int
    """kinematics.FOOT (M1.A_outer fixed) or HEAD (M2.B_outer fixed)."""
    rot: int
    """Orientation of the fixed part's frame, index into lattice.ROTATIONS."""
    cell: tuple[int, int, int]
    """Cell of the fixed cube."""

    def cells(self) -> np.ndarray:
        """(4, 3) world cells of the four cubes in chain order (cube 0 = M1.A)."""
        return rotated_cells(self.type_name, self.fixed_end, self.rot)[self.config] + self.cell

    def fixed_face(self) -> np.ndarray:
        """Outward normal of the fixed end face (points at the connector it holds)."""
        return ROTATIONS[self.rot] @ END_FACE[self.fixed_end]

    def free_cell(self) -> np.ndarray:
        return self.cells()[FREE_CUBE[self.fixed_end]]

    def free_face(self) -> np.ndarray:
        """World normal of the free end face."""
        return rotated_faces(self.type_name, self.fixed_end, self.rot)[self.config]

    def swapped(self) -> MetamoduleState:
        """The same pose held by the other end (after latching the free end)."""
        table = config_table(self.type_name)
        new_rot = int(ROT_COMPOSE[self.rot, table.free_rot[self.fixed_end, self.config]])
        return MetamoduleState(
            self.type_name,
            self.config,
            1 - self.fixed_end,
            new_rot,
            _cell(self.free_cell()),
        )


def _cell(v: np.ndarray) -> tuple[int, int, int]:
    return (int(v[0]), int(v[1]), int(v[2]))


@functools.cache
def rotated_cells(type_name: str, end: int, rot: int) -> np.ndarray:
    """(1296, 4, 3) cells of the four cubes per configuration, fixed end ``end`` at the origin
    in orientation ``rot`` (read-only)."""
    cells = config_table(type_name).cells[end] @ ROTATIONS[rot].T
    cells.setflags(write=False)
    return cells


@functools.cache
def rotated_faces(type_name: str, end: int, rot: int) -> np.ndarray:
    """(1296, 3) outward normal of the free end face per configuration, orientation ``rot``
    (read-only)."""
    faces = config_table(type_name).free_face[end] @ ROTATIONS[rot].T
    faces.setflags(write=False)
    return faces


@functools.cache
def rotated_local(rot: int) -> np.ndarray:
    """clouds.LOCAL_OFFSETS turned by orientation ``rot`` (read-only)."""
    off = LOCAL_OFFSETS @ ROTATIONS[rot].T
    off.setflags(write=False)
    return off


@functools.cache
def _joint_times() -> tuple[np.ndarray, ...]:
    """Per joint, (n, n) time (s) it needs from step a to step b at its hardware speed: the
    terms of motion.duration_s, whose maximum over the joints is a transition's duration."""
    out = []
    for j, n in enumerate(STEPS_PER_TURN):
        a, b = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
        out.append(np.abs(step_delta(a, b, j) * STEP_RAD[j]) / SPEED_RAD_S[j])
    return tuple(out)


class TransitionRows(NamedTuple):
    """rows_from's answer: the transitions from one configuration to every configuration."""

    rows: np.ndarray
    """(1296,) cloud-table row of each transition."""
    duration_s: np.ndarray
    """(1296,) time each takes at the hardware speeds (s)."""
    targets: np.ndarray
    """Sorted targets (other than the start) reachable without self-collision."""


@functools.cache
def rows_from(type_name: str, end: int, config: int) -> TransitionRows:
    """Table rows and durations of the transitions from ``config`` to every configuration, and
    the targets (other than ``config``) reachable without self-collision."""
    steps = all_steps()
    rows = row_index(end, steps[config][None, :], steps)
    # motion.duration_s(steps[config], steps), joint by joint from its tables (the same floats)
    times = _joint_times()
    dur = np.maximum.reduce([times[j][steps[config, j], steps[:, j]] for j in range(len(times))])
    ok = ~cloud_table(type_name).self_hit[end][rows]
    ok[config] = False
    for a in (rows, dur):
        a.setflags(write=False)
    return TransitionRows(rows=rows, duration_s=dur, targets=np.flatnonzero(ok))


@functools.cache
def _landing_groups(type_name: str, end: int, rot: int):
    """Distinct (free cell offset, free face) pairs over all configurations, and each
    configuration's pair: landing is checked once per distinct pair, not per configuration."""
    cells = rotated_cells(type_name, end, rot)[:, FREE_CUBE[end]]
    faces = rotated_faces(type_name, end, rot)
    key = np.concatenate([cells, faces], axis=1)
    uniq, inverse = np.unique(key, axis=0, return_inverse=True)
    return uniq[:, :3], uniq[:, 3:], inverse.reshape(-1)


def _reference_landing(start: MetamoduleState, grid: OccupancyGrid, cand: np.ndarray) -> np.ndarray:
    """The reference's landing check (is_connector per distinct free cell and face)."""
    free_off, faces, group = _landing_groups(start.type_name, start.fixed_end, start.rot)
    lands = grid.is_connector(free_off + start.cell, faces)
    return cand[lands[group[cand]]]


@dataclass(frozen=True)
class Moves:
    """The feasible moves of one metamodule (K of them)."""

    start: MetamoduleState
    target: np.ndarray
    """(K,) configuration each move ends in."""
    cells: np.ndarray
    """(K, 4, 3) world cells after the move, chain order."""
    landing_cell: np.ndarray
    """(K, 3) cell of the free end when it latches (the next fixed cell)."""
    duration_s: np.ndarray
    """(K,) time each move takes at the hardware speeds (s)."""
    cloud_indptr: np.ndarray
    """(K + 1,) move i's cloud is cloud_cells[cloud_indptr[i]:cloud_indptr[i + 1]]."""
    cloud_local: np.ndarray
    """Local cell indices (clouds.LOCAL_OFFSETS, the fixed part's frame) of the clouds,
    concatenated: world cells are made only for the clouds asked for."""

    def __len__(self) -> int:
        return len(self.target)

    @functools.cached_property
    def cloud_cells(self) -> np.ndarray:
        """World cells of the clouds, concatenated."""
        return rotated_local(self.start.rot)[self.cloud_local] + self.start.cell

    def cloud(self, i: int) -> np.ndarray:
        """(n, 3) world cells move ``i`` touches."""
        local = self.cloud_local[self.cloud_indptr[i] : self.cloud_indptr[i + 1]]
        return rotated_local(self.start.rot)[local] + self.start.cell

    @functools.cached_property
    def _after(self) -> list[MetamoduleState]:
        s = self.start
        free_rot = config_table(s.type_name).free_rot[s.fixed_end]
        rots = ROT_COMPOSE[s.rot, free_rot[self.target]].tolist()
        other = 1 - s.fixed_end
        return [
            MetamoduleState(s.type_name, b, other, r, (c[0], c[1], c[2]))
            for b, r, c in zip(self.target.tolist(), rots, self.landing_cell.tolist(), strict=True)
        ]

    def state(self, i: int) -> MetamoduleState:
        """Where the metamodule stands after move ``i``: held by the end that just latched
        (``MetamoduleState(..., target[i], ...).swapped()``, built once for all moves)."""
        return self._after[i]


def transition_cloud(start: MetamoduleState, target: int) -> np.ndarray:
    """(n, 3) world cells touched going from ``start`` to configuration ``target`` (end fixed)."""
    rows = rows_from(start.type_name, start.fixed_end, start.config)[0]
    tab = cloud_table(start.type_name)
    r = rows[target]
    lo, hi = tab.indptr[start.fixed_end][r], tab.indptr[start.fixed_end][r + 1]
    return rotated_local(start.rot)[tab.cells[start.fixed_end][lo:hi]] + start.cell


def self_collides(start: MetamoduleState, target: int) -> bool:
    """Whether the transition from ``start`` to configuration ``target`` hits itself."""
    rows = rows_from(start.type_name, start.fixed_end, start.config)[0]
    return bool(cloud_table(start.type_name).self_hit[start.fixed_end][rows[target]])


class LocalBody(NamedTuple):
    """Per configuration, local cell indices (clouds.LOCAL_OFFSETS, the fixed part's frame)."""

    body: np.ndarray
    """(1296, 4) of the four cubes."""
    free: np.ndarray
    """(1296,) of the free cube."""
    ahead: np.ndarray
    """(1296,) of the cell the free end face points at."""


@functools.cache
def local_body(type_name: str, end: int) -> LocalBody:
    """Per configuration (fixed end ``end``), local cell indices (clouds.LOCAL_OFFSETS, the
    fixed part's frame) of the four cubes (1296, 4), of the free cube (1296,) and of the cell
    the free end face points at (1296,)."""
    table = config_table(type_name)
    cells = table.cells[end]
    ahead = cells[:, FREE_CUBE[end]] + table.free_face[end]
    if np.abs(cells).max() > LOCAL_R or np.abs(ahead).max() > LOCAL_R:
        raise AssertionError("an end pose leaves the local cloud grid")
    body = local_index(cells)
    out = LocalBody(body=body, free=body[:, FREE_CUBE[end]].copy(), ahead=local_index(ahead))
    for a in out:
        a.setflags(write=False)
    return out


@functools.cache
def face_down(type_name: str, end: int, rot: int) -> np.ndarray:
    """(1296,) whether the free end face points straight down (onto a floor plate)."""
    down = (rotated_faces(type_name, end, rot) == (0, 0, -1)).all(axis=-1)
    down.setflags(write=False)
    return down


class _Around:
    """The 9 x 9 x 9 cells around a fixed cell, indexed like clouds.LOCAL_OFFSETS in the fixed
    part's frame. The cloud table's cells and every end pose lie within LOCAL_R of the fixed
    cell, so one move generation looks the grid up once here and indexes these arrays."""

    __slots__ = ("blocked", "dock", "floor")

    def __init__(self, grid: OccupancyGrid, start: MetamoduleState, connectors: bool) -> None:
        near = grid.near(
            start.cell, rotated_local(start.rot), ("moves.local", start.rot), connectors
        )
        self.blocked, self.dock, self.floor = near

    def lands(self, start: MetamoduleState, cand: np.ndarray) -> np.ndarray:
        """Which configurations ``cand`` put the free end face on a connector
        (OccupancyGrid.is_connector of the free cube's cell and face); needs connectors=True."""
        assert self.dock is not None and self.floor is not None
        _, free, ahead = local_body(start.type_name, start.fixed_end)
        down = face_down(start.type_name, start.fixed_end, start.rot)[cand]
        return self.dock[ahead[cand]] | (down & self.floor[free[cand]])


def _free_clouds(
    start: MetamoduleState, cand: np.ndarray, around: _Around
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """For candidate targets: which clouds are free of blocked cells, the clouds' local cell
    indices (concatenated) and their segments."""
    end = start.fixed_end
    tab = cloud_table(start.type_name)
    local, seg = tab.gather(end, rows_from(start.type_name, end, start.config)[0][cand])
    return ~any_per_segment(around.blocked[local], seg), local, seg


def turned(state: MetamoduleState, config: int) -> MetamoduleState:
    """``state`` turned in place (foot kept) into configuration ``config``."""
    return MetamoduleState(state.type_name, config, state.fixed_end, state.rot, state.cell)


def generate_moves(
    start: MetamoduleState,
    grid: OccupancyGrid,
    targets: np.ndarray | None = None,
    require_landing: bool = True,
) -> Moves:
    """Every feasible move of a metamodule standing as ``start`` in ``grid``.

    ``grid`` holds what blocks this metamodule (its own cells must not be in it). ``targets``
    restricts the configurations tried; ``require_landing=False`` also accepts moves whose free
    end stays in the air (the final fold into a seed). The same moves, in the same order, as
    reference_generate_moves (tests/planner/navigation/test_moves.py checks it), from one look-up of the cells
    around the fixed cell.
    """
    end = start.fixed_end
    tname = start.type_name
    _, dur, cand = rows_from(tname, end, start.config)
    if targets is not None:
        # the sorted intersection (np.intersect1d), cand being sorted and unique
        want = np.zeros(N_CONFIGS, dtype=bool)
        t = np.asarray(targets, dtype=np.int64).reshape(-1)
        want[t[(t >= 0) & (t < N_CONFIGS)]] = True
        cand = cand[want[cand]]
    around = _Around(grid, start, require_landing)
    if require_landing:
        cand = cand[around.lands(start, cand)]
    ok, local, seg = _free_clouds(start, cand, around)
    lens = np.diff(seg)
    indptr = np.zeros(int(ok.sum()) + 1, dtype=np.int64)
    np.cumsum(lens[ok], out=indptr[1:])
    kept = cand[ok]
    cells = rotated_cells(tname, end, start.rot)[kept] + start.cell
    local = local[np.repeat(ok, lens)]
    return Moves(
        start=start,
        target=kept,
        cells=cells,
        landing_cell=cells[:, FREE_CUBE[end]],
        duration_s=dur[kept],
        cloud_indptr=indptr,
        cloud_local=local,
    )


def landing_cells(start: MetamoduleState, grid: OccupancyGrid) -> np.ndarray:
    """(K, 3) cells the free end can latch on from ``start``, checking end poses only (no
    clouds): a cheap look-ahead for choosing among moves."""
    end = start.fixed_end
    cand = rows_from(start.type_name, end, start.config)[2]
    around = _Around(grid, start, True)
    cand = cand[around.lands(start, cand)]
    cand = cand[~around.blocked[local_body(start.type_name, end)[0][cand]].any(axis=1)]
    return rotated_cells(start.type_name, end, start.rot)[cand, FREE_CUBE[end]] + start.cell


__all__ = [
    "FOOT",
    "HEAD",
    "FIXED_CUBE",
    "MetamoduleState",
    "Moves",
    "LocalBody",
    "ReferenceMoves",
    "TransitionRows",
    "face_down",
    "generate_moves",
    "landing_cells",
    "local_body",
    "reference_generate_moves",
    "reference_landing_cells",
    "rotated_cells",
    "rotated_faces",
    "rotated_local",
    "rows_from",
    "self_collides",
    "transition_cloud",
]


def _reference_free_clouds(start: MetamoduleState, cand: np.ndarray, grid: OccupancyGrid):
    """For candidate targets: which clouds are free of blocked cells, and the clouds."""
    end = start.fixed_end
    tab = cloud_table(start.type_name)
    rows = rows_from(start.type_name, end, start.config)[0]
    r = rows[cand]
    indptr, cells = tab.indptr[end], tab.cells[end]
    starts = np.asarray(indptr[r])
    lens = np.asarray(indptr[r + 1]) - starts
    total = int(lens.sum())
    seg = np.zeros(len(cand) + 1, dtype=np.int64)
    np.cumsum(lens, out=seg[1:])
    gather = np.arange(total) - np.repeat(seg[:-1] - starts, lens)
    world = rotated_local(start.rot)[np.asarray(cells[gather])] + start.cell
    hit = grid.blocked(world)
    bad = np.zeros(len(cand), dtype=bool)
    if total:
        bad = np.add.reduceat(hit, seg[:-1].clip(max=max(total - 1, 0))) > 0
        bad &= lens > 0
    return ~bad, world, seg


class ReferenceMoves(NamedTuple):
    """reference_generate_moves' answer: the fields of the Moves generate_moves gives."""

    target: np.ndarray
    cells: np.ndarray
    landing_cell: np.ndarray
    duration_s: np.ndarray
    cloud_indptr: np.ndarray
    cloud_cells: np.ndarray
    """World cells of the clouds, concatenated."""


def reference_generate_moves(
    start: MetamoduleState,
    grid: OccupancyGrid,
    targets: np.ndarray | None = None,
    require_landing: bool = True,
) -> ReferenceMoves:
    """generate_moves written the plain way (the world cells of every candidate cloud
    looked up in the grid): the slow obvious oracle of tests/planner/navigation/test_moves.py
    and the baseline of bench/bench_moves.py. Returns (targets, cells, landing cells,
    durations, cloud indptr, cloud world cells), the fields of the Moves it gave."""
    end = start.fixed_end
    tname = start.type_name
    _, dur, cand = rows_from(tname, end, start.config)
    if targets is not None:
        cand = np.intersect1d(cand, np.asarray(targets, dtype=np.int64))
    if require_landing:
        cand = _reference_landing(start, grid, cand)
    cells = rotated_cells(tname, end, start.rot)[cand] + start.cell
    free = cells[:, FREE_CUBE[end]]
    ok, world, seg = _reference_free_clouds(start, cand, grid)
    lens = np.diff(seg)
    indptr = np.zeros(int(ok.sum()) + 1, dtype=np.int64)
    np.cumsum(lens[ok], out=indptr[1:])
    world = world[np.repeat(ok, lens)]
    return ReferenceMoves(
        target=cand[ok],
        cells=cells[ok],
        landing_cell=free[ok],
        duration_s=dur[cand[ok]],
        cloud_indptr=indptr,
        cloud_cells=world,
    )


def reference_landing_cells(start: MetamoduleState, grid: OccupancyGrid) -> np.ndarray:
    """landing_cells written the plain way: the oracle of tests/planner/navigation/test_moves.py."""
    end = start.fixed_end
    cand = _reference_landing(start, grid, rows_from(start.type_name, end, start.config)[2])
    cells = rotated_cells(start.type_name, end, start.rot)[cand] + start.cell
    cells = cells[~grid.blocked(cells).any(axis=1)]
    return cells[:, FREE_CUBE[end]]
