"""Way-finding round the structure (planner.navigation.floor_paths): the field against a slow
breadth-first search written out plainly, its invariants on random floors, the waypoint."""

import itertools

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.navigation.floor_paths import blocked_floor, field_waypoint, floor_field, line_blocked


def _slow_field(mask: np.ndarray, goals) -> np.ndarray:
    """Relax every cell from its four neighbours until nothing changes (Bellman-Ford)."""
    inf = 10**9
    d = np.full(mask.shape, inf)
    for g in goals:
        d[g] = 0
    changed = True
    while changed:
        changed = False
        for x, y in itertools.product(range(mask.shape[0]), range(mask.shape[1])):
            if mask[x, y] or d[x, y] == 0:
                continue
            best = min(
                (
                    d[x + dx, y + dy]
                    for dx, dy in ((1, 0), (-1, 0), (0, 1), (0, -1))
                    if 0 <= x + dx < mask.shape[0] and 0 <= y + dy < mask.shape[1]
                ),
                default=inf,
            )
            if best + 1 < d[x, y]:
                d[x, y] = best + 1
                changed = True
    return np.where(d >= inf, -1, d)


@settings(max_examples=40, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.integers(4, 12),
    st.integers(4, 12),
    st.floats(0.0, 0.45),
)
def test_floor_field_equals_a_plain_relaxation(seed, nx, ny, density):
    rng = np.random.default_rng(seed)
    mask = rng.random((nx, ny)) < density
    goals = ((int(rng.integers(nx)), int(rng.integers(ny))),)
    mask[goals[0]] = False
    field = floor_field(mask.tobytes(), (nx, ny), goals)
    assert (field == _slow_field(mask, goals)).all()
    # a waypoint n steps on is n closer (or the goal), and never on a blocked cell
    free = np.argwhere(field > 0)
    if len(free):
        start = tuple(free[int(rng.integers(len(free)))])
        p = field_waypoint(field, start, goals[0], 3)
        assert p is not None and not mask[p]
        assert field[p] == max(field[start] - 3, 0)


def test_the_waypoint_goes_round_a_wall():
    # a wall across x = 5 from y = 0 to 8 with the seed behind it: the straight line is
    # blocked, the waypoint leads round the wall's open end (y > 8)
    shape = (12, 12)
    wall = np.array([(5, y, 0) for y in range(9)])
    mask = blocked_floor(shape, wall, grow=1)
    assert mask[4:7, 0:10].all() and not mask[5, 11]
    goal = (9, 3)
    field = floor_field(mask.tobytes(), shape, (goal,))
    here = np.array([1, 3])
    assert line_blocked(mask, here, np.array(goal))
    assert not line_blocked(mask, here, np.array([3, 3]))
    p = field_waypoint(field, here, goal, 7)
    assert p[1] > 3  # heads for the open end, not into the wall
    # walking on from waypoint to waypoint reaches the goal
    for _ in range(10):
        p = field_waypoint(field, p, goal, 7)
    assert p == goal


def test_blocked_floor_counts_only_the_two_lowest_layers():
    cells = np.array([(2, 2, 0), (6, 6, 2)])
    mask = blocked_floor((9, 9), cells, grow=0)
    assert mask[2, 2] and not mask[6, 6] and mask.sum() == 1
