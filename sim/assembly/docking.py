"""Docking maths: where a metamodule's parts should be, weld poses, and the latch test.

Pure functions on arrays. Bodies of the MuJoCo model (sim.model_builder) carry their module's
frame: for M2's parts that is the metamodule home frame turned by the type's ``m2_rotation``,
whereas planner.geometry.kinematics gives every part the metamodule home frame; ``body_poses`` converts.
"""

from __future__ import annotations

import functools

import mujoco
import numpy as np

from planner.geometry.configurations import config_table
from planner.geometry.kinematics import FIXED_PART, FREE_PART, part_poses
from planner.geometry.lattice import PITCH_M, ROTATIONS
from planner.geometry.metamodule import TYPES
from planner.navigation.moves import MetamoduleState

END_PART = FIXED_PART
"""Part index of each end (kinematics.FOOT -> 0, HEAD -> 7)."""


@functools.cache
def _module_rot(type_name: str) -> np.ndarray:
    out = np.tile(np.eye(3), (8, 1, 1))
    out[4:] = TYPES[type_name].m2_rotation
    out.setflags(write=False)
    return out


def body_poses(
    type_name: str, theta: np.ndarray, fixed_end: int, rot: int, cell
) -> tuple[np.ndarray, np.ndarray]:
    """World poses of the 8 MuJoCo part bodies: positions (8, 3) m and rotations (8, 3, 3).

    ``theta`` (6,) joint angles (rad), the fixed end's part has lattice rotation ``rot`` and its
    cube is in ``cell``."""
    pp = part_poses(
        TYPES[type_name],
        np.asarray(theta, dtype=np.float64),
        fixed_end,
        ROTATIONS[rot].astype(np.float64),
        np.asarray(cell, dtype=np.float64) + 0.5,
    )
    return pp.pos * PITCH_M, pp.rot @ _module_rot(type_name)


def state_body_poses(state: MetamoduleState) -> tuple[np.ndarray, np.ndarray]:
    """``body_poses`` of a metamodule standing as ``state`` (joints at its lattice angles)."""
    theta = config_table(state.type_name).angles[state.config]
    return body_poses(state.type_name, theta, state.fixed_end, state.rot, state.cell)


def mat_quat(rot: np.ndarray) -> np.ndarray:
    """Quaternion (w, x, y, z) of a rotation matrix (3, 3)."""
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(rot, dtype=np.float64).ravel())
    return q


def weld_data(
    pos1: np.ndarray, rot1: np.ndarray, pos2: np.ndarray | None = None, rot2=None
) -> np.ndarray:
    """``model.eq_data`` row (11 used values) of a weld holding body1 at (pos1, rot1) relative to
    body2 at (pos2, rot2) (world frame; body2 defaults to the world body).

    MuJoCo's weld holds body1's point ``relpos`` (body1 frame) on body2's point ``anchor``
    (body2 frame) and body2's orientation at ``relquat`` in body1's frame. The point is body1's
    origin (the end cube's centre): an anchor far away (the world origin) would turn the small
    angular give of a soft weld into centimetres of slip at the cube."""
    pos2 = np.zeros(3) if pos2 is None else np.asarray(pos2, dtype=np.float64)
    rot2 = np.eye(3) if rot2 is None else np.asarray(rot2, dtype=np.float64)
    rot1 = np.asarray(rot1, dtype=np.float64)
    out = np.zeros(11)
    out[0:3] = rot2.T @ (np.asarray(pos1, dtype=np.float64) - pos2)
    out[6:10] = mat_quat(rot1.T @ rot2)
    out[10] = 1.0  # torquescale
    return out


def pose_error(
    pos: np.ndarray, rot: np.ndarray, want_pos: np.ndarray, want_rot: np.ndarray
) -> tuple[float, float]:
    """Position (m) and angle (rad) between a body's pose and the wanted one."""
    dp = float(np.linalg.norm(np.asarray(pos) - np.asarray(want_pos)))
    rel = np.asarray(want_rot).T @ np.asarray(rot)
    cos = np.clip((np.trace(rel) - 1.0) / 2.0, -1.0, 1.0)
    return dp, float(np.arccos(cos))


def can_latch(
    pos: np.ndarray,
    rot: np.ndarray,
    want_pos: np.ndarray,
    want_rot: np.ndarray,
    pos_tol_m: float,
    angle_tol_rad: float,
) -> bool:
    """Whether an end part at (pos, rot) is close enough to its connector pose to latch."""
    dp, da = pose_error(pos, rot, want_pos, want_rot)
    return dp <= pos_tol_m and da <= angle_tol_rad


__all__ = [
    "END_PART",
    "FREE_PART",
    "body_poses",
    "can_latch",
    "mat_quat",
    "pose_error",
    "state_body_poses",
    "weld_data",
]
