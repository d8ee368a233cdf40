"""Quad6's two named gaits (paper section V.D): the hand-designed walking gait "that first comes
to mind" and the Fig. 12 structure, each optimised within its own structure.

- Hand-designed: every joint oscillating; the legs' phases those of a quadruped trot or walk,
  the spine's twists a quarter cycle after their front (S1) or back (S2) legs (a twist that
  lifts the leg about to swing). The CPG is a tree here (S1-S2, S1-FL, S1-FR, S2-BL, S2-BR), so
  any phase pattern is one psi per coupling: at lock phi_j - phi_i = psi_ij. Optimised within the
  structure: modes and psi fixed, amplitudes R and offsets X searched.
- Fig. 12: both spine joints oscillating, one leg joint locked, one rotating, the other two
  oscillating; all of R, X and psi searched with those modes fixed.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import Any

import numpy as np

from sim.locomotion.cpg import LOCKED, MODE_NAMES, OSCILLATION, ROTATION
from sim.locomotion.evaluate import EpisodeSpec, Evaluator
from sim.locomotion.gait import R_MAX, Layout, gait_to_json
from sim.locomotion.optimize import SELECT_CANDIDATES, TopGaits, select, validate
from sim.locomotion.pso import two_layer_pso
from sim.locomotion.robots import Robot, quad6_robot
from sim.model_builder import PhysicsParams

LEGS: tuple[str, ...] = ("FL", "FR", "BL", "BR")
LEG_PHASES: dict[str, dict[str, float]] = {
    "trot": {"FL": 0.0, "BR": 0.0, "FR": 0.5, "BL": 0.5},
    "walk": {"FL": 0.0, "BR": 0.25, "FR": 0.5, "BL": 0.75},
}
"""Leg phases (cycles) of a quadruped trot (diagonal pairs together) and lateral-sequence walk."""


def gait_phases(kind: str) -> np.ndarray:
    """(6,) oscillator phases (rad) of the hand-designed gait ``kind`` (S1, S2, FL, FR, BL, BR)."""
    if kind not in LEG_PHASES:
        raise ValueError(f"unknown gait {kind!r}; valid: {', '.join(LEG_PHASES)}")
    legs = LEG_PHASES[kind]
    cycles = [legs["FL"] + 0.25, legs["BL"] + 0.25, *(legs[n] for n in LEGS)]
    return 2 * np.pi * np.asarray(cycles)


def phase_psi(robot: Robot, phases: np.ndarray) -> np.ndarray:
    """(E,) psi_ij = phi_j - phi_i of each coupling (wrapped to [-pi, pi)) for a phase pattern."""
    psi = np.array([phases[j] - phases[i] for i, j in robot.edges])
    return np.mod(psi + np.pi, 2 * np.pi) - np.pi


def hand_gait(
    kind: str, spine_amp: float, leg_amp: float, robot: Robot | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """(modes (6,), u (D,)) of the hand-designed gait: all oscillating about the home pose."""
    robot = robot or quad6_robot()
    layout = Layout(robot.n_joints, len(robot.edges))
    amp = np.array([spine_amp, spine_amp, *([leg_amp] * 4)])
    u = layout.encode(amp, np.zeros(6), phase_psi(robot, gait_phases(kind)))[0]
    return np.full(6, OSCILLATION), u


def fig12_modes(locked: str, rotating: str) -> np.ndarray:
    """(6,) Fig. 12's modes: spine oscillating, leg ``locked`` locked, ``rotating`` rotating, the
    other two legs oscillating."""
    if locked not in LEGS or rotating not in LEGS or locked == rotating:
        raise ValueError(f"locked and rotating must be two different legs of {LEGS}")
    modes = np.full(6, OSCILLATION)
    modes[2 + LEGS.index(locked)] = LOCKED
    modes[2 + LEGS.index(rotating)] = ROTATION
    return modes


@dataclass(frozen=True)
class Structure:
    """What a structure fixes: the modes, and psi where the phase pattern is fixed."""

    name: str
    modes: np.ndarray
    psi_u: np.ndarray | None = None
    """(E,) psi in unit-cube coordinates, fixed; None: psi searched too."""


def optimise_within(
    structure: Structure,
    particles: int,
    iterations: int,
    seed: int,
    params: PhysicsParams | None = None,
    episode: EpisodeSpec | None = None,
    nthread: int = 2,
    torque_scale: float = 1.0,
) -> dict[str, Any]:
    """Our PSO over the structure's free parameters (its modes fixed), the same re-scored choice
    and validation as every run (sim.locomotion.optimize); ``torque_scale`` multiplies the
    servos' torque limits (an experiment on the physics, 1 = the hardware's)."""
    robot = quad6_robot()
    params = params or PhysicsParams()
    episode = episode or EpisodeSpec()
    layout = Layout(robot.n_joints, len(robot.edges))
    j = robot.n_joints
    free = np.ones(layout.dim, dtype=bool)
    if structure.psi_u is not None:
        free[2 * j :] = False
    top = TopGaits(SELECT_CANDIDATES)

    def full(z: np.ndarray) -> np.ndarray:
        u = np.empty((len(z), layout.dim))
        u[:, free] = z
        if structure.psi_u is not None:
            u[:, ~free] = structure.psi_u[None, :]
        return u

    def fitness(_m: np.ndarray, z: np.ndarray) -> np.ndarray:
        u = full(np.asarray(z))
        modes = np.tile(structure.modes, (len(u), 1))
        f = ev.evaluate(modes, u).fitness
        top.add(modes, u, f)
        return f

    t0 = time.perf_counter()
    with Evaluator(robot, params, episode, nthread=nthread) as ev:
        scale_torque(ev, torque_scale)
        result = two_layer_pso(
            fitness,
            j,
            layout.periodic()[free],
            (OSCILLATION,),
            particles,
            iterations,
            np.random.default_rng(seed),
        )
        chosen, cands, means = select(ev, top, seed)
        u = cands[chosen][2] if cands else full(result.u[None])[0]
        val = validate(ev, structure.modes, u, seed)
    return {
        "structure": structure.name,
        "seed": seed,
        "particles": particles,
        "iterations": iterations,
        "physics": dataclasses.asdict(params),
        "torque_scale": torque_scale,
        **gait_to_json(robot.joint_names, robot.edges, structure.modes, u),
        "best_fitness_cm_s": float(result.fitness * 100),
        "rescored_cm_s": float(means[chosen] * 100) if cands else None,
        "validated": val.as_json(),
        "optimisation_s": time.perf_counter() - t0,
    }


def scale_torque(ev: Evaluator, scale: float) -> None:
    """Multiply the servos' torque limits and their back-EMF damping (both proportional to the
    stall torque in the model) by ``scale``."""
    if scale != 1.0:
        ev.model.actuator_forcerange[:] *= scale
        ev.model.dof_damping[:] *= scale


def evaluate_gait(
    modes: np.ndarray,
    u: np.ndarray,
    seed: int,
    params: PhysicsParams | None = None,
    episode: EpisodeSpec | None = None,
    torque_scale: float = 1.0,
    nthread: int = 2,
) -> dict[str, Any]:
    """One Quad6 gait validated from the 10 perturbed starts of ``seed``."""
    with Evaluator(quad6_robot(), params, episode, nthread=nthread) as ev:
        scale_torque(ev, torque_scale)
        return validate(ev, modes, u, seed).as_json()


__all__ = [
    "LEGS",
    "LEG_PHASES",
    "MODE_NAMES",
    "R_MAX",
    "Structure",
    "evaluate_gait",
    "fig12_modes",
    "gait_phases",
    "hand_gait",
    "optimise_within",
    "phase_psi",
    "scale_torque",
]
