"""The navigator: path replanning, the stop rule and the heading feedback law (``Navigator``).

The controller reads only the robot's pose (its centre of mass on the floor) and the floor map
(planner.floor_nav). Every REPLAN_S it plans a path on the occupancy grid from where the robot
is; at every segment it steers toward the look-ahead point on that path. Heading is the course
(sim.locomotion.steering.measure), delayed by half its window, so it is predicted forward by
the turn rate the steering map gives for the inputs of that window. The turn input is the one
whose mapped turn rate is nearest the wanted one, gain x heading error (``turn_for``); near the
target the gait is stopped (speed 0) and the robot settles.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from planner.floor_nav import FloorMap, NavError, lookahead_point, plan_path
from sim.locomotion.steering.measure import SETTLE_S, window_samples
from sim.locomotion.steering.to_targets import COURSE_S, course_heading


@dataclass(frozen=True)
class NavParams:
    """The feedback law's constants."""

    lookahead_m: float = 0.35
    gain: float = 0.6
    """Wanted turn rate per radian of heading error (1/s)."""
    replan_s: float = 2.0
    near_m: float = 0.0
    behind_deg: float = 75.0
    """Within ``near_m`` of the target with the target more than this far off the heading,
    the robot walks straight instead of turning (it would orbit the target); 0: off (on, at
    0.6 m, it reached fewer of the bench's targets: 3 of 6 against 5 of 6 for SRZ)."""
    deadband_deg: float = 0.0
    """> 0: bang-bang steering (Navigator._turn) with this dead band."""
    hold_s: float = 1.0
    predict: float = 1.0
    """Weight of the lag correction (0: the chord's direction as it is)."""
    online_offset: bool = False
    """Measure the course offset from the last period's walk instead of taking the map's."""
    heading_window_s: float = 1.0
    """The body axis's yaw is averaged over this long (s)."""
    stop_m: float = 0.06
    """The gait is stopped when its predicted resting place is this close (m), or when that
    is within 0.8 x tolerance and getting farther."""
    coast_s: float = 0.0
    """How far a stopped gait coasts, in seconds of its velocity over the last second (0: the
    stop is decided on where it is; 0.7 stopped SRS short of its targets, 1 of 10 reached
    against 5 of 6, and changed neither PER's nor SRZ's)."""
    tolerance_m: float = 0.15
    """Reached: at rest within this distance (m) of the target."""
    slow_m: float = 0.35
    """Within this distance of the target the speed input falls linearly to MIN_SPEED."""
    min_speed: float = 1.0
    """Speed input at the target (1: none; lower amplitudes can stop a gait altogether)."""
    settle_s: float = 1.5
    """Time (s) the stopped robot takes to come to rest."""
    retries: int = 2
    """Times a robot at rest farther than ``tolerance_m`` from its target walks on again."""
    max_time_s: float = 120.0
    proportional_gain: float = 0.0
    """> 0: the turn input is clip(gain x heading error, -1, 1), the law of a gait whose
    directions were searched in closed loop (steering.law, sim.locomotion.steering.closed_loop),
    instead of the map's inverse; 0: through the map."""
    heading_offset_rad: float | None = None
    """The course's offset from the heading signal (rad); None: the map's at turn 0."""
    heading_source: str = "body"
    """"body": the body axis's yaw (averaged over ``heading_window_s``) plus the offset;
    "course": the direction of the centre of mass's displacement over ``course_window_s``."""
    course_window_s: float = COURSE_S
    """(s) the closed-loop search's."""
    axis_parts: tuple[str, str] | None = None
    """The heading axis's parts (body names; steering.law.axis_parts); None: the body axis
    (WalkWorld.axis_parts)."""
    directions: bool = True
    """Walk the gait file's walking directions (steering.directions) when it has them
    (sim.locomotion.steering.direction_nav); False: its turning law."""
    controller: str | None = None
    """"predictive": choose the turn input by predicting each on the robot's own model
    (sim.locomotion.steering.predictive); "feedback": the heading feedback law above (or the
    walking directions); None: the gait file's (steering.controller; absent: "feedback")."""


