"""Batched gait evaluation: CPG targets, then the physics with ``mujoco.rollout``.

The controller is open loop, so targets never depend on the physics. An episode is run in time
segments (``EpisodeSpec.segment``): while one segment's physics runs on the rollout thread pool
(which releases the GIL), the next segment's CPG targets are computed in Python; after each
segment, episodes that have had a module–module contact or diverged are stopped, since their
fitness is 0 whatever follows. Every segment starts with a zero solver warm start, so results
depend on neither the batch, the thread count nor which episodes were stopped.

Fitness is the centre of mass's net horizontal speed between the settling time and the end (m/s);
0 for an episode with module–module contact; 0 (and counted) for an episode that diverged: MuJoCo
resets a diverging state silently inside rollout, which shows as the clock going backwards, or
non-finite values.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import rollout

from sim.locomotion.cpg import (
    CPGNetwork,
    cpg_program,
    initial_state,
    rate_limit,
    run_cpg,
    run_segment,
)
from sim.locomotion.gait import Layout
from sim.locomotion.robots import Robot
from sim.model_builder import PhysicsParams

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
    segment: float = 0.5
    """Physics segment (s): collided or diverged episodes stop at the end of the segment."""


@dataclass(frozen=True)
class EvalResult:
    """Outcome of a batch of episodes."""

    fitness: np.ndarray
    """(P,) fitness (m/s): net horizontal COM speed after settling, 0 if collided or diverged."""
    speed: np.ndarray
    """(P,) the speed before penalties (m/s; 0 where diverged or stopped early)."""
    collided: np.ndarray
    """(P,) bool, module–module contact at some step."""
    diverged: np.ndarray
    """(P,) bool, clock went backwards or state not finite (MuJoCo warning)."""
    steps: np.ndarray | None = None
    """(P,) physics steps simulated (fewer than the episode's where stopped early)."""


def _broken(sens: np.ndarray, timestep: float, clock0: np.ndarray | None = None) -> np.ndarray:
    """(P,) bool: traces (P, T, 5) whose clock goes backwards (also against ``clock0`` (P,), the
    previous segment's last time) or that hold non-finite or absurd values."""
    clock = sens[:, :, 0]
    if clock0 is not None:
        clock = np.concatenate([clock0[:, None], clock], axis=1)
    finite = np.isfinite(sens).all(axis=(1, 2))
    backwards = (np.diff(clock, axis=1) < 0.5 * timestep).any(axis=1)
    return np.asarray(backwards | ~finite | (np.abs(sens[:, :, 1:4]) > 100.0).any(axis=(1, 2)))


def fitness_from_sensors(sens: np.ndarray, timestep: float, episode: EpisodeSpec) -> EvalResult:
    """Fitness of episodes from their sensor traces (P, nstep, 5): clock, com (3), self contact."""
    com = sens[:, :, 1:4]
    diverged = _broken(sens, timestep)
    i0 = int(round(episode.settle / timestep))
    disp = com[:, -1, :2] - com[:, i0, :2]
    speed = np.linalg.norm(disp, axis=1) / (episode.duration - episode.settle)
    speed = np.where(diverged | ~np.isfinite(speed), 0.0, speed)
    collided = (sens[:, :, 4] > 0).any(axis=1) & ~diverged
    fit = np.where(collided | diverged, 0.0, speed)
    steps = np.full(sens.shape[0], sens.shape[1])
    return EvalResult(fitness=fit, speed=speed, collided=collided, diverged=diverged, steps=steps)


class Evaluator:
    """Evaluates gaits of one robot in batches on ``nthread`` cores. Close it (or use ``with``)."""

    def __init__(
        self,
        robot: Robot,
        params: PhysicsParams | None = None,
        episode: EpisodeSpec | None = None,
        nthread: int = 2,
        early_stop: bool = True,
    ) -> None:
        self.robot = robot
        self.params = params or PhysicsParams()
        self.episode = episode or EpisodeSpec()
        self.model = robot.compile(self.params)
        self.nthread = nthread
        self.early_stop = early_stop
        """Stop collided/diverged episodes after their segment (off: only to time the cost)."""
        self.datas = [mujoco.MjData(self.model) for _ in range(max(nthread, 1))]
        self.pool = rollout.Rollout(nthread=nthread)
        self._exec = ThreadPoolExecutor(max_workers=1)
        self.net = CPGNetwork(robot.n_joints, robot.edges)
        self.layout = Layout(robot.n_joints, len(robot.edges))
        dt = self.model.opt.timestep
        self.sub = max(1, int(round(self.episode.control_dt / dt)))
        self.nstep = int(round(self.episode.duration / dt))
        self.ncontrol = -(-self.nstep // self.sub)
        self.seg_control = max(1, int(round(self.episode.segment / self.episode.control_dt)))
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

    def physics(self, states: np.ndarray, ctrl: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Sensor traces (P, T, 5) and final states (P, nstate) of episodes from ``states`` under
        ``ctrl`` (P, T, nu), T steps in one uninterrupted rollout from a zero warm start."""
        n, nstep = ctrl.shape[:2]
        state, sens = self.pool.rollout(
            self.model,
            self.datas,
            states,
            ctrl,
            nstep=nstep,
            initial_warmstart=np.zeros((n, self.model.nv)),
        )
        return sens, state[:, -1]

    def evaluate(
        self, modes: np.ndarray, u: np.ndarray, rng: np.random.Generator | None = None
    ) -> EvalResult:
        """Fitness of P gaits; ``rng`` perturbs the starts (else all start identically)."""
        modes = np.atleast_2d(np.asarray(modes))
        u = np.atleast_2d(np.asarray(u, dtype=np.float64))
        n = modes.shape[0]
        states = self.initial_states(n, rng)
        dt = self.model.opt.timestep
        cdt = self.sub * dt
        amp, off, psi = self.layout.decode(u)
        prog = cpg_program(self.net, modes, amp, off, psi)
        cpg = initial_state(n, self.net.n)
        cur = states[:, 1 + self.hinge_qpos]
        sens = np.full((n, self.nstep, self.model.nsensordata), np.nan)
        alive = np.arange(n)
        stopped = np.zeros(n, bool)
        collided = np.zeros(n, bool)
        diverged = np.zeros(n, bool)
        steps = np.zeros(n, int)
        clock = states[:, 0] - dt  # the clock sensor reads the time before each step

        def segment_ctrl(kn: int) -> np.ndarray:
            nonlocal cpg, cur
            lim, cpg, cur = run_segment(prog, cpg, cdt, kn, (cur, self.robot.joint_speed))
            return np.repeat(lim, self.sub, axis=1)

        k0 = 0
        ctrl = segment_ctrl(min(self.seg_control, self.ncontrol))
        while k0 < self.ncontrol and len(alive):
            a = k0 * self.sub
            b = min(a + ctrl.shape[1], self.nstep)
            job = self._exec.submit(self.physics, states[alive], ctrl[alive, : b - a])
            k1 = k0 + self.seg_control
            if k1 < self.ncontrol:  # the next segment's targets, while this one's physics runs
                nxt = segment_ctrl(min(self.seg_control, self.ncontrol - k1))
            blk, final = job.result()
            sens[alive, a:b] = blk
            states[alive] = final
            steps[alive] = b
            bad = _broken(blk, dt, clock[alive])
            clock[alive] = blk[:, -1, 0]
            diverged[alive] |= bad
            collided[alive] |= (blk[:, :, 4] > 0).any(axis=1) & ~bad & ~diverged[alive]
            if self.early_stop:
                stopped[alive] = collided[alive] | diverged[alive]
                alive = alive[~stopped[alive]]
            k0 = k1
            if k1 < self.ncontrol:
                ctrl = nxt
        done = ~stopped
        res = fitness_from_sensors(sens[done], dt, self.episode)
        fit = np.zeros(n)
        speed = np.zeros(n)
        fit[done], speed[done] = res.fitness, res.speed
        collided[done], diverged[done] = res.collided, res.diverged
        collided &= ~diverged
        fit[collided | diverged] = 0.0
        out = EvalResult(
            fitness=fit, speed=speed, collided=collided, diverged=diverged, steps=steps
        )
        self.diverged_total += int(out.diverged.sum())
        self.evaluations += n
        return out

    def validate(
        self, modes: np.ndarray, u: np.ndarray, rng: np.random.Generator, starts: int = 10
    ) -> EvalResult:
        """One gait from ``starts`` perturbed starts (the spread of chaotic physics)."""
        return self.evaluate(np.tile(modes, (starts, 1)), np.tile(u, (starts, 1)), rng)
