"""Part poses of metamodules as a viewer draws them: mesh kinds, module-frame orientations and
the pose of a recipe seed, from planner.geometry.kinematics (cell units).

Part p of metamodule n has orientation ``rot[n, p]`` (the home frame carried by the part) and
cube centre ``pos[n, p]``; M2's parts are turned by the type's ``m2_rotation`` into M2's module
frame, the frame of the meshes (studio.ui.metamodules) and of sim's bodies.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from planner.geometry.configurations import config_table
from planner.geometry.kinematics import FOOT, PartPoses, part_poses
from planner.geometry.lattice import ROTATIONS
from planner.geometry.metamodule import TYPES

if TYPE_CHECKING:
    from planner.recipes.solver import Seed

PART_KINDS = ("A_outer", "A_inner", "B_inner", "B_outer")
"""Mesh of each of the 4 parts of a module; metamodule part p uses PART_KINDS[p % 4]."""


def display_rotations(type_name: str, rot: np.ndarray) -> np.ndarray:
    """(..., 8, 3, 3) mesh orientations from part frames (M2's parts turned into M2's frame)."""
    out = np.array(rot, dtype=np.float64, copy=True)
    out[..., 4:, :, :] = out[..., 4:, :, :] @ TYPES[type_name].m2_rotation
    return out


def matrix_wxyz(m: np.ndarray) -> np.ndarray:
    """(..., 4) unit quaternions (w, x, y, z) of rotation matrices ``m`` (..., 3, 3).

    Mike Day's "Converting a Rotation Matrix to a Quaternion": of four formulas, the one whose
    pivot ``t`` is large for this matrix; the same operations as viser.transforms.SO3.from_matrix
    (the same numbers) without the playback importing viser."""
    m00, m11, m22 = m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]
    xy, yx = m[..., 0, 1], m[..., 1, 0]
    xz, zx = m[..., 0, 2], m[..., 2, 0]
    yz, zy = m[..., 1, 2], m[..., 2, 1]
    t0, t1 = 1 + m00 - m11 - m22, 1 - m00 + m11 - m22
    t2, t3 = 1 - m00 - m11 + m22, 1 + m00 + m11 + m22
    q0 = np.stack([zy - yz, t0, yx + xy, xz + zx], axis=-1)
    q1 = np.stack([xz - zx, yx + xy, t1, zy + yz], axis=-1)
    q2 = np.stack([yx - xy, xz + zx, zy + yz, t2], axis=-1)
    q3 = np.stack([t3, zy - yz, xz - zx, yx - xy], axis=-1)
    below, x_first, x_neg = m22 < 0, m00 > m11, m00 < -m11
    t = np.where(below, np.where(x_first, t0, t1), np.where(x_neg, t2, t3))
    q = np.where(
        below[..., None],
        np.where(x_first[..., None], q0, q1),
        np.where(x_neg[..., None], q2, q3),
    )
    return (q * 0.5 / np.sqrt(t[..., None])).astype(m.dtype)


def metamodule_wxyz(type_name: str, rot: np.ndarray) -> np.ndarray:
    """(N, 8, 4) quaternions of the module frames of N metamodules' parts (rot (N, 8, 3, 3))."""
    rot = display_rotations(type_name, rot)
    return matrix_wxyz(rot.reshape(-1, 3, 3)).reshape(rot.shape[:-2] + (4,))


def metamodule_kinds(n: int) -> tuple[str, ...]:
    """Mesh kind of each of the 8 n parts of n metamodules, metamodule-major."""
    return tuple(PART_KINDS[p % 4] for _ in range(n) for p in range(8))


def seed_pose(type_name: str, seed: Seed, theta: np.ndarray | None = None) -> PartPoses:
    """World part poses of a recipe seed (its lattice configuration, or joint angles ``theta``
    in rad)."""
    table = config_table(type_name)
    angles = table.angles[int(seed.config)] if theta is None else theta
    foot = np.asarray(seed.cells[0], dtype=np.float64) + 0.5
    return part_poses(TYPES[type_name], angles, FOOT, ROTATIONS[int(seed.foot_rot)], foot)