@dataclass
class Navigator:
    """Steers P episodes, episode p to ``targets[p]``, on one floor map."""

    fmap: FloorMap
    targets: np.ndarray
    """(P, 2) m."""
    turns: np.ndarray
    """(M,) increasing turn inputs of the steering map at full speed."""
    rates: np.ndarray
    """(M,) their measured turn rates (rad/s)."""
    offsets: np.ndarray
    """(M,) their course offsets from the body axis (rad, unwrapped along the turns)."""
    segment: float
    period: float
    params: NavParams = field(default_factory=NavParams)
    headings: np.ndarray | None = None
    """(P,) wanted approach heading of each target (rad; NaN: any), or None."""

    def __post_init__(self) -> None:
        p = len(self.targets)
        self.w = window_samples(self.period, self.segment)
        self.hist: list[np.ndarray] = []
        self.inputs: list[np.ndarray] = []
        self.yaws: list[np.ndarray] = []
        self.held = np.zeros(p)
        self.held_at = np.full(p, -np.inf)
        self.paths: list[list[tuple[float, float]]] = [[] for _ in range(p)]
        self.planned_at = np.full(p, -np.inf)
        self.stop_at = np.full(p, np.inf)
        self.retried = np.zeros(p, int)
        self.prev_d = np.full(p, np.inf)
        self.replans = np.zeros(p, int)
        self.first_paths: list[list[tuple[float, float]]] = [[] for _ in range(p)]
        self.on_path: Callable[[int, list[tuple[float, float]]], None] | None = None

    def _turn(self, p: int, t: float, err: float) -> float:
        """The turn input for heading error ``err`` (rad): proportional through the map
        (``turn_for``), or with ``deadband_deg`` > 0 straight inside the dead band and the
        map's fastest turn of the right sense outside it, each held ``hold_s`` at least (a
        chaotic gait walks its characterised regimes, not the transitions between them)."""
        pr = self.params
        if pr.proportional_gain > 0:
            return float(np.clip(pr.proportional_gain * err, -1.0, 1.0))
        if pr.deadband_deg <= 0:
            return turn_for(self.turns, self.rates, pr.gain * err)
        if t - self.held_at[p] < pr.hold_s:
            return float(self.held[p])
        if abs(err) < math.radians(pr.deadband_deg):
            want = 0.0
        elif err > 0:
            want = float(self.turns[int(np.argmax(self.rates))])
        else:
            want = float(self.turns[int(np.argmin(self.rates))])
        if want != self.held[p]:
            self.held[p], self.held_at[p] = want, t
        return want

    def _heading(self, p: int) -> float | None:
        if self.headings is None or not np.isfinite(self.headings[p]):
            return None
        return float(self.headings[p])

    def heading(self, p: int) -> float | None:
        """Estimated course of episode p now (rad), or None while the gait builds up: the body
        axis's yaw averaged over the last ``heading_window_s`` (the gait sways it within a
        cycle), plus the straight gait's course offset, plus the turn the map gives for the
        inputs of that window in half of it (the mean lags by that much)."""
        k = len(self.hist) - 1
        if k * self.segment < SETTLE_S:
            return None
        if self.params.heading_source == "course":
            m = max(1, int(round(self.params.course_window_s / self.segment)))
            if k < m:
                return None
            course = float(course_heading(np.array(self.hist[k - m : k + 1])[:, p : p + 1], m)[0])
            if not math.isfinite(course):
                return None
            return course + (self.params.heading_offset_rad or 0.0)
        n = max(1, min(k, int(round(self.params.heading_window_s / self.segment))))
        yaw = float(np.mean([self.yaws[i][p] for i in range(k - n + 1, k + 1)]))
        past = np.array([self.inputs[i][p] for i in range(k - n, k)])
        rate = float(np.interp(past, self.turns, self.rates).mean())
        off = float(np.interp(0.0, self.turns, self.offsets))
        if self.params.heading_offset_rad is not None:
            off = self.params.heading_offset_rad
        w = self.w
        if self.params.online_offset and k >= w:
            # the offset the gait walks at now: its course over the last period (where it
            # moved) against the body's mean yaw over the same period
            d = self.hist[k][p] - self.hist[k - w][p]
            if float(np.hypot(*d)) > 0.1:
                mean_yaw = float(np.mean([self.yaws[i][p] for i in range(k - w, k + 1)]))
                off = math.atan2(d[1], d[0]) - mean_yaw
        return yaw + off + self.params.predict * rate * 0.5 * n * self.segment

    def decide(
        self, t: float, xy: np.ndarray, yaw: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        self._sense(xy, yaw)
        pr = self.params
        n = len(self.targets)
        turn = np.zeros(n)
        speed = np.ones(n)
        done = np.zeros(n, bool)
        for p in range(n):
            pos = (float(xy[p, 0]), float(xy[p, 1]))
            d = math.dist(pos, tuple(self.targets[p]))
            if self._rests(p, t, d, done):
                speed[p] = 0.0
                continue
            if self._stops(p, t, xy[p]):
                self.stop_at[p] = t
                speed[p] = 0.0
                continue
            turn[p] = self.steer(p, t, pos, self._carrot(p, t, pos), d)
            speed[p] = pr.min_speed + (1 - pr.min_speed) * min(1.0, d / pr.slow_m)
        return self._record(turn), speed, done

    def _sense(self, xy: np.ndarray, yaw: np.ndarray) -> None:
        """Keep this segment's poses (the heading and the stop rule read their history)."""
        self.yaws.append(np.array(yaw, dtype=np.float64))
        self.hist.append(np.array(xy, dtype=np.float64))

    def _rests(self, p: int, t: float, d: float, done: np.ndarray) -> bool:
        """Whether episode p, ``d`` m from its target, is stopped and stays so this segment
        (its speed 0; ``done[p]`` set once it has settled ``settle_s``); a stopped episode at
        rest too far from its target walks on again instead (``_walks_again``)."""
        if t < self.stop_at[p] or self._walks_again(p, t, d):
            return False
        done[p] = t - self.stop_at[p] >= self.params.settle_s
        return True

    def _walks_again(self, p: int, t: float, d: float) -> bool:
        """Whether episode p, stopped and at rest ``d`` m from its target, farther than the
        tolerance, walks on again (up to ``retries`` times, while time is left): a gait that
        coasts on after its stop by an amount that depends on its phase (Quad6: 0.03 to 0.34
        m) comes to rest short of or past the target."""
        pr = self.params
        if (
            t - self.stop_at[p] < pr.settle_s
            or d <= pr.tolerance_m
            or self.retried[p] >= pr.retries
            or t >= pr.max_time_s - 4 * pr.settle_s
        ):
            return False
        self.retried[p] += 1
        self.stop_at[p] = np.inf
        self.prev_d[p] = np.inf
        self.planned_at[p] = -np.inf
        return True

    def _stops(self, p: int, t: float, xy: np.ndarray) -> bool:
        """Whether to stop episode p's gait now: where it would come to rest if stopped (the
        gait coasts on as its amplitudes decay, about ``coast_s`` of its current velocity) is
        near the target, or the time is nearly up."""
        pr = self.params
        k = len(self.hist) - 1
        back = min(k, max(1, int(round(1.0 / self.segment))))
        vel = (self.hist[k][p] - self.hist[k - back][p]) / max(back * self.segment, 1e-9)
        rest = np.asarray(xy) + pr.coast_s * vel
        dr = float(np.linalg.norm(rest - self.targets[p]))
        near = dr < pr.stop_m or (dr < 0.8 * pr.tolerance_m and dr > self.prev_d[p])
        self.prev_d[p] = dr
        return near or t >= pr.max_time_s - pr.settle_s

    def _carrot(self, p: int, t: float, pos: tuple[float, float]) -> tuple[float, float]:
        """The look-ahead point on episode p's path, replanned every ``replan_s``."""
        if t - self.planned_at[p] >= self.params.replan_s or not self.paths[p]:
            try:
                self.paths[p] = plan_to(self.fmap, pos, self.targets[p], self._heading(p))
            except NavError:
                self.paths[p] = [pos, tuple(self.targets[p])]  # walk straight at it
            self.planned_at[p] = t
            self.replans[p] += 1
            if not self.first_paths[p]:
                self.first_paths[p] = list(self.paths[p])
            if self.on_path is not None:
                self.on_path(p, self.paths[p])
        return lookahead_point(self.paths[p], pos, self.params.lookahead_m)

    def steer(
        self, p: int, t: float, pos: tuple[float, float], carrot: tuple[float, float], d: float
    ) -> float:
        """Episode p's turn input toward ``carrot``, ``d`` m from its target."""
        want = math.atan2(carrot[1] - pos[1], carrot[0] - pos[0])
        have = self.heading(p)
        if have is None:
            return 0.0
        err = (want - have + math.pi) % (2 * math.pi) - math.pi
        if d < self.params.near_m and abs(err) > math.radians(self.params.behind_deg):
            # inside its turning circle a robot only orbits the target: walk on
            # straight until it can turn onto it
            err = 0.0
        return self._turn(p, t, err)

    def _record(self, turn: np.ndarray) -> np.ndarray:
        """The inputs handed to the world, kept for the heading's lag correction."""
        self.inputs.append(np.clip(turn, -1.0, 1.0))
        return self.inputs[-1]


TURN_GRID = np.linspace(-1.0, 1.0, 81)


def turn_for(turns: np.ndarray, rates: np.ndarray, want: float) -> float:
    """The turn input whose mapped rate (piecewise linear in the map) is nearest to ``want``
    rad/s, the smallest such input in magnitude: the map need not be monotonic."""
    got = np.interp(TURN_GRID, turns, rates)
    cost = np.abs(got - want) + 1e-3 * np.abs(TURN_GRID)
    return float(TURN_GRID[int(np.argmin(cost))])


APPROACH_M = 0.4
"""With a heading, the path's last leg: this long, straight, along the heading."""


def approach_point(target: np.ndarray, heading: float) -> tuple[float, float]:
    return (
        float(target[0] - APPROACH_M * math.cos(heading)),
        float(target[1] - APPROACH_M * math.sin(heading)),
    )


def plan_to(
    fmap: FloorMap, start: tuple[float, float], target: np.ndarray, heading: float | None
) -> list[tuple[float, float]]:
    """The path from ``start`` to ``target``; with ``heading`` (rad) it ends with a straight
    APPROACH_M leg along that heading."""
    goal = (float(target[0]), float(target[1]))
    if heading is None:
        return plan_path(fmap, start, goal)
    a = approach_point(target, heading)
    try:
        fmap.check_target(*a)
    except NavError as exc:
        raise NavError(f"heading: the approach leg's start is not free ({exc})") from None
    if not fmap.line_free(a, goal):
        raise NavError(f"heading: the last {APPROACH_M:g} m along the heading cross an obstacle")
    fmap.check_target(*goal)
    return plan_path(fmap, start, a) + [goal]
