"""The 1296 lattice configurations of a metamodule type and what each looks like on the grid.

A configuration is a vector of joint *steps*: outer joints in 120 deg steps (0..2), inner joints
in 90 deg steps (0..3); 3^4 x 4^2 = 1296. Configuration index = mixed-radix number of the steps,
joint 1 most significant.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from planner.geometry.kinematics import FIXED_CUBE, FIXED_PART, FOOT, FREE_PART, HEAD, part_poses
from planner.geometry.lattice import ROTATIONS, rotation_index
from planner.geometry.metamodule import FOOT_FACE, HEAD_FACE, STEP_RAD, STEPS_PER_TURN, TYPES
from planner.geometry.shapes import SHAPES, classify_paths

N_CONFIGS = int(np.prod(STEPS_PER_TURN))
"""1296 lattice configurations per metamodule type."""


@functools.cache
def all_steps() -> np.ndarray:
    """(1296, 6) joint steps of every configuration, in index order (read-only, shared)."""
    grids = np.meshgrid(*[np.arange(n) for n in STEPS_PER_TURN], indexing="ij")
    steps = np.stack([g.ravel() for g in grids], axis=1)
    steps.setflags(write=False)
    return steps


def config_index(steps: np.ndarray) -> np.ndarray:
    """Index of configuration(s) with joint ``steps`` (..., 6) (taken modulo a turn)."""
    s = np.asarray(steps) % STEPS_PER_TURN
    idx = np.zeros(s.shape[:-1], dtype=np.int64)
    for j in range(6):
        idx = idx * STEPS_PER_TURN[j] + s[..., j]
    return idx


@dataclass(frozen=True)
class ConfigTable:
    """Every lattice configuration of one type, seen from either fixed end.

    Arrays indexed [end, config] where end is kinematics.FOOT or HEAD. Cells are integer offsets
    in the fixed part's frame from the fixed cube's cell, in chain order (cube 0 = M1.A first).
    """

    type_name: str
    steps: np.ndarray
    """(1296, 6) joint steps."""
    angles: np.ndarray
    """(1296, 6) joint angles (rad)."""
    cells: np.ndarray
    """(2, 1296, 4, 3) cube cells relative to the fixed cube, fixed part's frame."""
    free_rot: np.ndarray
    """(2, 1296) index into lattice.ROTATIONS of the free end part relative to the fixed part."""
    free_face: np.ndarray
    """(2, 1296, 3) outward normal of the free end face, fixed part's frame."""
    shape: np.ndarray
    """(1296,) index into shapes.SHAPES (same from both ends)."""

    def shape_counts(self) -> dict[str, int]:
        """Number of configurations of each shape."""
        return {s: int((self.shape == i).sum()) for i, s in enumerate(SHAPES)}


@functools.cache
def config_table(type_name: str) -> ConfigTable:
    """The configuration table of ``type_name`` (computed once per process)."""
    mt = TYPES.get(type_name)
    if mt is None:
        raise ValueError(f"unknown metamodule type {type_name!r}; valid: {', '.join(TYPES)}")
    steps = all_steps()
    angles = steps * STEP_RAD
    cells = np.zeros((2, N_CONFIGS, 4, 3), dtype=np.int64)
    free_rot = np.zeros((2, N_CONFIGS), dtype=np.int64)
    free_face = np.zeros((2, N_CONFIGS, 3), dtype=np.int64)
    for end in (FOOT, HEAD):
        poses = part_poses(mt, angles, end)
        centres = poses.cube_centres
        rounded = np.rint(centres)
        if np.abs(centres - rounded).max() > 1e-9:
            raise AssertionError("a lattice configuration left the grid")
        cells[end] = rounded.astype(np.int64)
        face = HEAD_FACE if end == FOOT else FOOT_FACE
        for c in range(N_CONFIGS):
            r = poses.rot[c, FREE_PART[end]]
            free_rot[end, c] = rotation_index(r)
            free_face[end, c] = ROTATIONS[free_rot[end, c]] @ face
            # every part of a lattice configuration is lattice-aligned
            for p in range(8):
                rotation_index(poses.rot[c, p])
    shape = classify_paths(cells[FOOT])
    for arr in (angles, cells, free_rot, free_face, shape):
        arr.setflags(write=False)
    return ConfigTable(
        type_name=type_name,
        steps=steps,
        angles=angles,
        cells=cells,
        free_rot=free_rot,
        free_face=free_face,
        shape=shape,
    )


def fixed_cube(end: int) -> int:
    """Chain index of the cube that stays put when ``end`` is fixed."""
    return FIXED_CUBE[end]


def fixed_part(end: int) -> int:
    """Part index of the fixed end."""
    return FIXED_PART[end]


__all__ = [
    "N_CONFIGS",
    "ConfigTable",
    "all_steps",
    "config_index",
    "config_table",
    "fixed_cube",
    "fixed_part",
    "FOOT",
    "HEAD",
]
