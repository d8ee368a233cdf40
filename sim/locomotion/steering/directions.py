"""Walking directions: a few base gaits of one CPG, each walking its own way relative to the body.

A robot whose turning costs it its speed (Quad6 walks at half speed under any turn input,
docs/locomotion.md) reaches a target sooner by not turning: it keeps its body's orientation
and walks each leg of its path with the gait whose direction is nearest (the navigator's
``DirectionNavigator``). The gaits come from the gait file's base, from gaits searched to walk
a given direction relative to the heading axis (``search_direction``), and from the robot's
reflections of these (sim.locomotion.steering.mirror). Every one is measured from several
perturbed starts (``measure_gaits``): its course relative to the heading axis, its speed and
its turn rate; the file keeps those that walk (steering.directions, docs/formats.md).

The heading axis is AXIS_PARTS' line where a robot has one (the spine of Quad6), else the body
axis (WalkWorld.axis_parts).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import cma
import numpy as np

from sim.locomotion.gait import Layout
from sim.locomotion.steering.measure import (
    ConstantInputs,
    course,
    slopes,
    window_mean,
    window_samples,
)
from sim.locomotion.steering.mirror import Base
from sim.locomotion.steering.world import Walk, WalkWorld

MEASURE_S = 24.0
"""A gait is measured over this long (s) ..."""
FROM_S = 6.0
"""... from this time on (s): the CPG's build-up and the first transient left out."""
SEARCH_S = 20.0
"""A candidate of the direction search walks this long (s) ..."""
SEARCH_STARTS = 3
"""... from this many perturbed starts, new every generation (count)."""
YAW_COST = 0.3
"""The search's score loses this much (m/s) per rad/s of body turning: a gait that turns
sweeps its direction round while the navigator holds it."""
BAD_SCORE = -0.2
"""Score (m/s) of an episode with self contact or diverged physics."""


