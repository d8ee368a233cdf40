"""Walking robots on the open floor: the obstacle file, the occupancy grid and its paths.

Pure planning in metres on the floor plane (no physics): sim.locomotion.steering reads the
robot's pose and this map and turns the path into steering inputs.
"""

from __future__ import annotations

from planner.floor_nav.follow import lookahead_point, path_length, remaining_length
from planner.floor_nav.grid import FloorMap, NavError, plan_path
from planner.floor_nav.obstacles import (
    OBSTACLES_FORMAT,
    Box,
    Obstacles,
    load_obstacles,
    obstacles_from_json,
    obstacles_to_json,
    open_floor,
)

__all__ = [
    "OBSTACLES_FORMAT",
    "Box",
    "FloorMap",
    "NavError",
    "Obstacles",
    "load_obstacles",
    "lookahead_point",
    "obstacles_from_json",
    "obstacles_to_json",
    "open_floor",
    "path_length",
    "plan_path",
    "remaining_length",
]
