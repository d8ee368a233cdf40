"""Batched gait evaluation: CPG targets first, then the physics with ``mujoco.rollout``.

The controller is open loop, so each episode's joint targets are computed before its physics.
A batch is split into chunks; while one chunk's physics runs on the rollout thread pool (which
releases the GIL), the next chunk's CPG runs in Python. Fitness is the centre of mass's net
horizontal speed between the settling time and the end (m/s); 0 for an episode with
module–module contact; 0 (and counted) for an episode that diverged: MuJoCo resets a diverging
state silently inside rollout, which shows as the clock going backwards, or non-finite values.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import rollout

from sim.cpg import CPGNetwork, rate_limit, run_cpg
from sim.gait import Layout
from sim.model_builder import PhysicsParams
from sim.robots import Robot

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


@dataclass(frozen=True)
class EpisodeSpec:
    """One evaluation episode."""

    duration: float = 10.0
    """Episode length (s)."""
    settle: float = 2.0
    """Time (s) before the speed is measured."""
    control_dt: float = 0.02
    """CPG integration and servo-target period (s); targets are held between updates."""
    perturb: float = 1e-3
    """Standard deviation (rad) of the joint-angle perturbation of validation starts."""


@dataclass(frozen=True)
class EvalResult:
    """Outcome of a batch of episodes."""

    fitness: np.ndarray
    """(P,) fitness (m/s): net horizontal COM speed after settling, 0 if collided or diverged."""
    speed: np.ndarray
    """(P,) the speed before penalties (m/s; 0 where diverged)."""
    collided: np.ndarray
    """(P,) bool, module–module contact at some step."""
    diverged: np.ndarray
    """(P,) bool, clock went backwards or state not finite (MuJoCo warning)."""


def fitness_from_sensors(sens: np.ndarray, timestep: float, episode: EpisodeSpec) -> EvalResult:
    """Fitness of episodes from their sensor traces (P, nstep, 5): clock, com (3), self contact."""
    clock = sens[:, :, 0]
    com = sens[:, :, 1:4]
    finite = np.isfinite(sens).all(axis=(1, 2))
    backwards = (np.diff(clock, axis=1) < 0.5 * timestep).any(axis=1)
    diverged = backwards | ~finite | (np.abs(com) > 100.0).any(axis=(1, 2))
    i0 = int(round(episode.settle / timestep))
    disp = com[:, -1, :2] - com[:, i0, :2]
    speed = np.linalg.norm(disp, axis=1) / (episode.duration - episode.settle)
    speed = np.where(diverged | ~np.isfinite(speed), 0.0, speed)
    collided = (sens[:, :, 4] > 0).any(axis=1) & ~diverged
    fit = np.where(collided | diverged, 0.0, speed)
    return EvalResult(fit, speed, collided, diverged)


class Evaluator:
    """Evaluates gaits of one robot in batches on ``nthread`` cores. Close it (or use ``with``)."""

    def __init__(
        self,
        robot: Robot,
        params: PhysicsParams | None = None,
        episode: EpisodeSpec | None = None,
        nthread: int = 2,
        chunks: int = 2,
    ) -> None:
        self.robot = robot
        self.params = params or PhysicsParams()
        self.episode = episode or EpisodeSpec()
        self.model = robot.compile(self.params)
        self.nthread = nthread
        self.chunks = chunks
        self.datas = [mujoco.MjData(self.model) for _ in range(max(nthread, 1))]
        self.pool = rollout.Rollout(nthread=nthread)
        self._exec = ThreadPoolExecutor(max_workers=1)
        self.net = CPGNetwork(robot.n_joints, robot.edges)
        self.layout = Layout(robot.n_joints, len(robot.edges))
        dt = self.model.opt.timestep
        self.sub = max(1, int(round(self.episode.control_dt / dt)))
        self.nstep = int(round(self.episode.duration / dt))
        self.ncontrol = -(-self.nstep // self.sub)
        d = self.datas[0]
        mujoco.mj_resetData(self.model, d)
        mujoco.mj_forward(self.model, d)
        self.state0 = np.empty(mujoco.mj_stateSize(self.model, STATE_SPEC))
        mujoco.mj_getState(self.model, d, self.state0, STATE_SPEC)
        self.hinge_qpos = np.array(
            [self.model.jnt_qposadr[self.model.joint(n).id] for n in robot.joint_names]
        )
        self.diverged_total = 0
        self.evaluations = 0

    def close(self) -> None:
        self.pool.close()
        self._exec.shutdown()

    def __enter__(self) -> Evaluator:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def initial_states(self, n: int, rng: np.random.Generator | None = None) -> np.ndarray:
        """(n, nstate) start states; with ``rng`` the joint angles are perturbed (validation)."""
        states = np.tile(self.state0, (n, 1))
        if rng is not None:
            noise = rng.normal(0.0, self.episode.perturb, (n, len(self.hinge_qpos)))
            states[:, 1 + self.hinge_qpos] += noise
        return states

    def targets(self, modes: np.ndarray, u: np.ndarray, states: np.ndarray) -> np.ndarray:
        """Servo targets (P, nstep, nu) of gaits (modes (P, J), u (P, D)) from ``states``."""
        amp, off, psi = self.layout.decode(u)
        cdt = self.sub * self.model.opt.timestep
        raw = run_cpg(self.net, modes, amp, off, psi, cdt, self.ncontrol)
        start = states[:, 1 + self.hinge_qpos]
        lim = rate_limit(raw, start, self.robot.joint_speed, cdt)
        return np.repeat(lim, self.sub, axis=1)[:, : self.nstep]

    def physics(self, states: np.ndarray, ctrl: np.ndarray) -> np.ndarray:
        """Sensor traces (P, nstep, 5) of episodes from ``states`` under ``ctrl``."""
        n = states.shape[0]
        _, sens = self.pool.rollout(
            self.model,
            self.datas,
            states,
            ctrl,
            nstep=self.nstep,
            initial_warmstart=np.zeros((n, self.model.nv)),
        )
        return sens

    def evaluate(
        self, modes: np.ndarray, u: np.ndarray, rng: np.random.Generator | None = None
    ) -> EvalResult:
        """Fitness of P gaits; ``rng`` perturbs the starts (else all start identically)."""
        modes = np.atleast_2d(np.asarray(modes))
        u = np.atleast_2d(np.asarray(u, dtype=np.float64))
        n = modes.shape[0]
        states = self.initial_states(n, rng)
        bounds = np.linspace(0, n, min(self.chunks, n) + 1).astype(int)
        parts = [slice(a, b) for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
        sens = []
        pending = None
        for s in parts:
            ctrl = self.targets(modes[s], u[s], states[s])
            if pending is not None:
                sens.append(pending.result())
            pending = self._exec.submit(self.physics, states[s], ctrl)
        sens.append(pending.result())
        res = fitness_from_sensors(np.concatenate(sens), self.model.opt.timestep, self.episode)
        self.diverged_total += int(res.diverged.sum())
        self.evaluations += n
        return res

    def validate(
        self, modes: np.ndarray, u: np.ndarray, rng: np.random.Generator, starts: int = 10
    ) -> EvalResult:
        """One gait from ``starts`` perturbed starts (the spread of chaotic physics)."""
        return self.evaluate(np.tile(modes, (starts, 1)), np.tile(u, (starts, 1)), rng)
