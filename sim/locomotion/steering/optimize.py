"""A steerable gait for a robot: a base gait, steering directions, the measured steering map.

1. Base gait: the paper's two-layer PSO (sim.locomotion.optimize.run_gait), oscillation
   setting, on long episodes (BASE_EPISODE: 24 s, speed measured from 6 s) so that a gait
   whose speed is only a transient of its first seconds scores low: navigation needs a gait
   that keeps walking.
2. Steering directions (offset bias and amplitude asymmetry per joint,
   sim.locomotion.steering.inputs) by CMA-ES on the steering objective: the turn rate a
   command of turn = +1 and turn = -1 reaches away from the straight gait's, the smaller of
   the two (so both ways must work), scaled down where the turning gait loses more than
   KEEP_SPEED of the straight speed; a self-colliding turn scores -1.
3. The steering map: every input pair of MAP_TURNS x MAP_SPEEDS measured from MAP_STARTS
   perturbed starts (speed and turn rate, sim.locomotion.steering.measure), and its linear
   fit at full speed (turn rate = rate_at_zero + rate_per_turn x turn), which the navigation
   controller inverts.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import cma
import numpy as np

from sim.locomotion.evaluate import EpisodeSpec
from sim.locomotion.gait import Layout, gait_from_json
from sim.locomotion.optimize import GaitRecord, run_gait
from sim.locomotion.robots import Robot, get_robot
from sim.locomotion.steering.inputs import SteeringLaw
from sim.locomotion.steering.measure import Measured, measure, warm_up
from sim.locomotion.steering.record import STEERING_VERSION
from sim.locomotion.steering.world import Running, WalkWorld
from sim.model_builder import PhysicsParams

BASE_EPISODE = EpisodeSpec(duration=24.0, settle=6.0)
MEASURE_S = 12.0
"""Length of each steering measurement (s), after the warm-up (measure.WARM_S)."""
POOL = 8
"""Warmed-up episodes the measurements start from (the same for every candidate, so that
candidates are compared from the same states)."""
BIAS_MAX = 0.8
"""Largest offset bias at turn = +-1 (rad)."""
ASYM_MAX = 0.5
"""Largest relative amplitude change at turn = +-1."""
KEEP_SPEED = 0.6
"""A turning gait slower than this fraction of the straight one is penalised in proportion."""
MAP_TURNS = (-1.0, -0.5, 0.0, 0.5, 1.0)
MAP_SPEEDS = (0.5, 1.0)
MAP_STARTS = 3


def steering_rng(seed: int) -> np.random.Generator:
    """The starts of the steering search and map (independent of the base search's)."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), 31337]))


def steering_score(
    rate_pos: np.ndarray,
    rate_neg: np.ndarray,
    speed_pos: np.ndarray,
    speed_neg: np.ndarray,
    bad: np.ndarray,
    rate0: float,
    speed0: float,
) -> np.ndarray:
    """(C,) scores of C candidates from their mean turn rates and speeds at turn = +1 / -1."""
    authority = np.minimum(rate_pos - rate0, rate0 - rate_neg)
    keep = np.minimum(1.0, np.minimum(speed_pos, speed_neg) / max(KEEP_SPEED * speed0, 1e-9))
    return np.where(bad, -1.0, authority * keep)


def optimise_directions(
    world: WalkWorld,
    law: SteeringLaw,
    rng: np.random.Generator,
    popsize: int = 10,
    generations: int = 8,
    starts: int = 2,
    progress: Callable[[int, float], None] | None = None,
) -> tuple[SteeringLaw, dict[str, Any]]:
    """The steering directions of ``law``'s base gait that maximise steering_score."""
    j = world.robot.n_joints
    pool = warm_up(world, law, world.start_states(POOL, rng))
    base = measure(world, law, np.zeros(POOL), np.ones(POOL), pool, MEASURE_S)
    rate0, speed0 = float(base.turn_rate.mean()), float(base.speed.mean())
    scale = np.concatenate([np.full(j, BIAS_MAX), np.full(j, ASYM_MAX)])
    es = cma.CMAEvolutionStrategy(
        np.zeros(2 * j),
        0.4,
        {
            "bounds": [-1.0, 1.0],
            "popsize": popsize,
            "seed": int(rng.integers(1, 2**31 - 1)),
            "verbose": -9,
        },
    )
    best = (-np.inf, np.zeros(2 * j))
    history = []
    for g in range(generations):
        xs = np.array(es.ask())
        turn = np.tile(np.repeat([1.0, -1.0], starts), len(xs))
        st = pool.take(np.tile(np.arange(starts), 2 * len(xs)) % POOL)
        scores = np.empty(len(xs))
        per = 2 * starts
        m = _measure_many(world, law, xs * scale, turn, st, j)
        for c in range(len(xs)):
            sl = slice(c * per, (c + 1) * per)
            pos, neg = sl.start + np.arange(starts), sl.start + starts + np.arange(starts)
            scores[c] = steering_score(
                np.array([m.turn_rate[pos].mean()]),
                np.array([m.turn_rate[neg].mean()]),
                np.array([m.speed[pos].mean()]),
                np.array([m.speed[neg].mean()]),
                np.array([m.bad[sl].any()]),
                rate0,
                speed0,
            )[0]
        es.tell(list(xs), list(-scores))
        k = int(np.argmax(scores))
        if scores[k] > best[0]:
            best = (float(scores[k]), xs[k].copy())
        history.append(float(best[0]))
        if progress is not None:
            progress(g + 1, best[0])
    d = best[1] * scale
    info = {
        "objective": "min(rate(+1) - rate(0), rate(0) - rate(-1)) x min(1, speed / (0.6 x speed(0)))",
        "optimizer": "cmaes",
        "popsize": popsize,
        "generations": generations,
        "starts": starts,
        "episode_s": MEASURE_S,
        "score_rad_s": best[0],
        "history_rad_s": history,
    }
    return law.with_directions(d[:j], d[j:]), info


def _measure_many(
    world: WalkWorld,
    law: SteeringLaw,
    dirs: np.ndarray,
    turn: np.ndarray,
    states: Running,
    j: int,
) -> Measured:
    """Measure candidates (C, 2J) of directions, each over len(turn) / C episodes, one batch."""
    per = len(turn) // len(dirs)
    batch = law.with_directions(
        np.repeat(dirs[:, :j], per, axis=0), np.repeat(dirs[:, j:], per, axis=0)
    )
    return measure(world, batch, turn, np.ones(len(turn)), states, MEASURE_S)


def steering_map(world: WalkWorld, law: SteeringLaw, rng: np.random.Generator) -> dict[str, Any]:
    """Every input pair's measured speed and turn rate, and the full-speed linear fit, from
    MAP_STARTS warmed-up episodes of their own (not the search's)."""
    pairs = [(s, v) for v in MAP_SPEEDS for s in MAP_TURNS]
    turn = np.repeat([p[0] for p in pairs], MAP_STARTS)
    speed = np.repeat([p[1] for p in pairs], MAP_STARTS)
    pool = warm_up(world, law, world.start_states(MAP_STARTS, rng))
    start = pool.take(np.tile(np.arange(MAP_STARTS), len(pairs)))
    m = measure(world, law, turn, speed, start, MEASURE_S)
    entries = []
    for k, (s, v) in enumerate(pairs):
        sl = slice(k * MAP_STARTS, (k + 1) * MAP_STARTS)
        entries.append(
            {
                "turn": s,
                "speed": v,
                "speed_m_s": float(m.speed[sl].mean()),
                "speed_spread_m_s": float(m.speed[sl].std()),
                "turn_rate_rad_s": float(m.turn_rate[sl].mean()),
                "turn_rate_spread_rad_s": float(m.turn_rate[sl].std()),
                "self_contact": int(m.bad[sl].sum()),
                "course_offset_rad": float(np.angle(np.exp(1j * m.course_offset[sl]).mean())),
                "course_rate_rad_s": float(m.course_rate[sl].mean()),
            }
        )
    full = speed == 1.0
    b, a = np.polyfit(turn[full], m.turn_rate[full], 1)
    straight = full & (turn == 0.0)
    return {
        "map": entries,
        "fit": {
            "rate_at_zero_rad_s": float(a),
            "rate_per_turn_rad_s": float(b),
            "speed_m_s": float(m.speed[straight].mean()),
        },
    }


def footprint_radius(robot: Robot, params: PhysicsParams | None = None) -> float:
    """Radius (m) of the disc round its centre that holds the robot's home pose in any
    orientation on the floor, plus a margin for the gait's swing: the planner's robot size."""
    from planner.geometry.lattice import PITCH_M
    from sim.locomotion.robots import cube_centres_home

    params = params or PhysicsParams()
    c = cube_centres_home(robot.structure)[:, :2]
    r = float(np.linalg.norm(c - c.mean(axis=0), axis=1).max())
    return (r + params.collision_radius) * PITCH_M + 0.05


def steerable_gait(
    robot_name: str,
    particles: int = 16,
    iterations: int = 20,
    seed: int = 0,
    popsize: int = 10,
    generations: int = 8,
    base: GaitRecord | None = None,
    nthread: int = 1,
    progress: Callable[[str, int, float], None] | None = None,
) -> GaitRecord:
    """A gait file with its ``steering`` object (docs/formats.md, "Steerable gait")."""
    t0 = time.perf_counter()
    if base is None:
        base = run_gait(
            robot_name,
            "oscillation",
            "pso",
            particles,
            iterations,
            seed,
            BASE_EPISODE,
            nthread=nthread,
            progress=None if progress is None else lambda i, f: progress("base", i, f),
        )
    robot = get_robot(str(base["robot"]))
    params = PhysicsParams(**base.get("physics", {}))
    modes, u = gait_from_json(base, robot.n_joints, len(robot.edges))
    law = SteeringLaw.from_u(Layout(robot.n_joints, len(robot.edges)), modes, u)
    rng = steering_rng(seed)
    with WalkWorld(robot, params, nthread=nthread) as world:
        law, info = optimise_directions(
            world,
            law,
            rng,
            popsize,
            generations,
            progress=None if progress is None else lambda i, f: progress("steering", i, f),
        )
        smap = steering_map(world, law, rng)
        segment = world.segment
    record = dict(base)
    record["steering"] = {
        "version": STEERING_VERSION,
        "offset_bias_rad": [float(v) for v in law.offset_bias],
        "amplitude_asymmetry": [float(v) for v in law.amplitude_asymmetry],
        "radius_m": footprint_radius(robot, params),
        "segment_s": segment,
        "search": info,
        **smap,
        "steering_s": time.perf_counter() - t0,
    }
    return record


def law_from_record(record: GaitRecord, robot: Robot) -> SteeringLaw:
    """The steering law of a steerable gait file (its base gait and its directions)."""
    modes, u = gait_from_json(record, robot.n_joints, len(robot.edges))
    st = record["steering"]
    return SteeringLaw.from_u(
        Layout(robot.n_joints, len(robot.edges)),
        modes,
        u,
        np.array(st["offset_bias_rad"], dtype=np.float64),
        np.array(st["amplitude_asymmetry"], dtype=np.float64),
        np.array(st["phase_bias_rad"], dtype=np.float64) if "phase_bias_rad" in st else None,
    )


__all__ = [
    "BASE_EPISODE",
    "STEERING_VERSION",
    "footprint_radius",
    "law_from_record",
    "optimise_directions",
    "steerable_gait",
    "steering_map",
    "steering_score",
]
