"""Forward kinematics of a metamodule for continuous joint angles, with either end fixed.

Product of exponentials in the home frame (planner.geometry.metamodule): joint j turns every part beyond
it about its axis. With the foot fixed a part's pose is E_1(t1)...E_m(tm) for the joints before
it; with the head fixed the chain is walked the other way, E_6(-t6)...E_{m+1}(-t_{m+1}), so the
two computations are independent (and tested against each other).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.geometry.metamodule import JOINT_CHILD_PART, PART_CUBE, MetamoduleType

FOOT = 0
"""Fixed end: M1.A_outer (part 0, cube 0)."""
HEAD = 1
"""Fixed end: M2.B_outer (part 7, cube 3)."""

FIXED_PART = (0, 7)
FIXED_CUBE = (0, 3)
FREE_PART = (7, 0)


def rodrigues(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotation matrices (..., 3, 3) about a unit ``axis`` (3,) by ``angle`` (...) rad."""
    angle = np.asarray(angle, dtype=np.float64)
    k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0.0]])
    s = np.sin(angle)[..., None, None]
    c = np.cos(angle)[..., None, None]
    return np.eye(3) + s * k + (1.0 - c) * (k @ k)


def joint_transform(
    mt: MetamoduleType, joint: int, angle: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Home-frame rigid motion (R (..., 3, 3), t (..., 3)) of joint ``joint`` turned by ``angle``."""
    r = rodrigues(mt.axis_dirs[joint], angle)
    q = mt.axis_points[joint]
    return r, q - r @ q


Motion = tuple[np.ndarray, np.ndarray]
"""A rigid motion (R (..., 3, 3), t (..., 3))."""


def _compose(a: Motion, b: Motion) -> Motion:
    ra, ta = a
    rb, tb = b
    return ra @ rb, (ra @ tb[..., None])[..., 0] + ta


@dataclass(frozen=True)
class PartPoses:
    """World poses of the 8 parts of a metamodule (batched over leading dimensions)."""

    rot: np.ndarray
    """(..., 8, 3, 3) orientation of each part's frame (home frame carried along)."""
    pos: np.ndarray
    """(..., 8, 3) centre of the cube each part belongs to (cell units, world)."""

    @property
    def cube_centres(self) -> np.ndarray:
        """(..., 4, 3) centres of the 4 cubes, in chain order."""
        return self.pos[..., ::2, :]


def part_poses(
    mt: MetamoduleType,
    theta: np.ndarray,
    fixed_end: int = FOOT,
    anchor_rot: np.ndarray | None = None,
    anchor_pos: np.ndarray | None = None,
) -> PartPoses:
    """World poses of the 8 parts for joint angles ``theta`` (..., 6) rad.

    The fixed end's part has orientation ``anchor_rot`` (3, 3) and its cube centre is at
    ``anchor_pos`` (3,) (cell units); defaults put it at the origin, unrotated.
    """
    theta = np.asarray(theta, dtype=np.float64)
    batch = theta.shape[:-1]
    anchor_rot = np.eye(3) if anchor_rot is None else np.asarray(anchor_rot, dtype=np.float64)
    anchor_pos = np.zeros(3) if anchor_pos is None else np.asarray(anchor_pos, dtype=np.float64)
    ident: Motion = (np.broadcast_to(np.eye(3), batch + (3, 3)), np.zeros(batch + (3,)))
    home_centres = np.zeros((8, 3))
    home_centres[:, 0] = PART_CUBE
    motions: list[Motion] = [ident] * 8  # each one set below
    if fixed_end == FOOT:
        g = ident
        motions[0] = g
        for j, child in enumerate(JOINT_CHILD_PART):
            if child == 4:  # never: parts 3 and 4 are bolted
                raise AssertionError
            g = _compose(g, joint_transform(mt, j, theta[..., j]))
            motions[child] = g
            if child == 3:
                motions[4] = g
    elif fixed_end == HEAD:
        g = ident
        motions[7] = g
        for j in range(5, -1, -1):
            g = _compose(g, joint_transform(mt, j, -theta[..., j]))
            parent = JOINT_CHILD_PART[j] - 1
            motions[parent] = g
            if parent == 4:
                motions[3] = g
    else:
        raise ValueError(f"fixed_end must be FOOT (0) or HEAD (1), got {fixed_end!r}")
    origin = home_centres[FIXED_PART[fixed_end]]
    rots = np.stack([m[0] for m in motions], axis=-3)
    cent = np.stack([(m[0] @ home_centres[p])[...] + m[1] for p, m in enumerate(motions)], axis=-2)
    world_rot = anchor_rot @ rots
    world_pos = (anchor_rot @ (cent - origin)[..., None])[..., 0] + anchor_pos
    return PartPoses(rot=world_rot, pos=world_pos)
