"""The move generator against a slow, obvious reference, and the walking fact of
docs/conventions.md, "Facts to check an implementation against"."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.geometry.configurations import config_table
from planner.geometry.kinematics import FOOT, HEAD
from planner.geometry.lattice import ROT_COMPOSE, ROTATIONS
from planner.geometry.metamodule import TYPE_NAMES
from planner.navigation.moves import (
    END_FACE,
    MetamoduleState,
    generate_moves,
    self_collides,
    transition_cloud,
)
from planner.navigation.occupancy import OccupancyGrid

pytestmark = pytest.mark.usefixtures("cloud_tables")

DOWN_ROTS = {end: [r for r in range(24) if (ROTATIONS[r] @ END_FACE[end] == (0, 0, -1)).all()]
             for end in (FOOT, HEAD)}  # fmt: skip


def standing_states(type_name: str, grid: OccupancyGrid, cell=(0, 0, 0)):
    """States whose fixed end holds a floor plate and whose free end holds another."""
    out = []
    for end in (FOOT, HEAD):
        for rot in DOWN_ROTS[end]:
            for c in range(1296):
                s = MetamoduleState(type_name, c, end, rot, cell)
                if grid.blocked(s.cells()).any():
                    continue
                if grid.is_connector(s.free_cell()[None], s.free_face()[None])[0]:
                    out.append(s)
    return out


def reference_moves(start: MetamoduleState, grid: OccupancyGrid) -> set[int]:
    """Every target, checked one at a time with the plain per-transition functions."""
    found = set()
    for b in range(1296):
        if b == start.config or self_collides(start, b):
            continue
        after = MetamoduleState(start.type_name, b, start.fixed_end, start.rot, start.cell)
        if not grid.is_connector(after.free_cell()[None], after.free_face()[None])[0]:
            continue
        if grid.blocked(transition_cloud(start, b)).any():
            continue
        found.add(b)
    return found


@pytest.fixture(scope="module")
def cluttered_grid():
    rng = np.random.default_rng(7)
    grid = OccupancyGrid((-10, -10, 0), (20, 20, 10))
    grid.set_floor(-10, -10, 10, 10)
    cells = rng.integers((-6, -6, 0), (6, 6, 3), size=(40, 3))
    cells = cells[np.abs(cells).sum(axis=1) > 4]  # keep the origin's neighbourhood open
    grid.add(cells, dockable=True)
    return grid


_STANDING: dict[str, list] = {}


@pytest.mark.slow
@settings(max_examples=25, deadline=None)
@given(type_name=st.sampled_from(TYPE_NAMES), pick=st.integers(0, 10**6))
def test_generator_matches_reference(type_name, pick, cluttered_grid):
    if type_name not in _STANDING:
        _STANDING[type_name] = standing_states(type_name, cluttered_grid)
    states = _STANDING[type_name]
    start = states[pick % len(states)]
    moves = generate_moves(start, cluttered_grid)
    assert set(moves.target.tolist()) == reference_moves(start, cluttered_grid)
    for i in range(len(moves)):
        assert np.array_equal(moves.cloud(i), transition_cloud(start, int(moves.target[i])))
        after = moves.state(i)
        assert after.fixed_end == 1 - start.fixed_end
        assert np.array_equal(after.cells(), moves.cells[i])
        # the end that latched now holds a connector, face first
        assert cluttered_grid.is_connector(np.array([after.cell]), after.fixed_face()[None])[0]


@pytest.mark.slow
def test_no_part_below_floor_or_through_blocks(floor_grid):
    start = standing_states("SRZ", floor_grid)[0]
    moves = generate_moves(start, floor_grid)
    assert len(moves) > 0
    assert (moves.cloud_cells[:, 2] >= 0).all()
    wall = OccupancyGrid(tuple(floor_grid.lo), tuple(floor_grid.shape))
    wall.set_floor(-20, -20, 20, 20)
    wall.add(np.array([[x, y, z] for x in range(-3, 4) for y in (2,) for z in range(4)]), False)
    for i in range(len(moves2 := generate_moves(start, wall))):
        assert not wall.blocked(moves2.cloud(i)).any()
    assert len(moves2) < len(moves)


def test_swap_keeps_world_pose():
    s = MetamoduleState("SRS", 300, FOOT, 5, (2, 3, 0))
    t = s.swapped()
    assert np.array_equal(s.cells(), t.cells())
    assert t.swapped() == s
    table = config_table("SRS")
    assert t.rot == ROT_COMPOSE[s.rot, table.free_rot[FOOT, 300]]


def _floor_successors(type_name, state):
    end, rot, cell = state
    cells = config_table(type_name).cells[end] @ ROTATIONS[rot].T + cell
    faces = config_table(type_name).free_face[end] @ ROTATIONS[rot].T
    free = cells[:, 3 if end == FOOT else 0]
    ok = (cells[:, :, 2] >= 0).all(1) & (free[:, 2] == 0) & (faces == (0, 0, -1)).all(1)
    table = config_table(type_name)
    for b in np.flatnonzero(ok):
        yield 1 - end, int(ROT_COMPOSE[rot, table.free_rot[end, b]]), tuple(int(v) for v in free[b])


@pytest.mark.slow
@pytest.mark.parametrize("type_name", TYPE_NAMES)
def test_ten_cells_any_direction_in_six_steps(type_name):
    """End poses only: 10 cells in any axis direction take 6 steps (docs/conventions.md)."""
    front = {(FOOT, r, (0, 0, 0)) for r in DOWN_ROTS[FOOT]}
    seen = set(front)
    first = {}
    for step in range(1, 7):
        front = {n for s in front for n in _floor_successors(type_name, s)} - seen
        seen |= front
        for _, _, cell in front:
            first.setdefault(cell, step)
    for target in [(10, 0, 0), (-10, 0, 0), (0, 10, 0), (0, -10, 0)]:
        assert first.get(target) == 6


def _random_grid(rng: np.random.Generator) -> OccupancyGrid:
    """A small world with dockable and undockable blockers, a partial floor and (cells near its
    border) the clipping of look-ups outside the box."""
    shape = tuple(int(v) for v in rng.integers((6, 6, 4), (16, 16, 10)))
    lo = tuple(int(v) for v in rng.integers(-8, 0, size=3))
    lo = (lo[0], lo[1], 0)
    grid = OccupancyGrid(lo, shape)
    a = rng.integers(0, 4, size=2) + np.array(lo[:2])
    b = np.array(lo[:2]) + np.array(shape[:2]) - rng.integers(0, 4, size=2)
    grid.set_floor(int(a[0]), int(a[1]), int(b[0]), int(b[1]))
    n = int(rng.integers(0, 40))
    cells = rng.integers(lo, np.array(lo) + np.array(shape), size=(n, 3))
    dock = rng.random(n) < 0.6
    grid.add(cells[dock], dockable=True)
    grid.add(cells[~dock], dockable=False)
    return grid


def _random_state(rng: np.random.Generator, type_name: str, grid: OccupancyGrid):
    """A random pose, mostly standing on the floor inside the box (so that it has moves), else
    anywhere in or a little outside the box; its own cells are taken out of the grid (as a
    controller's view does)."""
    end = int(rng.integers(2))
    if rng.random() < 0.75:
        cell = rng.integers(grid.lo, grid.lo + grid.shape) * (1, 1, 0)
        rot = int(rng.choice(DOWN_ROTS[end]))
        up = np.flatnonzero(
            (config_table(type_name).cells[end] @ ROTATIONS[rot].T)[:, :, 2].min(1) >= 0
        )
        config = int(rng.choice(up))
    else:
        cell = rng.integers(grid.lo - 2, grid.lo + grid.shape + 2)
        rot, config = int(rng.integers(24)), int(rng.integers(1296))
    s = MetamoduleState(type_name, config, end, rot, tuple(int(v) for v in cell))
    own = s.cells()
    own = own[grid.inside(own)]
    while grid.blocked(own).any():
        c = own[grid.blocked(own)][:1]
        grid.remove(c, dockable=bool(grid.dock(c)[0]))
    return s


@pytest.mark.slow
@settings(max_examples=60, deadline=None)
@given(type_name=st.sampled_from(TYPE_NAMES), seed=st.integers(0, 2**32 - 1))
def test_fast_generator_equals_first_version(type_name, seed):
    """generate_moves (one look-up of the cells around) gives exactly what its first version
    gave (every candidate's cloud looked up in the grid): same moves, order, cells, clouds,
    durations and states after, with and without landing and target restrictions."""
    from planner.navigation.moves import (
        landing_cells,
        reference_generate_moves,
        reference_landing_cells,
    )

    rng = np.random.default_rng(seed)
    grid = _random_grid(rng)
    for _ in range(6):
        s = _random_state(rng, type_name, grid)
        targets = rng.choice(1296, size=int(rng.integers(1, 400)), replace=False)
        for kw in ({}, {"require_landing": False}, {"targets": targets},
                   {"targets": targets, "require_landing": False}):  # fmt: skip
            m = generate_moves(s, grid, **kw)
            target, cells, landing, dur, indptr, world = reference_generate_moves(s, grid, **kw)
            assert np.array_equal(m.target, target)
            assert np.array_equal(m.cells, cells)
            assert np.array_equal(m.landing_cell, landing)
            assert np.array_equal(m.duration_s, dur)
            assert np.array_equal(m.cloud_indptr, indptr)
            assert np.array_equal(m.cloud_cells, world) and m.cloud_cells.dtype == world.dtype
            for i in rng.choice(len(m), size=min(len(m), 5), replace=False) if len(m) else []:
                assert np.array_equal(m.cloud(int(i)), world[indptr[i] : indptr[i + 1]])
                moved = MetamoduleState(type_name, int(target[i]), s.fixed_end, s.rot, s.cell)
                assert m.state(int(i)) == moved.swapped()
        assert np.array_equal(landing_cells(s, grid), reference_landing_cells(s, grid))


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32 - 1))
def test_near_equals_cell_lookups(seed):
    """OccupancyGrid.near (kept flat offsets, no clipping inside the box) gives what blocked,
    dock and floor_connector give cell by cell, in the box, on its border and far outside."""
    from planner.navigation.moves import rotated_local

    rng = np.random.default_rng(seed)
    grid = _random_grid(rng)
    for _ in range(8):
        rot = int(rng.integers(24))
        cell = rng.integers(grid.lo - 7, grid.lo + grid.shape + 7)
        cells = rotated_local(rot) + cell
        blocked, dock, floor = grid.near(cell, rotated_local(rot), ("test", rot))
        assert np.array_equal(blocked, grid.blocked(cells))
        assert np.array_equal(dock, grid.dock(cells))
        assert np.array_equal(floor, grid.floor_connector(cells))


