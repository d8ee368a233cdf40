"""The physics steps between two checks of the MuJoCo world while metamodules move.

``MujocoWorld`` checks motions, contacts and welds every few steps and acts on events and
frames at a step's start; between those, nothing but the servo targets changes, so the steps
are taken in one Python call: ``step_times`` says which steps those are (the times MuJoCo's
clock reaches, by its own arithmetic), ``MoverSteps`` writes every mover's targets at each
(``sim.assembly.motion.Paths``, the same numbers as ``Motion.servo_targets``) and steps.
The trace is bit-identical to one call per step (tests/golden/traces).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from sim.assembly.hardware import Hardware
from sim.assembly.motion import Motion, Paths


def step_times(now: float, dt: float, most: int, acts_at: Callable[[float], bool]) -> list[float]:
    """Start times of the next steps from ``now`` (at least one, at most ``most``), ending
    short of the first later start at which ``acts_at(t)`` (the world has something to do)."""
    times = [now]
    t = now
    for _ in range(most - 1):
        t += dt  # as mj_step advances data.time
        if acts_at(t):
            break
        times.append(t)
    return times


class MoverSteps:
    """Steps ``hw`` with the servo targets of the motions under way."""

    def __init__(self, hw: Hardware) -> None:
        self.hw = hw
        self._key: tuple = ()
        self._paths: Paths | None = None

    def run(self, motions: dict[int, Motion], times: list[float]) -> None:
        """One physics step per time of ``times``, every mover's targets at that time."""
        paths = self.paths(motions)
        if paths is None:
            self.hw.step(len(times))
        else:
            self.hw.step_driven(paths.acts, paths.targets(np.array(times)))

    def paths(self, motions: dict[int, Motion]) -> Paths | None:
        """The servo paths of ``motions`` not latching, rebuilt only when a motion starts,
        turns back, latches or ends; None when no servo moves."""
        key = tuple(
            (i, id(mo), mo.phase, mo.t0) for i, mo in motions.items() if mo.phase != "latch"
        )
        if self._key != key:
            self._key = key
            moving = [motions[k[0]] for k in key]
            acts = [self.hw.scene.act[k[0]] for k in key]
            self._paths = Paths.of(moving, acts) if moving else None
        return self._paths


__all__ = ["MoverSteps", "step_times"]
