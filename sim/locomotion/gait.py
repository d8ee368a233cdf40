"""Gait parameters: joint modes plus R, X per joint and psi per coupling; their unit-cube encoding.

Optimisers work on u in [0, 1]^D, D = 2 J + E, laid out as [R_1..R_J, X_1..X_J, psi_1..psi_E];
R maps linearly to [0, R_MAX] rad (clipped), X and psi to [-pi, pi) rad (periodic: they wrap).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal, NamedTuple

import numpy as np
from numpy.typing import ArrayLike

from sim.locomotion.cpg import LOCKED, MODE_NAMES, OSCILLATION, ROTATION

R_MAX = np.pi
"""Upper bound of the oscillation amplitude (rad): a swing of +-pi about X covers the whole
circle, and the servo's speed limit already turns amplitudes above about 1.9 rad (outer joints at
0.26 Hz) into a slew-limited wave whose swing tends to the triangle wave of the rated speed (3.0
rad outer, 2.0 rad centre), so pi leaves that whole range to the optimiser
(docs/locomotion.md, "CPG")."""

R_MAX_BEFORE = 2.5
"""The amplitude bound of gait files that do not record theirs (``r_max``)."""

GaitSetting = Literal["rotation", "hybrid-rotation", "oscillation", "hybrid"]
"""The paper's joint-mode settings."""

SETTINGS: dict[GaitSetting, tuple[int, ...]] = {
    "rotation": (ROTATION,),
    "hybrid-rotation": (ROTATION, LOCKED),
    "oscillation": (OSCILLATION,),
    "hybrid": (OSCILLATION, ROTATION, LOCKED),
}
"""The paper's four joint-mode settings: the modes each joint may take."""


@dataclass(frozen=True)
class Layout:
    """Where each parameter sits in the unit-cube vector."""

    n_joints: int
    n_edges: int

    @property
    def dim(self) -> int:
        return 2 * self.n_joints + self.n_edges

    def periodic(self) -> np.ndarray:
        """(D,) True for the angle dimensions (X, psi), which wrap around."""
        mask = np.ones(self.dim, dtype=bool)
        mask[: self.n_joints] = False
        return mask

    def decode(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(R (P, J) rad, X (P, J) rad, psi (P, E) rad) of unit vectors u (P, D)."""
        u = np.atleast_2d(np.asarray(u, dtype=np.float64))
        bad = np.argwhere(~np.isfinite(u))
        if len(bad):
            # a NaN here (or an inf angle, whose wrap is NaN) becomes a NaN servo target that
            # MuJoCo zeroes with an "unstable" warning at every start the gait is run from
            g, k = (int(v) for v in bad[0])
            raise ValueError(f"u: gait parameters must be finite, got {u[g, k]} at [{g}, {k}]")
        j = self.n_joints
        amp = np.clip(u[:, :j], 0.0, 1.0) * R_MAX
        off = (np.mod(u[:, j : 2 * j], 1.0) - 0.5) * 2 * np.pi
        psi = (np.mod(u[:, 2 * j :], 1.0) - 0.5) * 2 * np.pi
        return amp, off, psi

    def encode(self, amp: ArrayLike, off: ArrayLike, psi: ArrayLike) -> np.ndarray:
        """Inverse of decode (P, D)."""
        amp, off, psi = (np.atleast_2d(np.asarray(a, dtype=np.float64)) for a in (amp, off, psi))
        return np.concatenate(
            [
                amp / R_MAX,
                np.mod(off / (2 * np.pi) + 0.5, 1.0),
                np.mod(psi / (2 * np.pi) + 0.5, 1.0),
            ],
            axis=1,
        )


def gait_to_json(
    joint_names: list[str], edges: tuple[tuple[int, int], ...], modes: np.ndarray, u: np.ndarray
) -> dict[str, Any]:
    """Every joint's mode and parameters and every coupling, as JSON-ready data."""
    layout = Layout(len(joint_names), len(edges))
    amp, off, psi = layout.decode(u[None])
    return {
        "joints": [
            {"name": n, "mode": MODE_NAMES[int(m)], "R": float(a), "X": float(x)}
            for n, m, a, x in zip(joint_names, modes, amp[0], off[0], strict=True)
        ],
        "couplings": [
            {"i": int(i), "j": int(j), "psi": float(p)}
            for (i, j), p in zip(edges, psi[0], strict=True)
        ],
        "u": [float(v) for v in u],
        "r_max": float(R_MAX),
    }


class Gait(NamedTuple):
    """A gait: joint modes and their unit-cube parameters."""

    modes: np.ndarray
    """(J,) mode of each joint (cpg.MODE_NAMES)."""
    u: np.ndarray
    """(D,) parameters in the unit cube (Layout)."""


def gait_from_json(data: dict[str, Any], n_joints: int, n_edges: int) -> Gait:
    """(modes (J,), u (D,)) of a gait file's 'joints'/'couplings' (u taken exactly if stored,
    its amplitude part rescaled if the file's ``r_max`` is not ours)."""
    joints = data["joints"]
    if len(joints) != n_joints or len(data["couplings"]) != n_edges:
        raise ValueError("gait file does not match the robot's joints and couplings")
    modes = np.array([MODE_NAMES.index(j["mode"]) for j in joints])
    if "u" in data:
        u = np.array(data["u"], dtype=np.float64)
        r_max = float(data.get("r_max", R_MAX_BEFORE))
        if r_max != R_MAX:  # a file of another amplitude bound: the same amplitudes in ours
            u[:n_joints] = np.clip(u[:n_joints], 0.0, 1.0) * r_max / R_MAX
        return Gait(modes=modes, u=u)
    layout = Layout(n_joints, n_edges)
    u = layout.encode(
        [[j["R"] for j in joints]],
        [[j["X"] for j in joints]],
        [[c["psi"] for c in data["couplings"]]],
    )[0]
    return Gait(modes=modes, u=u)