def test_durations_from_joint_tables_equal_motion_model():
    """rows_from's durations (joint time tables) are motion.duration_s's, float for float."""
    from planner.geometry.configurations import all_steps
    from planner.geometry.motion import duration_s
    from planner.navigation.moves import rows_from

    steps = all_steps()
    for config in range(0, 1296, 5):
        got = rows_from("SRS", HEAD, config)[1]
        assert np.array_equal(got, duration_s(steps[config][None, :], steps))


@pytest.mark.slow
@settings(max_examples=30, deadline=None)
@given(type_name=st.sampled_from(TYPE_NAMES), seed=st.integers(0, 2**32 - 1))
def test_fast_map_layer_equals_first_version(type_name, seed):
    """approach.expand (the approach maps' and floor tables' breadth-first layer, reading the
    cells around each pose once) finds exactly the states its first version found, and marks
    the same poses seen, on random fronts (in, on and off the box) in random worlds."""
    from planner.navigation.approach import expand, reference_expand

    rng = np.random.default_rng(seed)
    grid = _random_grid(rng)
    n = int(rng.integers(1, 40))
    rots = rng.integers(0, 24, n)
    cells = rng.integers(grid.lo - 1, grid.lo + grid.shape + 1, size=(n, 3))
    cells[: n // 2, 2] = 0
    configs = rng.integers(0, 1296, n)
    seen = rng.random((2, 24, *(int(v) for v in grid.shape))) < 0.3
    mine, first = seen.copy(), seen.copy()
    got = expand(type_name, FOOT, rots, cells, configs, grid, mine)
    want = reference_expand(type_name, FOOT, rots, cells, configs, grid, first)
    for a, b in zip(got, want, strict=True):
        assert np.array_equal(a, b) and a.dtype == b.dtype
    assert np.array_equal(mine, first)
    got = expand(type_name, HEAD, rots, cells, configs, grid, mine)
    want = reference_expand(type_name, HEAD, rots, cells, configs, grid, first)
    for a, b in zip(got, want, strict=True):
        assert np.array_equal(a, b) and a.dtype == b.dtype
    assert np.array_equal(mine, first)
