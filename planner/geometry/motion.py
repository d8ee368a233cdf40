"""The motion model of a shape transition (docs/conventions.md), written down once.

A transition moves the joints from one lattice configuration to another with one end fixed:
every joint turns the shorter way round (outer joints 0 or +-120 deg, inner 0, +-90 or 180
deg), all joints start and stop together and move linearly in joint space, so the joint that
needs longest at its hardware speed sets the duration and the others are slowed to match. A
180 deg inner turn goes up from steps 0 and 1 and down from steps 2 and 3, so the reverse
transition retraces the same path (and has the same collision cloud).
"""

from __future__ import annotations

import numpy as np

from planner.geometry.metamodule import SPEED_RAD_S, STEP_RAD, STEPS_PER_TURN


def step_delta(start: np.ndarray, end: np.ndarray, joint: int | np.ndarray) -> np.ndarray:
    """Signed number of lattice steps the joint turns going from ``start`` to ``end`` steps."""
    n = STEPS_PER_TURN[joint]
    d = (np.asarray(end) - np.asarray(start)) % n
    d = np.where(2 * d > n, d - n, d)
    half = 2 * d == n  # 180 deg: up from the lower half of the turn, down from the upper
    return np.where(half & (np.asarray(start) % n >= n // 2), -d, d)


def joint_deltas(start_steps: np.ndarray, end_steps: np.ndarray) -> np.ndarray:
    """Joint angle changes (..., 6) rad from configuration steps (..., 6) to (..., 6)."""
    joints = np.arange(6)
    return step_delta(start_steps, end_steps, joints) * STEP_RAD


def duration_s(start_steps: np.ndarray, end_steps: np.ndarray) -> np.ndarray:
    """Time (s) a transition takes at the hardware speeds (slowest joint sets the pace)."""
    return (np.abs(joint_deltas(start_steps, end_steps)) / SPEED_RAD_S).max(axis=-1)


def joint_path(start_steps: np.ndarray, end_steps: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Joint angles (..., len(s), 6) rad at normalised times ``s`` in [0, 1] along a transition."""
    a0 = np.asarray(start_steps) * STEP_RAD
    d = joint_deltas(start_steps, end_steps)
    s = np.asarray(s, dtype=np.float64)
    return a0[..., None, :] + s[:, None] * d[..., None, :]
