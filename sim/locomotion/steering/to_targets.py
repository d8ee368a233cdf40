"""Walking to targets in closed loop under a proportional heading law: the closed-loop
search's episodes (sim.locomotion.steering.closed_loop), their controller and their score."""

from __future__ import annotations

import numpy as np

from sim.locomotion.steering.measure import SETTLE_S

DIST_M = 2.0
"""Distance of the training targets (m): the issue's."""
TARGETS = 12
"""Training targets per candidate, evenly round the start (count)."""
TOLERANCE_M = 0.15
"""Reached: at rest within this distance (m)."""
STOP_M = 0.07
"""The gait is stopped this close to the target (m) ..."""
REST_S = 1.5
"""... and given this long to come to rest (s)."""
WINDOW_S = 1.0
"""The body axis's yaw is averaged over this long (s): the gait sways it within a cycle."""
COURSE_S = 2.0
"""With the course as heading: the centre of mass's displacement over this long (s) ..."""
MOVED_M = 0.02
"""... once it has moved at least this far (m); until then the robot walks straight."""


def course_heading(track: np.ndarray, n: int) -> np.ndarray:
    """(P,) direction of the displacement over the last ``n`` samples of ``track`` (K, P, 2)
    (rad), NaN where it moved less than MOVED_M or the track is shorter."""
    if len(track) <= n:
        return np.full(track.shape[1], np.nan)
    d = track[-1] - track[-1 - n]
    out = np.arctan2(d[:, 1], d[:, 0])
    return np.where(np.linalg.norm(d, axis=1) >= MOVED_M, out, np.nan)


def heading_turn(
    want: np.ndarray, mean_yaw: np.ndarray, gain: np.ndarray, offset: np.ndarray
) -> np.ndarray:
    """(P,) turn inputs for wanted directions ``want`` (rad) of robots whose mean body-axis yaw
    is ``mean_yaw`` (rad): clip(gain x error, -1, 1), the error wrapped to [-pi, pi)."""
    err = (want - (mean_yaw + offset) + np.pi) % (2 * np.pi) - np.pi
    return np.where(np.isfinite(err), np.clip(gain * err, -1.0, 1.0), 0.0)


def target_score(
    reached: np.ndarray, end_time: np.ndarray, error: np.ndarray, bad: np.ndarray, limit_s: float
) -> np.ndarray:
    """(P,) score of episodes: reached ones 1 to 1.5 (sooner higher), the others up to 0.5
    by the share of the distance DIST_M they closed (negative when they walked away), -1 for
    a self-colliding or diverged one."""
    closed = 0.5 * np.clip(1.0 - error / DIST_M, -1.0, 1.0)
    score = np.where(reached, 1.0 + 0.5 * (1.0 - end_time / limit_s), closed)
    return np.where(bad, -1.0, score)


class ToTargets:
    """WalkWorld controller: each episode walks to its target under its own HeadingLaw."""

    def __init__(
        self,
        targets: np.ndarray,
        gain: np.ndarray,
        offset: np.ndarray,
        segment: float,
        source: str = "body",
        window_s: float = WINDOW_S,
    ):
        self.targets, self.gain, self.offset, self.source = targets, gain, offset, source
        self.n = max(1, int(round(window_s / segment)))
        self.n_course = max(1, int(round(COURSE_S / segment)))
        self.yaws: list[np.ndarray] = []
        self.track: list[np.ndarray] = []
        self.stop_at = np.full(len(targets), np.inf)

    def decide(
        self, t: float, xy: np.ndarray, yaw: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        self.yaws.append(np.array(yaw, dtype=np.float64))
        self.track.append(np.array(xy, dtype=np.float64))
        d = self.targets - xy
        want = np.arctan2(d[:, 1], d[:, 0])
        if self.source == "course":
            have = course_heading(np.array(self.track), self.n_course)
        else:
            have = np.mean(self.yaws[-self.n :], axis=0)
        turn = heading_turn(want, have, self.gain, self.offset)
        if t < SETTLE_S:
            turn[:] = 0.0
        close = (np.linalg.norm(d, axis=1) < STOP_M) & ~np.isfinite(self.stop_at)
        self.stop_at[close] = t
        stopped = np.isfinite(self.stop_at)
        turn[stopped] = 0.0
        speed = np.where(stopped, 0.0, 1.0)
        return turn, speed, stopped & (t - self.stop_at >= REST_S)


def training_targets(n: int = TARGETS, dist: float = DIST_M) -> np.ndarray:
    """(n, 2) targets evenly round the start, the first 7 degrees off the x axis (m)."""
    ang = np.deg2rad(np.arange(n) * 360.0 / n + 7.0)
    return dist * np.stack([np.cos(ang), np.sin(ang)], axis=1)
