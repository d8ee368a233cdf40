"""The predictive navigator: it tries steering inputs on its own model and walks the best.

Every ``replan_s`` it reads the robot's state (joint angles and velocities from its encoders,
the base's pose and velocity from odometry and an IMU, its CPG's phases and amplitudes) with
noise on the joint angles, and on a model of itself (WalkWorld.twin: the same robot, obstacles
and physics) predicts ``horizon_s`` of each candidate: every turn input of ``turns`` held, each
held ``then_s`` and then straight, the plan under way, and a stop. A candidate's cost is the
distance to the target along the free floor (planner.floor_nav.distance) from where it stands
when a walk at the straight gait's speed would have covered the distance to go, plus
``heading_cost_m`` for a course pointing away from the way on and ``contact_cost_m`` per
predicted touch of an obstacle; the plan under way is kept unless another is ``keep_m``
cheaper. The robot stops when the stop's predicted resting place is within ``stop_m``.

Why: a CPG gait's response to a change of input is a transient of seconds in which the body
turns by tens of degrees (Quad6: 90 to 150 degrees, docs/locomotion.md), which a feedback law
on the steering map's steady turn rates mispredicts; a prediction from the state itself sees
the transient. Replanning from the sensed state every half second keeps the chaos of the gait
(which amplifies the noise) from mattering beyond one horizon. Sampling-based model-predictive
control, as MuJoCo MPC's predictive sampling, over the paper's own CPG inputs.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from planner.floor_nav.distance import DistanceField, distance_field
from sim.locomotion.steering.navigator import APPROACH_M, Navigator, approach_point
from sim.locomotion.steering.world import CPGLaw, Running, WalkWorld


@dataclass(frozen=True)
class PredictiveParams:
    """The predictive navigator's constants."""

    horizon_s: float = 4.0
    """How far each candidate is predicted (s): about one CPG period of Quad6 (3.8 s) and
    the length of a change of input's transient; 6 and 8 s reached fewer in time."""
    replan_s: float = 0.5
    """A new choice this often (s, rounded to whole segments)."""
    turns: tuple[float, ...] = (-1.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 0.75, 1.0)
    """The candidate turn inputs (each at speed 1)."""
    then_s: float = 1.0
    """> 0: also each candidate held this long (s) and then the straight input (turn 0) for
    the rest of the horizon: a turn onto the target and the fastest walk to it."""
    heading_cost_m: float = 0.3
    """Cost (m) of a predicted end course pointing away from the way to the target, times
    (1 - cos angle) / 2: the course is the centre of mass's displacement over the last CPG
    period of the prediction, the way the field's steepest descent."""
    eval_speed_m_s: float | None = None
    """None: the gait's straight speed (m/s, NavParams.straight_m_s); > 0: this; 0: at the
    horizon's end. A candidate is ranked where its prediction stands when a walk at this speed would
    have covered the distance to go (at the horizon at most), not at the horizon's end: near the
    target every candidate of a long horizon walks past it."""
    keep_m: float = 0.02
    """The plan under way is kept unless another candidate's cost is this much lower (m)."""
    stop_m: float = 0.1
    """Stop when the stop's predicted resting place is this close to the target (m)."""
    rest_s: float = 2.5
    """The stop's resting place: its predicted centre of mass this long after the stop (s)."""
    sense_noise_rad: float = 1e-3
    """Standard deviation of the noise on the sensed joint angles (rad)."""
    model_friction_scale: float = 1.0
    """The model's friction as a share of the world's: 1 for the robot's best model of
    itself; other values measure how a wrong model walks (bench_navigate --model-friction)."""
    contact_cost_m: float = 0.5
    """Cost of one predicted touch of an obstacle, in metres of distance."""


