"""One gait optimisation run end to end: robot, setting, optimiser, seed -> validated gait record.

The record (a JSON-ready dict, the gait file of ``roombots gait``) holds the robot, the setting,
every joint's mode and parameters, the couplings, the seed, the budget, and the best gait's
validated speed: mean and spread (standard deviation) over VALIDATION_STARTS perturbed starts,
whose perturbations come from the seed, so ``replay`` of the same file gives the same numbers.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable

import numpy as np

from sim.baselines import cmaes, random_search
from sim.evaluate import EpisodeSpec, Evaluator
from sim.gait import SETTINGS, gait_from_json, gait_to_json
from sim.model_builder import PhysicsParams
from sim.pso import two_layer_pso
from sim.robots import get_robot

OPTIMIZERS = {"pso": two_layer_pso, "cmaes": cmaes, "random": random_search}
VALIDATION_STARTS = 10
FORMAT = "roombots-gait/1"


def validation_rng(seed: int) -> np.random.Generator:
    """The generator of a run's validation perturbations (independent of the optimiser's)."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), 7919]))


def validate(ev: Evaluator, modes: np.ndarray, u: np.ndarray, seed: int) -> dict:
    res = ev.validate(modes, u, validation_rng(seed), VALIDATION_STARTS)
    cm = res.fitness * 100.0
    return {
        "mean_cm_s": float(cm.mean()),
        "spread_cm_s": float(cm.std()),
        "starts_cm_s": [float(c) for c in cm],
        "collided": int(res.collided.sum()),
        "diverged": int(res.diverged.sum()),
    }


def run_gait(
    robot_name: str,
    setting: str,
    optimizer: str = "pso",
    particles: int = 50,
    iterations: int = 100,
    seed: int = 0,
    episode: EpisodeSpec | None = None,
    params: PhysicsParams | None = None,
    nthread: int = 2,
    progress: Callable[[int, float], None] | None = None,
) -> dict:
    """Optimise a gait and validate the best one; returns the gait record."""
    if setting not in SETTINGS:
        raise ValueError(f"unknown mode {setting!r}; valid: {', '.join(SETTINGS)}")
    if optimizer not in OPTIMIZERS:
        raise ValueError(f"unknown optimizer {optimizer!r}; valid: {', '.join(OPTIMIZERS)}")
    robot = get_robot(robot_name)
    episode = episode or EpisodeSpec()
    params = params or PhysicsParams()
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    with Evaluator(robot, params, episode, nthread=nthread) as ev:
        result = OPTIMIZERS[optimizer](
            lambda m, u: ev.evaluate(m, u).fitness,
            robot.n_joints,
            ev.layout.periodic(),
            SETTINGS[setting],
            particles,
            iterations,
            rng,
            progress=progress,
        )
        opt_time = time.perf_counter() - t0
        val = validate(ev, result.modes, result.u, seed)
        diverged = ev.diverged_total
    record = {
        "format": FORMAT,
        "robot": robot_name,
        "mode": setting,
        "optimizer": optimizer,
        "seed": int(seed),
        "particles": int(particles),
        "iterations": int(iterations),
        "evaluations": int(result.evaluations),
        "episode": dataclasses.asdict(episode),
        "physics": dataclasses.asdict(params),
        **gait_to_json(robot.joint_names, robot.edges, result.modes, result.u),
        "best_fitness_cm_s": float(result.fitness * 100.0),
        "history_cm_s": [float(h * 100.0) for h in result.history],
        "diverged_episodes": int(diverged),
        "optimisation_s": float(opt_time),
        "validated": val,
    }
    return record


def replay(record: dict, nthread: int = 2) -> dict:
    """Re-validate a gait record (same file, same numbers)."""
    robot = get_robot(record["robot"])
    episode = EpisodeSpec(**record.get("episode", {}))
    params = PhysicsParams(**record.get("physics", {}))
    modes, u = gait_from_json(record, robot.n_joints, len(robot.edges))
    with Evaluator(robot, params, episode, nthread=nthread) as ev:
        return validate(ev, modes, u, int(record.get("seed", 0)))
