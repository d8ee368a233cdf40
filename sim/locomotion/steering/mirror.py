"""A robot's reflections onto itself, and the gait each turns a gait into.

A reflection M maps the robot's modules onto each other (``Mirror.swap``) and so each actuated
joint i onto a joint j. Reflected, a rotation by theta about axis a is a rotation by theta
about -M a (a reflection turns the sense of rotation round), so joint j does joint i's motion
mirrored with angle +theta where its axis is -M a_i and -theta where it is +M a_i. A gait
x_i = X_i + R_i sin(phi_i) mirrored is then R_j = R_i, X_j = s_i X_i and phi_j = phi_i (+ pi
where s_i = -1), so a coupling's lag psi_ab = phi_b - phi_a carries the pi of each end.
The mirrored gait walks the mirrored course if the physics is symmetric, which a chaotic gait
need not honour: every mirrored gait is measured before it is used (sim.locomotion.steering.
directions).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco
import numpy as np

Base = tuple[np.ndarray, np.ndarray, np.ndarray]
"""A base gait: amplitudes (J,) rad, offsets (J,) rad, phase lags (E,) rad."""


@dataclass(frozen=True)
class Mirror:
    """A reflection of a robot onto itself."""

    normal: int
    """World axis normal to the mirror plane at the start (0: x, 1: y)."""
    swap: tuple[tuple[str, str], ...]
    """Module name -> the module it is reflected onto (every module once)."""


QUAD6_MIRRORS: dict[str, Mirror] = {
    "front-back": Mirror(
        0, (("S1", "S2"), ("S2", "S1"), ("FL", "BL"), ("BL", "FL"), ("FR", "BR"), ("BR", "FR"))
    ),
    "left-right": Mirror(
        1, (("S1", "S1"), ("S2", "S2"), ("FL", "FR"), ("FR", "FL"), ("BL", "BR"), ("BR", "BL"))
    ),
}
"""Quad6's two reflections (robots.quad6_structure: the spine along x, legs at y = +-1)."""

MIRRORS: dict[str, dict[str, Mirror]] = {"quad6": QUAD6_MIRRORS}
"""The reflections of the built-in robots that have them, by robot name."""

AXIS_PARTS: dict[str, tuple[str, str]] = {"quad6": ("S1.A_outer", "S2.B_outer")}
"""The two parts whose line is a robot's heading axis for walking directions: Quad6's spine
ends, on the twist joints' axis, so neither twist moves the line (the default body axis, the
two parts farthest apart, are leg tops the twists swing round)."""


def joint_mirror(
    joint_names: list[str], model: mujoco.MjModel, mirror: Mirror
) -> tuple[np.ndarray, np.ndarray]:
    """(perm (J,), sign (J,)): joint i is reflected onto joint perm[i] with angle sign[i] x its
    own, from the joints' world axes in ``model``'s rest pose."""
    swap = dict(mirror.swap)
    d = mujoco.MjData(model)
    mujoco.mj_forward(model, d)
    m = np.eye(3)
    m[mirror.normal, mirror.normal] = -1.0
    perm, sign = [], []
    for name in joint_names:
        module, joint = name.split(".", 1)
        image = f"{swap[module]}.{joint}"
        if image not in joint_names:
            raise ValueError(f"mirror: {name}'s image {image} is not an actuated joint")
        j = joint_names.index(image)
        dot = float((m @ d.xaxis[model.joint(name).id]) @ d.xaxis[model.joint(image).id])
        if abs(abs(dot) - 1.0) > 1e-6:
            raise ValueError(f"mirror: {name}'s axis is not reflected onto {image}'s")
        perm.append(j)
        sign.append(-1.0 if dot > 0 else 1.0)
    if sorted(perm) != list(range(len(joint_names))):
        raise ValueError("mirror: the swap does not map the joints one to one")
    return np.array(perm), np.array(sign)


def mirror_base(
    edges: tuple[tuple[int, int], ...], perm: np.ndarray, sign: np.ndarray, base: Base
) -> Base:
    """The gait ``base`` reflected by the joint map (perm, sign) of ``joint_mirror``."""
    amp, off, psi = (np.asarray(a, dtype=np.float64) for a in base)
    out_amp = np.empty_like(amp)
    out_off = np.empty_like(off)
    out_amp[perm] = amp
    out_off[perm] = sign * off
    flip = np.where(sign < 0, math.pi, 0.0)
    out_psi = np.empty_like(psi)
    index = {e: k for k, e in enumerate(edges)}
    for k, (i, j) in enumerate(edges):
        a, b = int(perm[i]), int(perm[j])
        lag = psi[k] + flip[j] - flip[i]
        if (a, b) in index:
            out_psi[index[(a, b)]] = lag
        elif (b, a) in index:
            out_psi[index[(b, a)]] = -lag
        else:
            raise ValueError(f"mirror: coupling {i}-{j} has no image")
    return out_amp, out_off, (out_psi + math.pi) % (2 * math.pi) - math.pi
