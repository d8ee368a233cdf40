"""One gait optimisation run end to end: robot, setting, optimiser, seed -> validated gait record.

Whatever the optimiser, the SELECT_CANDIDATES best distinct gaits it evaluated are re-scored
from SELECT_STARTS perturbed starts each and the best mean is the run's gait (``select``); it is
then validated from other perturbed starts.

The record (a JSON-ready dict, the gait file of ``roombots gait``) holds the robot, the setting,
every joint's mode and parameters, the couplings, the seed, the budget, and the best gait's
validated speed: mean and spread (standard deviation) over VALIDATION_STARTS perturbed starts,
whose perturbations come from the seed, so ``replay`` of the same file gives the same numbers.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from sim.locomotion.baselines import cmaes, random_search
from sim.locomotion.evaluate import EpisodeSpec, Evaluator
from sim.locomotion.gait import SETTINGS, gait_from_json, gait_to_json
from sim.locomotion.pso import OptResult, two_layer_pso
from sim.locomotion.pso_paper import paper_pso
from sim.locomotion.robots import get_robot
from sim.model_builder import PhysicsParams

Optimizer = Callable[..., OptResult]
"""optimizer(fitness, n_joints, periodic, allowed, particles, iterations, rng, progress=...)."""
OptimizerName = Literal["pso", "pso-paper", "cmaes", "random"]
OPTIMIZERS: dict[OptimizerName, Optimizer] = {
    "pso": two_layer_pso,
    "pso-paper": paper_pso,
    "cmaes": cmaes,
    "random": random_search,
}
VALIDATION_STARTS = 10
SELECT_CANDIDATES = 10
"""The search's best distinct gaits re-scored before one is chosen (every optimiser alike)."""
SELECT_STARTS = 5
"""Perturbed starts each candidate is re-scored from."""
FORMAT = "roombots-gait/1"
GaitRecord = dict[str, Any]
"""A gait file's JSON object (FORMAT), as run_gait makes it and replay reads it back."""


def validation_rng(seed: int) -> np.random.Generator:
    """The generator of a run's validation perturbations (independent of the optimiser's)."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), 7919]))


def selection_rng(seed: int) -> np.random.Generator:
    """The generator of the re-scoring starts (independent of the optimiser's and of the
    validation's, so the validated figure is not the score the gait was chosen on)."""
    return np.random.default_rng(np.random.SeedSequence([int(seed), 104729]))


class TopGaits:
    """The ``k`` best distinct gaits (modes, u) among everything evaluated, by search score."""

    def __init__(self, k: int) -> None:
        self.k = k
        self.items: dict[bytes, tuple[float, np.ndarray, np.ndarray]] = {}

    def add(self, modes: np.ndarray, u: np.ndarray, f: np.ndarray) -> None:
        floor = min((v[0] for v in self.items.values()), default=-np.inf)
        for i in np.argsort(-f)[: self.k]:
            if f[i] <= 0 or (len(self.items) >= self.k and f[i] <= floor):
                break
            key = modes[i].astype(np.int64).tobytes() + u[i].tobytes()
            if key not in self.items:
                self.items[key] = (float(f[i]), modes[i].copy(), u[i].copy())
        if len(self.items) > self.k:
            keep = sorted(self.items, key=lambda key: -self.items[key][0])[: self.k]
            self.items = {key: self.items[key] for key in keep}

    def ranked(self) -> list[tuple[float, np.ndarray, np.ndarray]]:
        return sorted(self.items.values(), key=lambda v: -v[0])


def select(
    ev: Evaluator, top: TopGaits, seed: int, starts: int = SELECT_STARTS
) -> tuple[int, list[tuple[float, np.ndarray, np.ndarray]], np.ndarray]:
    """Re-score the candidates from ``starts`` perturbed starts each; (index of the best mean,
    candidates, their means (m/s)). Physics fitness is chaotic: the search's single best score
    is the luckiest draw of many, the mean over perturbed starts is what validation measures."""
    cands = top.ranked()
    if not cands:
        return -1, cands, np.zeros(0)
    modes = np.repeat(np.array([c[1] for c in cands]), starts, axis=0)
    u = np.repeat(np.array([c[2] for c in cands]), starts, axis=0)
    f = ev.evaluate(modes, u, selection_rng(seed)).fitness.reshape(len(cands), starts)
    means = f.mean(axis=1)
    return int(np.argmax(means)), cands, means


@dataclass(frozen=True)
class Validation:
    """A gait's speed from VALIDATION_STARTS perturbed starts (the record's "validated")."""

    mean_cm_s: float
    spread_cm_s: float
    """Standard deviation over the starts (cm/s)."""
    starts_cm_s: tuple[float, ...]
    collided: int
    """Starts whose episode had a module-module contact."""
    diverged: int
    """Starts whose physics diverged."""

    def as_json(self) -> dict[str, Any]:
        return {
            "mean_cm_s": self.mean_cm_s,
            "spread_cm_s": self.spread_cm_s,
            "starts_cm_s": list(self.starts_cm_s),
            "collided": self.collided,
            "diverged": self.diverged,
        }


def validate(ev: Evaluator, modes: np.ndarray, u: np.ndarray, seed: int) -> Validation:
    """The gait's speed from the validation starts of run ``seed``."""
    res = ev.validate(modes, u, validation_rng(seed), VALIDATION_STARTS)
    cm = res.fitness * 100.0
    return Validation(
        mean_cm_s=float(cm.mean()),
        spread_cm_s=float(cm.std()),
        starts_cm_s=tuple(float(c) for c in cm),
        collided=int(res.collided.sum()),
        diverged=int(res.diverged.sum()),
    )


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
) -> GaitRecord:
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
    top = TopGaits(SELECT_CANDIDATES)

    def fitness(m: np.ndarray, u: np.ndarray) -> np.ndarray:
        f = ev.evaluate(m, u).fitness
        top.add(np.asarray(m), np.asarray(u), f)
        return f

    with Evaluator(robot, params, episode, nthread=nthread) as ev:
        result = OPTIMIZERS[optimizer](
            fitness,
            robot.n_joints,
            ev.layout.periodic(),
            SETTINGS[setting],
            particles,
            iterations,
            rng,
            progress=progress,
        )
        chosen, cands, means = select(ev, top, seed)
        modes, u = (cands[chosen][1], cands[chosen][2]) if cands else (result.modes, result.u)
        opt_time = time.perf_counter() - t0
        val = validate(ev, modes, u, seed)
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
        **gait_to_json(robot.joint_names, robot.edges, modes, u),
        "best_fitness_cm_s": float(result.fitness * 100.0),
        "selection": {
            "starts": SELECT_STARTS,
            "search_cm_s": [float(c[0] * 100.0) for c in cands],
            "rescored_cm_s": [float(m * 100.0) for m in means],
            "chosen": chosen,
            "evaluations": len(cands) * SELECT_STARTS,
        },
        "history_cm_s": [float(h * 100.0) for h in result.history],
        "diverged_episodes": int(diverged),
        "optimisation_s": float(opt_time),
        "validated": val.as_json(),
    }
    return record


def replay(record: GaitRecord, nthread: int = 2) -> dict[str, Any]:
    """Re-validate a gait record (same file, same numbers): its "validated" object anew."""
    robot = get_robot(record["robot"])
    episode = EpisodeSpec(**record.get("episode", {}))
    params = PhysicsParams(**record.get("physics", {}))
    modes, u = gait_from_json(record, robot.n_joints, len(robot.edges))
    with Evaluator(robot, params, episode, nthread=nthread) as ev:
        return validate(ev, modes, u, int(record.get("seed", 0))).as_json()