class _Held:
    """The inputs of predictions: ``turn`` until ``then_s``, ``then`` after; ``speed``."""

    def __init__(
        self, turn: np.ndarray, speed: np.ndarray, then: np.ndarray, then_s: np.ndarray
    ) -> None:
        self.turn, self.speed, self.then, self.then_s = turn, speed, then, then_s

    def decide(
        self, t: float, xy: np.ndarray, yaw: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        turn = np.where(t < self.then_s - 1e-9, self.turn, self.then)
        return turn, self.speed, np.zeros(len(self.turn), bool)


@dataclass
class PredictiveNavigator(Navigator):
    """Steers P episodes by prediction on ``model``, under ``law``; noise drawn from ``rng``."""

    model: WalkWorld | None = None
    law: CPGLaw | None = None
    rng: np.random.Generator = field(default_factory=lambda: np.random.default_rng(0))
    predictive: PredictiveParams = field(default_factory=PredictiveParams)
    straight_m_s: float = 0.0
    """The gait's straight speed (m/s; PredictiveParams.eval_speed_m_s None takes it)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.model is None or self.law is None:
            raise ValueError("PredictiveNavigator: needs a model and a law")
        self.every = max(1, int(round(self.predictive.replan_s / self.segment)))
        ev = self.predictive.eval_speed_m_s
        self.eval_speed = self.straight_m_s if ev is None else ev
        self.plan = np.zeros((len(self.targets), 3))
        """Each episode's inputs under way: (turn, turn after the switch, switch time s)."""
        self.plan[:, 2] = np.inf
        self.wants_stop = np.zeros(len(self.targets), bool)
        self.running: Running | None = None
        self.fields: list[list[DistanceField]] = []
        self.leg = np.zeros(len(self.targets), int)
        """Which of an episode's fields it walks by: 0 the approach point's (with a heading),
        then the target's."""
        for p, tgt in enumerate(self.targets):
            goal = (float(tgt[0]), float(tgt[1]))
            h = self._heading(p)
            legs = [] if h is None else [distance_field(self.fmap, approach_point(tgt, h))]
            self.fields.append([*legs, distance_field(self.fmap, goal)])
        self.predictions = 0
        """Candidate episodes predicted (one candidate of one episode at one choice)."""

    def observe(self, running: Running, alive: np.ndarray) -> None:
        self.running = running

    def decide(
        self, t: float, xy: np.ndarray, yaw: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        self._sense(xy, yaw)
        pr = self.params
        n = len(self.targets)
        turn, speed, done = np.zeros(n), np.ones(n), np.zeros(n, bool)
        walking = []
        for p in range(n):
            pos = (float(xy[p, 0]), float(xy[p, 1]))
            if self._rests(p, t, math.dist(pos, tuple(self.targets[p])), done):
                speed[p] = 0.0
                continue
            self._carrot(p, t, pos)  # the planned path, for display and the figures
            self._next_leg(p, pos)
            walking.append(p)
        if walking and (len(self.hist) - 1) % self.every == 0:
            self._choose(np.array(walking), t)
        for p in walking:
            if self.wants_stop[p] or t >= pr.max_time_s - pr.settle_s:
                self.stop_at[p] = t
                speed[p] = 0.0
            else:
                turn[p] = self.plan[p, 0] if t < self.plan[p, 2] - 1e-9 else self.plan[p, 1]
        return self._record(turn), speed, done

    def _walks_again(self, p: int, t: float, d: float) -> bool:
        again = super()._walks_again(p, t, d)
        if again:
            self.wants_stop[p] = False
        return again

    def _next_leg(self, p: int, pos: tuple[float, float]) -> None:
        """With a heading, episode p walks to the target's field once it is on the approach
        leg: near the approach point, or nearer the target than the leg is long."""
        if self.leg[p] + 1 >= len(self.fields[p]):
            return
        a = self.fields[p][0].goal
        if (
            math.dist(pos, a) < 0.5 * APPROACH_M
            or self.fields[p][-1].at(np.array([pos]))[0] <= APPROACH_M
        ):
            self.leg[p] += 1

    def _candidates(self, rows: np.ndarray, t: float) -> tuple[np.ndarray, ...]:
        """(first, then, switch) inputs of each row's candidates, each (R, C): turn ``first``
        until ``switch`` s from now, ``then`` after. The turns held, the turns held
        ``then_s`` and then straight, and the plan under way (its switch where it was)."""
        pp = self.predictive
        turns = np.array(pp.turns, dtype=np.float64)
        first, then, switch = turns, turns, np.full(len(turns), np.inf)
        if pp.then_s > 0:
            first = np.r_[turns, turns]
            then = np.r_[turns, np.zeros(len(turns))]
            switch = np.r_[switch, np.full(len(turns), pp.then_s)]
        r = len(rows)
        first = np.c_[np.tile(first, (r, 1)), self.plan[rows, 0]]
        then = np.c_[np.tile(then, (r, 1)), self.plan[rows, 1]]
        switch = np.c_[np.tile(switch, (r, 1)), self.plan[rows, 2] - t]
        return first, then, switch

    def _choose(self, rows: np.ndarray, t: float) -> None:
        """Predict every candidate of episodes ``rows`` and the stop, and keep each one's best
        (the plan under way unless another is ``keep_m`` better)."""
        assert self.running is not None and self.model is not None and self.law is not None
        pp = self.predictive
        first, then, switch = self._candidates(rows, t)
        c = first.shape[1]
        k = c + 1  # the candidates, then the stop
        start = self.running.take(np.repeat(rows, k))
        states = start.states.copy()
        hinge = 1 + self.model.hinge_qpos
        states[:, hinge] += self.rng.normal(0.0, pp.sense_noise_rad, (len(states), len(hinge)))
        pad = np.zeros((len(rows), 1))
        held = _Held(
            np.c_[first, pad].ravel(),
            np.c_[np.ones_like(first), pad].ravel(),
            np.c_[then, pad].ravel(),
            np.c_[switch, pad + np.inf].ravel(),
        )
        walk = self.model.run(
            self.law, held, Running(states, start.cpg, start.current), pp.horizon_s
        )
        self.predictions += len(states)
        s = walk.xy.shape[1]
        tracks = walk.xy.reshape(len(rows), k, s, 2)
        rest = tracks[:, -1, min(s - 1, int(round(pp.rest_s / self.model.segment)))]
        touches = walk.obstacle_contacts.reshape(len(rows), k)[:, :-1]
        for a, p in enumerate(rows):
            last = self.leg[p] == len(self.fields[p]) - 1
            if last and math.dist(tuple(rest[a]), tuple(self.targets[p])) < pp.stop_m:
                self.wants_stop[p] = True
                continue
            fld = self.fields[p][self.leg[p]]
            m = s - 1
            if self.eval_speed > 0:
                togo = float(fld.at(self.hist[-1][p][None])[0])
                m = int(np.clip(np.ceil(togo / self.eval_speed / self.model.segment), 1, s - 1))
            end = tracks[a, :-1, m]
            cost = fld.at(end) + pp.contact_cost_m * touches[a]
            if pp.heading_cost_m > 0:
                course = end - tracks[a, :-1, max(0, m - self.w)]
                cost = cost + pp.heading_cost_m * _misalignment(fld, end, course)
            cost[-1] -= pp.keep_m
            best = int(np.argmin(cost))
            self.plan[p] = (first[a, best], then[a, best], t + switch[a, best])


def _misalignment(fld: DistanceField, at: np.ndarray, course: np.ndarray) -> np.ndarray:
    """(N,) (1 - cos angle) / 2 between each course (N, 2) and the field's steepest descent at
    ``at`` (N, 2) m (central differences at 5 cm); 0 where either is nil."""
    h = 0.05
    gx = fld.at(at + [h, 0.0]) - fld.at(at - [h, 0.0])
    gy = fld.at(at + [0.0, h]) - fld.at(at - [0.0, h])
    down = -np.stack([gx, gy], axis=1)
    norm = np.linalg.norm(down, axis=1) * np.linalg.norm(course, axis=1)
    cos = np.where(norm > 1e-12, (down * course).sum(axis=1) / np.maximum(norm, 1e-12), 1.0)
    return 0.5 * (1.0 - cos)
