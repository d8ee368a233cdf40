"""Navigation: a steerable gait walks to a target round obstacles, in closed loop.

The controller reads only the robot's pose (its centre of mass on the floor) and the floor map
(planner.floor_nav). Every REPLAN_S it plans a path on the occupancy grid from where the robot
is; at every segment it steers toward the look-ahead point on that path. Heading is the course
(sim.locomotion.steering.measure), delayed by half its window, so it is predicted forward by
the turn rate the steering map gives for the inputs of that window. The turn input is the one
whose mapped turn rate is nearest the wanted one, gain x heading error (``turn_for``); near the
target the gait is stopped (speed 0) and the robot settles.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planner.floor_nav import FloorMap, NavError, Obstacles, lookahead_point, plan_path
from planner.floor_nav.follow import path_length
from sim.locomotion.steering.closed_loop import COURSE_S, course_heading
from sim.locomotion.steering.inputs import SteeringLaw
from sim.locomotion.steering.measure import SETTLE_S, window_samples
from sim.locomotion.steering.world import WalkWorld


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
        self.yaws.append(np.array(yaw, dtype=np.float64))
        pr = self.params
        n = len(self.targets)
        self.hist.append(np.array(xy, dtype=np.float64))
        turn = np.zeros(n)
        speed = np.ones(n)
        done = np.zeros(n, bool)
        for p in range(n):
            pos = (float(xy[p, 0]), float(xy[p, 1]))
            d = math.dist(pos, tuple(self.targets[p]))
            if t >= self.stop_at[p]:
                speed[p] = 0.0
                done[p] = t - self.stop_at[p] >= pr.settle_s
                continue
            # where it would come to rest if stopped now: the gait coasts on as its
            # amplitudes decay, about ``coast_s`` of its current velocity
            k = len(self.hist) - 1
            back = min(k, max(1, int(round(1.0 / self.segment))))
            vel = (self.hist[k][p] - self.hist[k - back][p]) / max(back * self.segment, 1e-9)
            rest = np.asarray(xy[p]) + pr.coast_s * vel
            dr = float(np.linalg.norm(rest - self.targets[p]))
            near = dr < pr.stop_m or (dr < 0.8 * pr.tolerance_m and dr > self.prev_d[p])
            self.prev_d[p] = dr
            if near or t >= pr.max_time_s - pr.settle_s:
                self.stop_at[p] = t
                speed[p] = 0.0
                continue
            if t - self.planned_at[p] >= pr.replan_s or not self.paths[p]:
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
            carrot = lookahead_point(self.paths[p], pos, pr.lookahead_m)
            want = math.atan2(carrot[1] - pos[1], carrot[0] - pos[0])
            have = self.heading(p)
            if have is not None:
                err = (want - have + math.pi) % (2 * math.pi) - math.pi
                if d < pr.near_m and abs(err) > math.radians(pr.behind_deg):
                    # inside its turning circle a robot only orbits the target: walk on
                    # straight until it can turn onto it
                    err = 0.0
                turn[p] = self._turn(p, t, err)
            speed[p] = pr.min_speed + (1 - pr.min_speed) * min(1.0, d / pr.slow_m)
        self.inputs.append(np.clip(turn, -1.0, 1.0))
        return self.inputs[-1], speed, done


TURN_GRID = np.linspace(-1.0, 1.0, 81)


def gait_law(params: NavParams, steering: dict[str, Any]) -> NavParams:
    """``params`` with the gait's own heading law (``steering.law``) when it has one and the
    caller set no gain: the law its directions were searched for, without the map's lag
    correction (the search had none)."""
    law = steering.get("law")
    if law is None or params.proportional_gain > 0:
        return params
    return dataclasses.replace(
        params,
        proportional_gain=float(law["gain"]),
        heading_offset_rad=float(law["heading_offset_rad"]),
        heading_source=str(law.get("source", "body")),
        predict=0.0,
    )


def turn_for(turns: np.ndarray, rates: np.ndarray, want: float) -> float:
    """The turn input whose mapped rate (piecewise linear in the map) is nearest to ``want``
    rad/s, the smallest such input in magnitude: the map need not be monotonic."""
    got = np.interp(TURN_GRID, turns, rates)
    cost = np.abs(got - want) + 1e-3 * np.abs(TURN_GRID)
    return float(TURN_GRID[int(np.argmin(cost))])


def full_speed_map(steering: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(turns, rates, course offsets unwrapped) of a steering object's full-speed entries."""
    rows = sorted(
        (float(e["turn"]), float(e["turn_rate_rad_s"]), float(e["course_offset_rad"]))
        for e in steering["map"]
        if float(e["speed"]) == 1.0
    )
    if len(rows) < 2:
        raise NavError("steering.map: needs at least two entries at speed 1")
    t = np.array([r[0] for r in rows])
    if np.any(np.diff(t) <= 0):
        raise NavError("steering.map: two full-speed entries have the same turn")
    return t, np.array([r[1] for r in rows]), np.unwrap([r[2] for r in rows])


