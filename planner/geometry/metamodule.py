"""The Roombots module and the four metamodule types as data (docs/conventions.md, "The module
and the metamodule").

Everything is expressed in the metamodule's *home frame* (all joints at 0, cell units): cube 0
(M1.A) centred at the origin and the chain running along +x to cube 3 (M2.B) at (3, 0, 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

TYPE_NAMES: tuple[str, ...] = ("PAR", "PER", "SRS", "SRZ")
"""Metamodule types; the twist between M1 and M2 is TWIST_QUARTERS[type] x 90 deg about x."""

TWIST_QUARTERS = {"PER": 0, "SRS": 1, "PAR": 2, "SRZ": 3}

PART_NAMES: tuple[str, ...] = (
    "M1.A_outer",
    "M1.A_inner",
    "M1.B_inner",
    "M1.B_outer",
    "M2.A_outer",
    "M2.A_inner",
    "M2.B_inner",
    "M2.B_outer",
)
"""The 8 rigid parts (hemispheres) in chain order, foot (M1.A_outer) to head (M2.B_outer)."""

PART_CUBE = np.array([0, 0, 1, 1, 2, 2, 3, 3])
"""Which of the 4 cubes each part belongs to."""

JOINT_CHILD_PART = np.array([1, 2, 3, 5, 6, 7])
"""Joint j connects part JOINT_CHILD_PART[j] - 1 to JOINT_CHILD_PART[j] (parts 3 and 4 are bolted)."""

JOINT_IS_OUTER = np.array([True, False, True, True, False, True])
"""Outer joints turn about a body diagonal (lattice step 120 deg); inner about the long axis (90)."""

STEP_RAD = np.where(JOINT_IS_OUTER, 2 * np.pi / 3, np.pi / 2)
"""Joint angle of one lattice step (rad)."""

STEPS_PER_TURN = np.where(JOINT_IS_OUTER, 3, 4)

SPEED_RAD_S = np.where(JOINT_IS_OUTER, 2 * np.pi / 2.0, 2 * np.pi / 3.0)
"""Hardware joint speed (rad/s): outer 360 deg in 2 s, centre 360 deg in 3 s (paper §III)."""

TORQUE_NM = np.where(JOINT_IS_OUTER, 7.0, 5.0)
"""Hardware joint torque (N m): outer 7, centre 5."""

MODULE_MASS_KG = 1.4
"""Mass of one module (two cubes, four hemispheres)."""

FOOT_FACE = np.array([-1, 0, 0])
"""Outward normal of the foot end face (M1.A_outer -x), in the foot part's home frame."""

HEAD_FACE = np.array([1, 0, 0])
"""Outward normal of the head end face (M2.B_outer +x), in the head part's home frame."""


def rot_x_quarters(quarters: int) -> np.ndarray:
    """Integer rotation by quarters x 90 deg about +x."""
    c = [1, 0, -1, 0][quarters % 4]
    s = [0, 1, 0, -1][quarters % 4]
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=np.int64)


@dataclass(frozen=True)
class MetamoduleType:
    """Joint axes of one metamodule type in its home frame (cell units)."""

    name: str
    twist_quarters: int
    axis_points: np.ndarray
    """(6, 3) a point on each joint axis (cell units)."""
    axis_dirs: np.ndarray
    """(6, 3) unit direction of each joint axis."""
    m2_rotation: np.ndarray
    """(3, 3) rotation of M2's module frame relative to M1's."""
    part_faces: tuple[tuple[tuple[int, int, int], ...], ...]
    """For each of the 8 parts, the outward normals of the cube faces it owns (home frame)."""


def _int3(v: np.ndarray) -> tuple[int, int, int]:
    return (int(v[0]), int(v[1]), int(v[2]))


def _module_faces(rot: np.ndarray) -> list[tuple[tuple[int, int, int], ...]]:
    a_outer = [(-1, 0, 0), (0, 1, 0), (0, 0, 1)]
    a_inner = [(1, 0, 0), (0, -1, 0), (0, 0, -1)]
    b_inner = [(-1, 0, 0), (0, -1, 0), (0, 0, -1)]
    b_outer = [(1, 0, 0), (0, 1, 0), (0, 0, 1)]
    return [
        tuple(_int3(rot @ np.array(f)) for f in faces)
        for faces in (a_outer, a_inner, b_inner, b_outer)
    ]


def metamodule_type(name: str) -> MetamoduleType:
    """The metamodule type called ``name`` (one of TYPE_NAMES)."""
    if name not in TWIST_QUARTERS:
        raise ValueError(f"unknown metamodule type {name!r}; valid: {', '.join(TYPE_NAMES)}")
    q = TWIST_QUARTERS[name]
    r2 = rot_x_quarters(q)
    d_a = np.array([-1.0, 1.0, 1.0]) / np.sqrt(3)
    d_b = np.array([1.0, 1.0, 1.0]) / np.sqrt(3)
    ex = np.array([1.0, 0.0, 0.0])
    points = np.array([[0, 0, 0], [0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 0, 0], [3, 0, 0]], float)
    dirs = np.stack([d_a, ex, d_b, r2 @ d_a, r2 @ ex, r2 @ d_b])
    faces = tuple(_module_faces(np.eye(3, dtype=np.int64)) + _module_faces(r2))
    return MetamoduleType(name, q, points, dirs, r2.astype(float), faces)


TYPES: dict[str, MetamoduleType] = {n: metamodule_type(n) for n in TYPE_NAMES}
