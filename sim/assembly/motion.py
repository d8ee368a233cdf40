"""A transition under way in the MuJoCo world: the servo path and its phases.

A motion goes toward its target along the joint path at the hardware speeds ("go"); it is
reversed along the same path ("back") after a collision, a failed latch or a servo that does
not arrive; a step whose free end has latched waits for the connector ("latch") before the old
end lets go. Pure state and arithmetic: sim.assembly.world decides when a phase changes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from planner.control.messages import Move

Phase = Literal["go", "back", "latch"]
Reversal = Literal["collision", "latch_failed", "servo_failed"]
"""Why a motion is driven back."""


@dataclass
class Motion:
    """A transition under way."""

    move: Move
    t0: float
    """Start of the current phase (s)."""
    duration: float
    """Time of the whole path at the hardware speeds (s)."""
    a0: np.ndarray
    """(6,) joint targets at the start (rad)."""
    delta: np.ndarray
    """(6,) joint change of the whole path (rad)."""
    phase: Phase = "go"
    s_from: float = 0.0
    """Path parameter where the current phase started."""
    t_end: float = 0.0
    """go/back: when the path's targets arrive; latch: when the old end lets go (s)."""
    why: Reversal | None = None
    """Why the motion is reversed."""
    t_start: float = 0.0
    """When the transition started (s)."""
    landing: tuple[np.ndarray, np.ndarray] | None = None
    """Lattice poses of the bodies after a step (computed when settling starts)."""

    offset: np.ndarray | None = None
    """(6,) how far the joints stood from the targets at the start (rad): what a joint's lag
    is measured from (a servo holding a load stands a little off its target)."""
    held: float = 0.0
    """How long the path has waited for lagging joints (s)."""

    @classmethod
    def begin(
        cls,
        move: Move,
        a0: np.ndarray,
        delta: np.ndarray,
        now: float,
        joints: np.ndarray | None = None,
        time_scale: float = 1.0,
    ) -> Motion:
        """The motion of ``move`` from targets ``a0`` by ``delta`` (6,) (rad), the joints at
        ``joints`` (6,) (rad; for ``lag``), its path ``time_scale`` times the move's duration."""
        mo = cls(move, now, float(move.duration_s) * time_scale, a0, delta)
        mo.t_end = now + mo.duration
        mo.t_start = now
        if joints is not None:
            mo.offset = np.asarray(joints, dtype=np.float64) - a0
        return mo

    @property
    def target(self) -> np.ndarray:
        """(6,) joint targets at the end of the path (rad)."""
        return self.a0 + self.delta

    def _gone(self, now: float) -> float:
        """Path parameter reached going toward the target at ``now``."""
        return 1.0 if self.duration <= 0 else min(1.0, (now - self.t0) / self.duration)

    def servo_targets(self, now: float) -> np.ndarray:
        """(6,) joint targets at ``now`` along the path, going or coming back (rad)."""
        if self.phase == "go":
            s = self._gone(now)
        else:
            s = max(0.0, self.s_from - (now - self.t0) / self.duration)
        return self.a0 + s * self.delta

    def lag(self, joints: np.ndarray, now: float) -> float:
        """How far (rad) the joint furthest behind its target at ``now`` lags, beyond where it
        stood from its target at the start."""
        off = 0.0 if self.offset is None else self.offset
        return float(np.abs(np.asarray(joints) - self.servo_targets(now) - off).max())

    def hold(self, dt: float) -> None:
        """The path's targets stay where they are for ``dt`` more seconds (a joint lags)."""
        self.t0 += dt
        self.t_end += dt
        self.held += dt

    def reverse(self, now: float, why: Reversal) -> None:
        """Drive back from where the path has got to, at the same speed."""
        s = self._gone(now)
        self.phase, self.s_from, self.t0, self.why = "back", s, now, why
        self.t_end = now + s * self.duration


@dataclass(frozen=True)
class Paths:
    """The servo paths of several motions at once: ``targets(times)`` is every motion's
    ``servo_targets`` at each time, the same arithmetic element by element."""

    acts: np.ndarray
    """(6 M,) actuator of each target column."""
    a0: np.ndarray
    """(M, 6)"""
    delta: np.ndarray
    """(M, 6)"""
    t0: np.ndarray
    """(M,)"""
    duration: np.ndarray
    """(M,) (a motion under way has a positive duration: one without ends as it starts)"""
    s_from: np.ndarray
    """(M,)"""
    going: np.ndarray
    """(M,) bool: phase "go" (else "back")"""

    @classmethod
    def of(cls, motions: list[Motion], acts: list[np.ndarray]) -> Paths:
        """The paths of ``motions`` (none latching) whose servos are ``acts`` (each (6,))."""
        return cls(
            np.concatenate(acts),
            np.array([mo.a0 for mo in motions]),
            np.array([mo.delta for mo in motions]),
            np.array([mo.t0 for mo in motions]),
            np.array([mo.duration for mo in motions]),
            np.array([mo.s_from for mo in motions]),
            np.array([mo.phase == "go" for mo in motions]),
        )

    def targets(self, times: np.ndarray) -> np.ndarray:
        """(k, 6 M) the targets at each of ``times`` (k,) (rad)."""
        frac = (np.asarray(times, dtype=np.float64)[:, None] - self.t0) / self.duration
        s = np.where(self.going, np.minimum(1.0, frac), np.maximum(0.0, self.s_from - frac))
        out = self.a0[None, :, :] + s[:, :, None] * self.delta[None, :, :]
        return out.reshape(len(out), -1)


__all__ = ["Motion", "Paths", "Phase", "Reversal"]
