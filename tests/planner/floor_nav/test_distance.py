"""The floor distance field: straight where the goal is in sight, a path's length round a wall,
never shorter than the straight line, uphill into blocked cells."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.floor_nav import Box, FloorMap, NavError, Obstacles, path_length, plan_path
from planner.floor_nav.distance import distance_field

OPEN = FloorMap.build(Obstacles((-2.0, -2.0, 2.0, 2.0), (), "open"), 0.3)
WALL = FloorMap.build(
    Obstacles((-2.0, -2.0, 3.0, 2.0), (Box((0.95, -0.8), (1.05, 0.8)),), "wall"), 0.3
)
GOAL = (2.0, 0.0)


def test_in_sight_of_the_goal_it_is_the_straight_distance():
    f = distance_field(OPEN, (0.5, -0.25))
    pts = np.array([[0.5, -0.25], [-1.0, 1.0], [1.2, 0.3]])
    assert f.at(pts) == pytest.approx(np.linalg.norm(pts - [0.5, -0.25], axis=1))


def test_behind_a_wall_it_is_the_length_of_the_way_round():
    f = distance_field(WALL, GOAL)
    way = path_length(plan_path(WALL, (0.0, 0.0), GOAL))
    got = float(f.at(np.array([[0.0, 0.0]]))[0])
    # any way round crosses x = 1 beyond the wall's end plus the robot's radius
    shortest = 2 * math.hypot(1.0, 0.8 + WALL.radius)
    assert shortest <= got <= way + WALL.resolution


@settings(max_examples=60, deadline=None)
@given(st.integers(0, WALL.blocked.shape[0] - 1), st.integers(0, WALL.blocked.shape[1] - 1))
def test_no_cell_is_nearer_than_the_straight_line(i, j):
    f = distance_field(WALL, GOAL)
    c = WALL.centre((i, j))
    assert f.values[i, j] >= math.dist(c, GOAL) - 1e-9


def test_blocked_cells_rise_away_from_the_free_floor():
    f = distance_field(WALL, GOAL)
    near, into = f.at(np.array([[0.6, 0.0], [0.9, 0.0]]))
    assert into > near


def test_a_goal_inside_an_obstacle_is_refused():
    with pytest.raises(NavError, match="inside obstacle boxes"):
        distance_field(WALL, (1.0, 0.0))
