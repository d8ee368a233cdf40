"""The floor map: obstacle files, the occupancy grid, paths round obstacles, bad targets."""

from __future__ import annotations

import json
import math
import re

import pytest

from planner.floor_nav import (
    FloorMap,
    NavError,
    load_obstacles,
    lookahead_point,
    obstacles_from_json,
    obstacles_to_json,
    open_floor,
    path_length,
    plan_path,
    remaining_length,
)
from planner.floor_nav.obstacles import Box, Obstacles

WALL = {
    "format": "roombots-obstacles",
    "version": 1,
    "name": "wall",
    "bounds_m": [-2, -2, 4, 2],
    "boxes": [{"min_m": [0.9, -0.6], "max_m": [1.1, 0.6], "height_m": 0.3}],
}


def test_a_path_goes_round_a_wall_and_keeps_clear_of_it():
    obs = obstacles_from_json(WALL)
    fm = FloorMap.build(obs, 0.25)
    path = plan_path(fm, (0.0, 0.0), (2.0, 0.0))
    assert path[0] == (0.0, 0.0) and path[-1] == (2.0, 0.0)
    # round the wall's end: longer than the straight line, shorter than a wide detour
    assert 2.2 < path_length(path) < 3.2
    for a, b in zip(path[:-1], path[1:], strict=True):
        for t in (0.0, 0.25, 0.5, 0.75, 1.0):
            x, y = a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])
            assert obs.box_at(x, y, 0.2) is None
    assert max(abs(p[1]) for p in path) > 0.6


def test_open_floor_gives_the_straight_line():
    fm = FloorMap.build(open_floor([(2.0, 1.0)]), 0.25)
    path = plan_path(fm, (0.0, 0.0), (2.0, 1.0))
    assert path == [(0.0, 0.0), (2.0, 1.0)]
    assert math.isclose(path_length(path), math.hypot(2, 1))


@pytest.mark.parametrize(
    ("target", "words"),
    [
        ((1.0, 0.0), r"inside obstacle boxes\[0\]"),
        ((1.25, 0.0), "within the robot's radius"),
        ((9.0, 0.0), "off the map"),
        ((3.9, 0.0), "edge"),
    ],
)
def test_a_target_the_robot_cannot_stand_on_is_refused_by_name(target, words):
    fm = FloorMap.build(obstacles_from_json(WALL), 0.25)
    with pytest.raises(NavError, match=words):
        plan_path(fm, (0.0, 0.0), target)


def test_a_closed_off_target_has_no_path():
    ring = dict(WALL, boxes=[{"min_m": [0.5, -2], "max_m": [0.7, 2]}])
    fm = FloorMap.build(obstacles_from_json(ring), 0.2)
    with pytest.raises(NavError, match="no path"):
        plan_path(fm, (0.0, 0.0), (2.0, 0.0))


def test_a_robot_against_a_wall_plans_from_the_nearest_free_cell():
    fm = FloorMap.build(obstacles_from_json(WALL), 0.25)
    path = plan_path(fm, (0.8, 0.0), (-1.0, 0.0))
    assert path[-1] == (-1.0, 0.0) and len(path) >= 2


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"format": "roombots-room"}, "format"),
        ({"version": 2}, "version"),
        ({"bounds_m": [0, 0, -1, 1]}, "bounds_m"),
        ({"bounds_m": [0, 0, 100, 1]}, "bounds_m"),
        ({"boxes": [{"min_m": [1, 1], "max_m": [0, 2]}]}, "boxes[0]"),
        ({"boxes": [{"min_m": [0, 0], "max_m": [1, 1], "height_m": -1}]}, "boxes[0].height_m"),
        ({"boxes": [{"min_m": [0, "a"], "max_m": [1, 1]}]}, "boxes[0].min_m[1]"),
        ({"boxes": [{"min_m": [0, 0], "max_m": [1, 1], "colour": 1}]}, "unknown key"),
        ({"extra": 1}, "unknown key"),
    ],
)
def test_a_bad_obstacles_file_names_its_field(change, field):
    with pytest.raises(NavError) as err:
        obstacles_from_json({**WALL, **change})
    assert re.search(field, str(err.value)) or str(err.value).startswith(field)


def test_obstacles_round_trip_and_files(tmp_path):
    obs = obstacles_from_json(WALL)
    assert obstacles_from_json(obstacles_to_json(obs)) == obs
    f = tmp_path / "o.json"
    f.write_text(json.dumps(WALL))
    assert load_obstacles(f) == obs
    f.write_text("{not json")
    with pytest.raises(NavError, match="cannot read"):
        load_obstacles(f)
    with pytest.raises(NavError, match="cannot read"):
        load_obstacles(tmp_path / "missing.json")


def test_lookahead_walks_along_the_path():
    path = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)]
    assert lookahead_point(path, (0.2, 0.1), 0.3) == pytest.approx((0.5, 0.0))
    assert lookahead_point(path, (0.9, 0.0), 0.5) == pytest.approx((1.0, 0.4))
    assert lookahead_point(path, (1.0, 0.9), 2.0) == (1.0, 1.0)
    assert remaining_length(path, (0.5, 0.0)) == pytest.approx(1.5)


def test_a_grid_too_fine_for_its_map_is_refused():
    with pytest.raises(NavError, match="too fine"):
        FloorMap.build(Obstacles((-25, -25, 25, 25), (Box((0, 0), (1, 1)),)), 0.2, 0.01)