@dataclass(frozen=True)
class GaitChoice:
    """K base gaits of one CPG layout; each episode walks the one its controller picks
    (the controller's first input is the gait's index, WalkWorld.Controller)."""

    modes: np.ndarray
    """(J,) joint modes."""
    amplitude: np.ndarray
    """(K, J) amplitudes R (rad)."""
    offset: np.ndarray
    """(K, J) offsets X (rad)."""
    psi: np.ndarray
    """(K, E) phase lags (rad)."""

    @classmethod
    def of(cls, modes: np.ndarray, bases: list[Base]) -> GaitChoice:
        return cls(
            np.asarray(modes),
            np.array([b[0] for b in bases], dtype=np.float64),
            np.array([b[1] for b in bases], dtype=np.float64),
            np.array([b[2] for b in bases], dtype=np.float64),
        )

    def cpg_parameters(
        self, choice: np.ndarray, speed: np.ndarray, rows: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(modes, R, X, psi) of P networks for gait indices ``choice`` (P,) and speed inputs
        (P,) in [0, 1] (amplitudes scaled, as SteeringLaw's); ``rows`` is not used."""
        k = np.clip(np.rint(np.asarray(choice)), 0, len(self.amplitude) - 1).astype(int)
        v = np.clip(np.asarray(speed, dtype=np.float64), 0.0, 1.0)[:, None]
        return np.tile(self.modes, (len(k), 1)), self.amplitude[k] * v, self.offset[k], self.psi[k]


@dataclass(frozen=True)
class DirectionGait:
    """One base gait and where it walks."""

    base: Base
    course_offset_rad: float
    """Direction of travel minus the heading axis's yaw (rad, in [-pi, pi))."""
    speed_m_s: float
    """Mean speed over a CPG period (m/s), as the steering map's."""
    turn_rate_rad_s: float
    """Slope of the heading axis's yaw (rad/s, counter-clockwise seen from above)."""
    spread_rad: float
    """Circular spread of the course offset over the starts and windows (rad)."""
    bad: int
    """Starts with self contact or diverged physics (count)."""
    origin: str
    """Where it came from: "file", "search <deg>", or "<mirror> of <index>"."""


def walk_gaits(
    world: WalkWorld, choice: GaitChoice, k: np.ndarray, starts: np.ndarray, duration: float
) -> Walk:
    """Episodes walking gait ``k[p]`` (P,) straight at full speed from ``starts`` (P, nstate)."""
    ctl = ConstantInputs(np.asarray(k, dtype=np.float64), np.ones(len(k)))
    return world.run(choice, ctl, starts, duration)


def relative_course(walk: Walk, w: int, segment: float, from_s: float) -> tuple[np.ndarray, ...]:
    """(course minus mean heading yaw (P, N) rad, speed (P, N) m/s) over windows of ``w``
    samples starting after ``from_s``."""
    ang, spd = course(walk.xy, w, segment)
    use = walk.times[: ang.shape[1]] >= from_s
    return (ang - window_mean(walk.yaw, w))[:, use], spd[:, use]


def measure_gaits(
    world: WalkWorld,
    modes: np.ndarray,
    bases: list[Base],
    origins: list[str],
    rng: np.random.Generator,
    starts: int = 4,
) -> list[DirectionGait]:
    """Each base gait walked MEASURE_S from ``starts`` perturbed starts, all in one batch."""
    choice = GaitChoice.of(modes, bases)
    k = np.repeat(np.arange(len(bases)), starts)
    walk = walk_gaits(world, choice, k, world.start_states(len(k), rng), MEASURE_S)
    w = window_samples(1.0 / world.net.nu, world.segment)
    rel, spd = relative_course(walk, w, world.segment, FROM_S)
    use = walk.times >= FROM_S
    rate = slopes(walk.times[use], walk.yaw[:, use])
    bad = walk.self_contact | walk.diverged
    out = []
    for i, base in enumerate(bases):
        rows = k == i
        z = np.exp(1j * rel[rows]).mean()
        out.append(
            DirectionGait(
                base,
                float(np.angle(z)),
                float(spd[rows].mean()),
                float(rate[rows].mean()),
                float(math.sqrt(max(0.0, -2.0 * math.log(max(abs(z), 1e-12))))),
                int(bad[rows].sum()),
                origins[i],
            )
        )
    return out


def body_progress(walk: Walk, direction: float, from_s: float) -> np.ndarray:
    """(P,) mean velocity (m/s) along ``direction`` (rad) relative to the heading axis, each
    step taken along the axis's yaw at its middle, less YAW_COST x |turn rate|."""
    use = walk.times >= from_s
    xy, yaw = walk.xy[:, use], walk.yaw[:, use]
    step = np.diff(xy, axis=1)
    mid = 0.5 * (yaw[:, 1:] + yaw[:, :-1]) + direction
    along = (step[..., 0] * np.cos(mid) + step[..., 1] * np.sin(mid)).sum(axis=1)
    t = walk.times[use]
    span = max(float(t[-1] - t[0]), 1e-9)
    turn = np.abs(yaw[:, -1] - yaw[:, 0]) / span
    return along / span - YAW_COST * turn


@dataclass(frozen=True)
class DirectionSearch:
    """How ``search_direction`` runs."""

    seed: int = 0
    popsize: int = 16
    """Candidates per generation (count)."""
    generations: int = 40
    sigma: float = 0.12
    """CMA-ES's initial step in the gait's unit coordinates (u, gait.Layout)."""


def search_direction(
    world: WalkWorld,
    modes: np.ndarray,
    start: Base,
    direction: float,
    opts: DirectionSearch = DirectionSearch(),
    progress: Callable[[int, float, float], None] | None = None,
) -> tuple[Base, dict[str, Any]]:
    """A base gait, searched from ``start``, that walks ``direction`` (rad) relative to the
    heading axis as fast as it can (``body_progress``), and the search's record."""
    layout = Layout(world.robot.n_joints, len(world.robot.edges))
    x0 = layout.encode(*start)[0]
    rng = np.random.default_rng(np.random.SeedSequence([int(opts.seed), 4242]))
    es = cma.CMAEvolutionStrategy(
        x0,
        opts.sigma,
        {"popsize": opts.popsize, "seed": int(rng.integers(1, 2**31 - 1)), "verbose": -9},
    )
    history = []
    for g in range(opts.generations):
        xs = np.array(es.ask())
        score = _scores(world, modes, layout, xs, direction, rng)
        es.tell(list(xs), list(-score))
        history.append([float(score.max()), float(score.mean())])
        if progress is not None:
            progress(g + 1, float(score.max()), float(score.mean()))
    amp, off, psi = layout.decode(np.asarray(es.result.xfavorite)[None])
    info = {
        "objective": "mean velocity along the direction relative to the heading axis, "
        f"{SEARCH_S:g} s from {SEARCH_STARTS} starts, from {FROM_S:g} s, less "
        f"{YAW_COST:g} x |turn rate|; {BAD_SCORE:g} with self contact",
        "direction_rad": direction,
        "optimizer": "cmaes",
        "popsize": opts.popsize,
        "generations": opts.generations,
        "sigma": opts.sigma,
        "seed": opts.seed,
        "history": history,
    }
    return (amp[0], off[0], psi[0]), info


def _scores(
    world: WalkWorld,
    modes: np.ndarray,
    layout: Layout,
    xs: np.ndarray,
    direction: float,
    rng: np.random.Generator,
) -> np.ndarray:
    """(C,) mean scores of candidates ``xs`` (C, D), every one from the same starts."""
    amp, off, psi = layout.decode(xs)
    choice = GaitChoice(np.asarray(modes), amp, off, psi)
    k = np.repeat(np.arange(len(xs)), SEARCH_STARTS)
    starts = np.tile(world.start_states(SEARCH_STARTS, rng), (len(xs), 1))
    walk = walk_gaits(world, choice, k, starts, SEARCH_S)
    score = body_progress(walk, direction, FROM_S)
    score = np.where(walk.self_contact | walk.diverged, BAD_SCORE, score)
    return score.reshape(len(xs), SEARCH_STARTS).mean(axis=1)
