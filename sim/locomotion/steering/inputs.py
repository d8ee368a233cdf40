"""Steering inputs on the CPG: a turn input in [-1, 1] and a speed input in [0, 1].

Turn s shifts every joint's offset by s x ``offset_bias`` (rad), scales its amplitude by
1 + s x ``amplitude_asymmetry`` and shifts every coupling's phase lag by s x ``phase_bias``
(rad; zero unless the closed-loop search chose one): the paper's own CPG parameters, moved
together along one direction chosen per robot by optimisation (sim.locomotion.steering.optimize,
.closed_loop). Speed v scales every amplitude (v = 0 stops the gait: amplitudes decay at the
CPG's rate a, the joints come to rest at their offsets).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.locomotion.gait import R_MAX, Layout


@dataclass(frozen=True)
class SteeringLaw:
    """A base gait and the two steering directions of its joints."""

    modes: np.ndarray
    """(J,) joint modes."""
    amplitude: np.ndarray
    """(J,) base amplitude R (rad); (P, J) for a batch whose episodes each walk their own base
    gait (the closed-loop search with ``--base``)."""
    offset: np.ndarray
    """(J,) or (P, J) base offset X (rad)."""
    psi: np.ndarray
    """(E,) or (P, E) phase lags (rad)."""
    offset_bias: np.ndarray
    """(J,) offset change at turn = +1 (rad); (P, J) for a batch whose episodes steer each
    along its own directions (the steering search)."""
    amplitude_asymmetry: np.ndarray
    """(J,) or (P, J) relative amplitude change at turn = +1."""
    phase_bias: np.ndarray | None = None
    """(E,) or (P, E) phase-lag change at turn = +1 (rad); None: phase lags stay the base's."""

    @classmethod
    def from_u(
        cls,
        layout: Layout,
        modes: np.ndarray,
        u: np.ndarray,
        offset_bias: np.ndarray | None = None,
        amplitude_asymmetry: np.ndarray | None = None,
        phase_bias: np.ndarray | None = None,
    ) -> SteeringLaw:
        amp, off, psi = layout.decode(np.asarray(u)[None])
        j = layout.n_joints
        return cls(
            np.asarray(modes),
            amp[0],
            off[0],
            psi[0],
            np.zeros(j) if offset_bias is None else np.asarray(offset_bias, dtype=np.float64),
            np.zeros(j)
            if amplitude_asymmetry is None
            else np.asarray(amplitude_asymmetry, dtype=np.float64),
            None if phase_bias is None else np.asarray(phase_bias, dtype=np.float64),
        )

    def with_directions(
        self,
        offset_bias: np.ndarray,
        asymmetry: np.ndarray,
        phase_bias: np.ndarray | None = None,
    ) -> SteeringLaw:
        """The same base with other directions (``phase_bias`` None: this law's)."""
        return SteeringLaw(
            self.modes,
            self.amplitude,
            self.offset,
            self.psi,
            np.asarray(offset_bias, dtype=np.float64),
            np.asarray(asymmetry, dtype=np.float64),
            self.phase_bias if phase_bias is None else np.asarray(phase_bias, dtype=np.float64),
        )

    def with_base(self, amplitude: np.ndarray, offset: np.ndarray, psi: np.ndarray) -> SteeringLaw:
        return SteeringLaw(
            self.modes,
            np.asarray(amplitude, dtype=np.float64),
            np.asarray(offset, dtype=np.float64),
            np.asarray(psi, dtype=np.float64),
            self.offset_bias,
            self.amplitude_asymmetry,
            self.phase_bias,
        )

    def cpg_parameters(
        self, turn: np.ndarray, speed: np.ndarray, rows: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(modes, R, X, psi) of P networks, each (P, J) or (P, E), for inputs turn (P,) in
        [-1, 1] and speed (P,) in [0, 1] (clipped); ``rows`` picks the episodes' rows of
        per-episode directions or base gaits."""
        s = np.clip(np.asarray(turn, dtype=np.float64), -1.0, 1.0)[:, None]
        v = np.clip(np.asarray(speed, dtype=np.float64), 0.0, 1.0)[:, None]
        p = len(s)

        def pick(a: np.ndarray) -> np.ndarray:
            if a.ndim == 2 and rows is not None:
                return a[rows]
            return a if a.ndim == 2 else np.tile(a, (p, 1))

        bias, asym = pick(self.offset_bias), pick(self.amplitude_asymmetry)
        amp = np.clip(pick(self.amplitude) * (1.0 + s * asym), 0.0, R_MAX) * v
        off = pick(self.offset) + s * bias
        psi = pick(self.psi)
        if self.phase_bias is not None:
            psi = psi + s * pick(self.phase_bias)
        return np.tile(self.modes, (p, 1)), amp, off, psi