@dataclass(frozen=True)
class NavResult:
    """One episode's navigation (the `roombots navigate` line)."""

    target: tuple[float, float]
    reached: bool
    final_error_m: float
    time_s: float
    path_length_m: float
    """Length of the centre of mass's track (m)."""
    planned_length_m: float
    """Length of the first planned path (m)."""
    collisions: int
    self_contact: bool
    diverged: bool
    replans: int
    final_heading_error_deg: float | None = None
    """With a wanted heading: the course over the last CPG period before the stop, minus it."""

    def as_json(self) -> dict[str, Any]:
        return {
            "target": list(self.target),
            "reached": self.reached,
            "final_error_m": self.final_error_m,
            "time_s": self.time_s,
            "path_length_m": self.path_length_m,
            "planned_length_m": self.planned_length_m,
            "collisions": self.collisions,
            "self_contact": self.self_contact,
            "diverged": self.diverged,
            "replans": self.replans,
            "final_heading_error_deg": self.final_heading_error_deg,
        }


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


def check_targets(fmap: FloorMap, targets: np.ndarray, headings: np.ndarray | None = None) -> None:
    """NavError for the first target the robot cannot reach a path to (from the origin)."""
    for k, t in enumerate(targets):
        h = None if headings is None or not np.isfinite(headings[k]) else float(headings[k])
        plan_to(fmap, (0.0, 0.0), t, h)


def navigate(
    world: WalkWorld,
    law: SteeringLaw,
    steering: dict[str, Any],
    obstacles: Obstacles,
    targets: np.ndarray,
    rng: np.random.Generator | None,
    params: NavParams | None = None,
    headings: np.ndarray | None = None,
    on_frames: Callable[[np.ndarray, np.ndarray], None] | None = None,
    on_path: Callable[[int, list[tuple[float, float]]], None] | None = None,
    should_stop: Callable[[], bool] | None = None,
    frame_every: int = 6,
) -> list[NavResult]:
    """Walk one episode per target (P, 2) from the start (perturbed by ``rng``)."""
    params = gait_law(params or NavParams(), steering)
    targets = np.atleast_2d(np.asarray(targets, dtype=np.float64))
    fmap = FloorMap.build(obstacles, float(steering["radius_m"]))
    if headings is not None:
        headings = np.asarray(headings, dtype=np.float64).reshape(len(targets))
    check_targets(fmap, targets, headings)
    turns, rates, offsets = full_speed_map(steering)
    if rates.max() - rates.min() < 0.02:
        raise NavError("steering.map: the gait cannot turn (turn rates within 0.02 rad/s)")
    nav = Navigator(
        fmap,
        targets,
        turns,
        rates,
        offsets,
        world.segment,
        1.0 / world.net.nu,
        params,
        headings,
    )
    nav.on_path = on_path
    walk = world.run(
        law,
        nav,
        world.start_states(len(targets), rng),
        params.max_time_s,
        on_frames=on_frames,
        frame_every=frame_every,
        should_stop=should_stop,
    )
    out = []
    for p, tgt in enumerate(targets):
        track = walk.xy[p]
        k = min(len(track) - 1, int(round(walk.end_time[p] / world.segment)))
        err = float(np.linalg.norm(track[k] - tgt))
        steps = np.linalg.norm(np.diff(track[: k + 1], axis=0), axis=1)
        herr = None
        if headings is not None and np.isfinite(headings[p]):
            stop = min(k, int(round(min(nav.stop_at[p], walk.end_time[p]) / world.segment)))
            d = track[stop] - track[max(0, stop - nav.w)]
            e = math.atan2(d[1], d[0]) - headings[p]
            herr = float(np.degrees((e + math.pi) % (2 * math.pi) - math.pi))
        out.append(
            NavResult(
                (float(tgt[0]), float(tgt[1])),
                bool(walk.finished[p] and err <= params.tolerance_m and not walk.diverged[p]),
                err,
                float(walk.end_time[p]),
                float(steps.sum()),
                path_length(nav.first_paths[p]) if nav.first_paths[p] else 0.0,
                int(walk.obstacle_contacts[p]),
                bool(walk.self_contact[p]),
                bool(walk.diverged[p]),
                int(nav.replans[p]),
                herr,
            )
        )
    return out
