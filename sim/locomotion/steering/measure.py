"""The steering map: each constant input pair's measured speed and turn rate.

A robot without a front walks wherever its gait takes it, so its heading here is the
**course**: the direction of the centre of mass's displacement over the last CPG period
(1 / nu), which cancels the gait's own sway within a cycle. Its offset from the body axis (the
line through the two parts farthest apart, WalkWorld.axis_parts) is measured too, and the turn
rate is the body axis's (least-squares slope of its yaw), so that a robot that turns keeps
walking at its offset and a controller reads its heading off the body axis at once. An input pair's speed is the mean of the displacement over a period, divided by the period.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.locomotion.steering.inputs import SteeringLaw
from sim.locomotion.steering.world import Running, WalkWorld

SETTLE_S = 2.0
"""Time (s) the CPG's amplitudes take to build up before anything is measured."""
WARM_S = 12.0
"""Time (s) a gait walks straight before its inputs are measured: a gait's first seconds are
a transient (a PER gait turns by a right angle in its first 10 s, then walks straight)."""


class ConstantInputs:
    """A controller holding each episode's inputs fixed."""

    def __init__(self, turn: np.ndarray, speed: np.ndarray) -> None:
        self.turn = np.asarray(turn, dtype=np.float64)
        self.speed = np.asarray(speed, dtype=np.float64)

    def decide(
        self, t: float, xy: np.ndarray, yaw: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.turn, self.speed, np.zeros(len(self.turn), bool)


def window_samples(period: float, segment: float) -> int:
    """Pose samples spanning one CPG period (at least one)."""
    return max(1, int(round(period / segment)))


def course(xy: np.ndarray, w: int, segment: float) -> tuple[np.ndarray, np.ndarray]:
    """(angle (P, K - w) rad unwrapped, speed (P, K - w) m/s) of the displacement over ``w``
    samples, for poses ``xy`` (P, K, 2) sampled every ``segment`` s."""
    d = xy[:, w:] - xy[:, :-w]
    ang = np.unwrap(np.arctan2(d[..., 1], d[..., 0]), axis=1)
    return ang, np.linalg.norm(d, axis=-1) / (w * segment)


def window_mean(a: np.ndarray, w: int) -> np.ndarray:
    """(P, K - w) mean of each run of ``w`` + 1 samples of ``a`` (P, K): the body axis's yaw
    over the windows ``course`` measures its displacement over."""
    return np.stack([a[:, i : i + w + 1].mean(axis=1) for i in range(a.shape[1] - w)], 1)


@dataclass(frozen=True)
class Measured:
    speed: np.ndarray
    """(P,) mean speed over a period (m/s)."""
    turn_rate: np.ndarray
    """(P,) slope of the body axis's yaw (rad/s, positive counter-clockwise seen from above):
    the robot's turning, which keeps its course offset (``course_offset``) fixed."""
    bad: np.ndarray
    """(P,) bool: self contact or diverged (its numbers are not a gait's)."""
    course_offset: np.ndarray
    """(P,) mean course minus mean body-axis yaw over each window (rad, in [-pi, pi)): where
    the robot walks relative to its body axis."""
    course_rate: np.ndarray
    """(P,) slope of the course (rad/s). It differs from ``turn_rate`` where the gait crabs:
    steering directions found on it made Quad6 walk circles with a body that hardly turned,
    and the walking direction was then no function of the body's."""


def warm_up(world: WalkWorld, law: SteeringLaw, states: np.ndarray) -> Running:
    """Episodes from ``states`` after walking WARM_S s straight at full speed."""
    n = len(states)
    return world.run(law, ConstantInputs(np.zeros(n), np.ones(n)), states, WARM_S).end


def measure(
    world: WalkWorld,
    law: SteeringLaw,
    turn: np.ndarray,
    speed: np.ndarray,
    start: Running,
    duration: float,
) -> Measured:
    """Speed and turn rate of episodes under way (``start``, see warm_up) under constant inputs
    turn, speed (P,) for ``duration`` s."""
    walk = world.run(law, ConstantInputs(turn, speed), start, duration)
    w = window_samples(1.0 / world.net.nu, world.segment)
    ang, spd = course(walk.xy, w, world.segment)
    t = walk.times[w:]
    use = t >= 0.5 * SETTLE_S + w * world.segment
    if use.sum() < 2:
        raise ValueError(f"duration {duration} s is too short to measure a turn rate")
    rate = slopes(t[use], ang[:, use])
    ty = walk.times >= 0.5 * SETTLE_S
    yaw_rate = slopes(walk.times[ty], walk.yaw[:, ty])
    bad = walk.self_contact | walk.diverged
    rel = ang - window_mean(walk.yaw, w)
    off = np.angle(np.exp(1j * rel[:, use]).mean(axis=1))
    return Measured(spd[:, use].mean(axis=1), yaw_rate, bad, off, rate)


def slopes(t: np.ndarray, a: np.ndarray) -> np.ndarray:
    """(P,) least-squares slopes of rows a (P, K) over times t (K,)."""
    tt = t - t.mean()
    return ((a - a.mean(axis=1, keepdims=True)) * tt).sum(axis=1) / (tt * tt).sum()
