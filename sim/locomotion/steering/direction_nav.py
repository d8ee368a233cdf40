"""The direction navigator: a robot that walks its path without turning, gait by gait.

It replans and stops as the navigator does (sim.locomotion.steering.navigator); at every
segment it reads the heading axis's yaw (averaged over ``DirectionParams.window_periods``
CPG periods: the gait sways it within one) and walks the gait of the file's walking directions
(steering.directions) whose course, that yaw plus the gait's offset, makes the most speed
toward the look-ahead point: speed x cos(angle off). A change of gait is a transient of the
CPG, so the gait walked is kept ``hold_periods`` at least, and changed only for one that makes
``margin`` x the fastest gait's speed more. For Quad6 that transient turns the body by 90 to
150 degrees (docs/locomotion.md, "Walking directions"): this navigator reached none of its
targets, and no shipped gait file has walking directions.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sim.locomotion.gait import Layout
from sim.locomotion.steering.directions import GaitChoice
from sim.locomotion.steering.navigator import Navigator


@dataclass(frozen=True)
class DirectionParams:
    """The direction navigator's constants."""

    window_periods: float = 1.0
    """The heading axis's yaw is averaged over this many CPG periods (a gait sways the body
    by tens of degrees within one: Quad6 by +-50 deg in its 3.8 s)."""
    hold_periods: float = 1.0
    """A gait is walked this many CPG periods at least before another is chosen."""
    margin: float = 0.1
    """Another gait is chosen only for this share of the fastest gait's speed more progress."""


@dataclass(frozen=True)
class Directions:
    """The walking directions of a gait file, read for the navigator."""

    law: GaitChoice
    offsets: np.ndarray
    """(K,) course offset of each gait from the heading axis (rad)."""
    speeds: np.ndarray
    """(K,) their speeds (m/s)."""
    axis_parts: tuple[str, str]
    """The heading axis: the line from the first part to the second (body names)."""


def read_directions(
    steering: dict[str, Any], modes: np.ndarray, n_joints: int, n_edges: int
) -> Directions | None:
    """The walking directions of a (checked) steering object, or None if it has none."""
    dirs = steering.get("directions")
    if not dirs:
        return None
    layout = Layout(n_joints, n_edges)
    gaits = dirs["gaits"]
    amp, off, psi = layout.decode(np.array([g["u"] for g in gaits], dtype=np.float64))
    return Directions(
        GaitChoice(np.asarray(modes), amp, off, psi),
        np.array([float(g["course_offset_rad"]) for g in gaits]),
        np.array([float(g["speed_m_s"]) for g in gaits]),
        (str(dirs["axis_parts"][0]), str(dirs["axis_parts"][1])),
    )


@dataclass
class DirectionNavigator(Navigator):
    """Steers P episodes by the choice of gait; its first input is the gait's index."""

    directions: Directions | None = None
    choice_params: DirectionParams = field(default_factory=DirectionParams)

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.directions is None:
            raise ValueError("DirectionNavigator: needs the gait file's walking directions")
        p = len(self.targets)
        self.choice = np.full(p, -1)
        self.chosen_at = np.full(p, -np.inf)
        self.switches = np.zeros(p, int)

    def steer(
        self, p: int, t: float, pos: tuple[float, float], carrot: tuple[float, float], d: float
    ) -> float:
        dirs = self.directions
        assert dirs is not None
        want = math.atan2(carrot[1] - pos[1], carrot[0] - pos[0])
        k = len(self.yaws) - 1
        pr = self.choice_params
        n = max(1, min(k + 1, int(round(pr.window_periods * self.period / self.segment))))
        yaw = float(np.mean([self.yaws[i][p] for i in range(k - n + 1, k + 1)]))
        gain = dirs.speeds * np.cos(want - (yaw + dirs.offsets))
        best = int(np.argmax(gain))
        cur = int(self.choice[p])
        if cur < 0 or (
            best != cur
            and t - self.chosen_at[p] >= pr.hold_periods * self.period
            and gain[best] > gain[cur] + pr.margin * float(dirs.speeds.max())
        ):
            if cur >= 0:
                self.switches[p] += 1
            self.choice[p], self.chosen_at[p] = best, t
        return float(self.choice[p])

    def _record(self, turn: np.ndarray) -> np.ndarray:
        # gait indices, not turn inputs: stopped episodes keep the gait they walked
        out = np.where(self.choice >= 0, self.choice, 0).astype(np.float64)
        self.inputs.append(out)
        return out
