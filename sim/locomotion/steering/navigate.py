"""Navigation: a steerable gait walks to a target round obstacles, in closed loop.

``navigate`` runs the navigator the gait file names (steering.controller, or
NavParams.controller): "predictive" (sim.locomotion.steering.predictive: each turn input tried
on the robot's own model from its sensed state) or "feedback" (sim.locomotion.steering.navigator:
replanning on the floor map, a heading feedback law on the turn input; for a gait file with
walking directions, steering.directions, the direction navigator,
sim.locomotion.steering.direction_nav, which does not turn but picks the gait that walks the
path's way).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from contextlib import ExitStack
from dataclasses import dataclass
from typing import Any

import numpy as np

from planner.floor_nav import FloorMap, NavError, Obstacles
from planner.floor_nav.follow import path_length
from sim.locomotion.steering.direction_nav import DirectionNavigator, read_directions
from sim.locomotion.steering.inputs import SteeringLaw
from sim.locomotion.steering.navigator import (
    APPROACH_M,
    TURN_GRID,
    Navigator,
    NavParams,
    approach_point,
    plan_to,
    turn_for,
)
from sim.locomotion.steering.predictive import PredictiveNavigator, PredictiveParams
from sim.locomotion.steering.record import CONTROLLERS, straight_speed
from sim.locomotion.steering.world import Walk, WalkWorld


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
        heading_window_s=float(law.get("window_s", params.heading_window_s)),
        axis_parts=tuple(law["axis_parts"]) if "axis_parts" in law else None,
    )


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
    walked_on: int = 0
    """Times it came to rest too far from the target and walked on again (NavParams.retries)."""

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
            "walked_on": self.walked_on,
        }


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
    on_walk: Callable[[Walk], None] | None = None,
    predictive: PredictiveParams | None = None,
) -> list[NavResult]:
    """Walk one episode per target (P, 2) from the start (perturbed by ``rng``, which also
    draws the predictive navigator's sensor noise); ``on_walk`` receives the walk (tracks,
    yaws, end times) before the results are made."""
    predictive = predictive or PredictiveParams()
    params = gait_law(params or NavParams(), steering)
    targets = np.atleast_2d(np.asarray(targets, dtype=np.float64))
    fmap = FloorMap.build(obstacles, float(steering["radius_m"]))
    if headings is not None:
        headings = np.asarray(headings, dtype=np.float64).reshape(len(targets))
    check_targets(fmap, targets, headings)
    turns, rates, offsets = full_speed_map(steering)
    robot = world.robot
    controller = params.controller or str(steering.get("controller", "feedback"))
    if controller not in CONTROLLERS:
        raise NavError(f"controller {controller!r}: not one of {list(CONTROLLERS)}")
    dirs = (
        read_directions(steering, law.modes, robot.n_joints, len(robot.edges))
        if params.directions and controller == "feedback"
        else None
    )
    if dirs is None and rates.max() - rates.min() < 0.02:
        raise NavError("steering.map: the gait cannot turn (turn rates within 0.02 rad/s)")
    args = (fmap, targets, turns, rates, offsets, world.segment, 1.0 / world.net.nu, params)
    world.use_axis(params.axis_parts if dirs is None else dirs.axis_parts)
    starts = world.start_states(len(targets), rng)
    with ExitStack() as stack:
        if controller == "predictive":
            model = stack.enter_context(world.twin(predictive.model_friction_scale))
            noise = rng if rng is not None else np.random.default_rng(0)
            nav = PredictiveNavigator(
                *args,
                headings,
                model=model,
                law=law,
                rng=noise,
                predictive=predictive,
                straight_m_s=straight_speed(steering),
            )
        elif dirs is None:
            nav = Navigator(*args, headings)
        else:
            nav = DirectionNavigator(*args, headings, directions=dirs)
        nav.on_path = on_path
        walk = world.run(
            law if dirs is None else dirs.law,
            nav,
            starts,
            params.max_time_s,
            on_frames=on_frames,
            frame_every=frame_every,
            should_stop=should_stop,
        )
    if on_walk is not None:
        on_walk(walk)
    return _results(walk, nav, targets, headings, world.segment, params.tolerance_m)


def _results(
    walk: Walk,
    nav: Navigator,
    targets: np.ndarray,
    headings: np.ndarray | None,
    segment: float,
    tolerance_m: float,
) -> list[NavResult]:
    """Each episode's NavResult from the walk and its navigator's records."""
    out = []
    for p, tgt in enumerate(targets):
        track = walk.xy[p]
        k = min(len(track) - 1, int(round(walk.end_time[p] / segment)))
        err = float(np.linalg.norm(track[k] - tgt))
        steps = np.linalg.norm(np.diff(track[: k + 1], axis=0), axis=1)
        herr = None
        if headings is not None and np.isfinite(headings[p]):
            stop = min(k, int(round(min(nav.stop_at[p], walk.end_time[p]) / segment)))
            d = track[stop] - track[max(0, stop - nav.w)]
            e = math.atan2(d[1], d[0]) - headings[p]
            herr = float(np.degrees((e + math.pi) % (2 * math.pi) - math.pi))
        out.append(
            NavResult(
                (float(tgt[0]), float(tgt[1])),
                bool(walk.finished[p] and err <= tolerance_m and not walk.diverged[p]),
                err,
                float(walk.end_time[p]),
                float(steps.sum()),
                path_length(nav.first_paths[p]) if nav.first_paths[p] else 0.0,
                int(walk.obstacle_contacts[p]),
                bool(walk.self_contact[p]),
                bool(walk.diverged[p]),
                int(nav.replans[p]),
                herr,
                int(nav.retried[p]),
            )
        )
    return out


__all__ = [
    "APPROACH_M",
    "CONTROLLERS",
    "TURN_GRID",
    "NavParams",
    "NavResult",
    "PredictiveNavigator",
    "PredictiveParams",
    "Navigator",
    "approach_point",
    "check_targets",
    "full_speed_map",
    "gait_law",
    "navigate",
    "plan_to",
    "turn_for",
]
