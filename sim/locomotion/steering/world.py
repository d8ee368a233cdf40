"""A robot walking in closed loop on a floor with obstacles: batched MuJoCo segments.

Every ``segment`` seconds each episode's controller reads the robot's pose (its centre of
mass on the floor, what odometry or a room camera gives) and sets the steering inputs; the CPG
(its phases, amplitudes and the servo speed limit carried across segments) turns them into
servo targets for the next segment, which ``mujoco.rollout`` runs for all episodes at once
from a zero solver warm start (as the evaluator does). Obstacles are static boxes in the
world; touching one is recorded (a contact sensor between the robot and the boxes' body).
A controller that is also an ``Observer`` reads every episode's whole state before it decides
(the predictive navigator, which runs its predictions on ``twin()``); ``floor`` puts seeded
bumps under the robot (sim.locomotion.steering.rough_floor), which the twin does not have.

Coordinates handed to controllers are metres relative to the robot's start: the origin is the
horizontal position of its centre of mass in the unperturbed start state, x and y the world's.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import mujoco
import numpy as np
from mujoco import rollout

from planner.floor_nav.obstacles import Obstacles
from sim.locomotion.cpg import CPGNetwork, CPGState, cpg_program, initial_state, run_segment
from sim.locomotion.robots import Robot
from sim.locomotion.steering.rough_floor import RoughFloor
from sim.model_builder import MODULE_PARTS, PhysicsParams

STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS
CLOCK, COM, SELF, OBSTACLE = 0, slice(1, 4), 4, 5
"""Sensor columns: clock, centre of mass (3), self contact, contact with an obstacle."""


class Controller(Protocol):
    """Sets each episode's steering inputs from its pose (m, relative to the start)."""

    def decide(
        self, t: float, xy: np.ndarray, yaw: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(turn (P,) (or gait index, for a GaitChoice law), speed (P,), finished (P,) bool) at
        time ``t`` for poses: centre of mass
        ``xy`` (P, 2) m and body axis yaw ``yaw`` (P,) rad (WalkWorld.axis_parts)."""
        ...


@runtime_checkable
class Observer(Protocol):
    """A controller that also reads the robot's whole state before each decision: joint angles
    and velocities (its encoders), the base's pose and velocity (odometry, an IMU) and its own
    CPG's state, what a model-predictive controller starts its predictions from."""

    def observe(self, running: Running, alive: np.ndarray) -> None:
        """``running``: every episode's state now; ``alive`` (A,) the rows still walking."""
        ...


class CPGLaw(Protocol):
    """Turns each episode's inputs into CPG parameters: a SteeringLaw (turn input) or a
    directions.GaitChoice (the index of the gait walked)."""

    def cpg_parameters(
        self, inputs: np.ndarray, speed: np.ndarray, rows: np.ndarray | None = None, /
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...


@dataclass(frozen=True)
class Running:
    """Episodes under way: physics states and the CPG's (to go on from where a walk ended)."""

    states: np.ndarray
    """(P, nstate) physics states."""
    cpg: CPGState
    current: np.ndarray
    """(P, J) the servo targets after the speed limit (rad)."""

    def take(self, rows: np.ndarray) -> Running:
        return Running(
            self.states[rows], CPGState(self.cpg.phi[rows], self.cpg.r[rows]), self.current[rows]
        )


@dataclass(frozen=True)
class Walk:
    """What a batch of closed-loop episodes did."""

    times: np.ndarray
    """(K,) times of the pose samples (s), one per segment (the first at 0)."""
    xy: np.ndarray
    """(P, K, 2) centre of mass on the floor (m, relative to the start); rows after an
    episode finished repeat its last pose."""
    yaw: np.ndarray
    """(P, K) yaw of the body axis (rad, unwrapped along each episode)."""
    end_time: np.ndarray
    """(P,) time at which each episode finished (s; the duration if it never did)."""
    finished: np.ndarray
    """(P,) bool: the controller finished it."""
    obstacle_contacts: np.ndarray
    """(P,) separate contacts with an obstacle (a run of touching segments counts once)."""
    self_contact: np.ndarray
    """(P,) bool: two modules of the robot touched."""
    diverged: np.ndarray
    """(P,) bool: the physics diverged (the clock went backwards or a value is not finite)."""
    end: Running
    """Where the episodes stood when the walk ended."""


class WalkWorld:
    """One robot's model with obstacles; runs batches of closed-loop episodes."""

    def __init__(
        self,
        robot: Robot,
        params: PhysicsParams | None = None,
        obstacles: Obstacles | None = None,
        control_dt: float = 0.02,
        segment: float = 0.25,
        nthread: int = 2,
        perturb: float = 1e-3,
        floor: RoughFloor | None = None,
    ) -> None:
        self.robot = robot
        self._settings = (params, obstacles, control_dt, segment, nthread, perturb)
        self.floor = floor
        """Bumps on the floor (None: flat)."""
        self.params = params or PhysicsParams()
        self.obstacles = obstacles
        spec, built = robot.build_spec(self.params)
        probe = spec.compile()
        d = mujoco.MjData(probe)
        mujoco.mj_forward(probe, d)
        root = probe.body(built.root_body).id
        self.origin = d.subtree_com[root][:2].copy()
        """Where the start's centre of mass stands (world m): the controllers' origin."""
        self._add_obstacles(spec)
        if floor is not None:
            floor.add_to(spec, self.origin, self.params.friction)
        s = spec.add_sensor(
            name="obstacle_contact",
            type=mujoco.mjtSensor.mjSENS_CONTACT,
            objtype=mujoco.mjtObj.mjOBJ_XBODY,
            objname=built.root_body,
            reftype=mujoco.mjtObj.mjOBJ_BODY,
            refname="obstacles",
        )
        s.intprm = [1 << int(mujoco.mjtConDataField.mjCONDATA_FOUND), 0, 1]
        self.model = spec.compile()
        self.root = self.model.body(built.root_body).id
        self.datas = [mujoco.MjData(self.model) for _ in range(max(nthread, 1))]
        self.pool = rollout.Rollout(nthread=nthread)
        self.net = CPGNetwork(robot.n_joints, robot.edges)
        dt = self.model.opt.timestep
        self.sub = max(1, int(round(control_dt / dt)))
        self.cdt = self.sub * dt
        self.seg_control = max(1, int(round(segment / self.cdt)))
        self.segment = self.seg_control * self.cdt
        self.perturb = perturb
        d = self.datas[0]
        mujoco.mj_resetData(self.model, d)
        mujoco.mj_forward(self.model, d)
        self.state0 = np.empty(mujoco.mj_stateSize(self.model, STATE_SPEC))
        mujoco.mj_getState(self.model, d, self.state0, STATE_SPEC)
        self.hinge_qpos = np.array(
            [self.model.jnt_qposadr[self.model.joint(n).id] for n in robot.joint_names]
        )
        bodies = []
        for b in range(self.model.nbody):
            name = mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, b) or ""
            if name.rsplit(".", 1)[-1] in MODULE_PARTS:
                bodies.append((b, name))
        self.part_ids = np.array([b for b, _ in bodies], dtype=np.intp)
        self.part_names = [n for _, n in bodies]
        self.axis_parts = self._axis_parts()
        """Body ids (a, b) of the two parts farthest apart on the floor at the start: the
        body axis a room camera would track, yaw = direction from a to b."""
        self.default_axis = self.axis_parts

    def _add_obstacles(self, spec: mujoco.MjSpec) -> None:
        """The obstacles' boxes on one static body, "obstacles" (a hidden dot without them: the
        contact sensor needs a geom to match against)."""
        obstacles = self.obstacles
        holder = spec.worldbody.add_body(name="obstacles", pos=[0, 0, 0])
        for k, b in enumerate(obstacles.boxes if obstacles else ()):
            cx = 0.5 * (b.lo[0] + b.hi[0]) + self.origin[0]
            cy = 0.5 * (b.lo[1] + b.hi[1]) + self.origin[1]
            holder.add_geom(
                name=f"obstacle{k}",
                type=mujoco.mjtGeom.mjGEOM_BOX,
                pos=[cx, cy, 0.5 * b.height],
                size=[0.5 * (b.hi[0] - b.lo[0]), 0.5 * (b.hi[1] - b.lo[1]), 0.5 * b.height],
                friction=[self.params.friction, 0.005, 0.0001],
                rgba=[0.6, 0.45, 0.3, 1],
            )
        if not obstacles or not obstacles.boxes:
            holder.add_geom(
                name="obstacle_none",
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[0.001, 0, 0],
                pos=[0, 0, -1],
                contype=0,
                conaffinity=0,
            )

    def twin(self, friction_scale: float = 1.0) -> WalkWorld:
        """Another world of the same robot, obstacles and settings on a flat floor: a robot's
        model of itself and its surroundings (sim.locomotion.steering.predictive), which knows
        the obstacle map but not the floor's bumps; its friction is ``friction_scale`` x this
        world's (1: the same; else a model that is wrong by that much)."""
        params = dataclasses.replace(self.params, friction=self.params.friction * friction_scale)
        twin = WalkWorld(self.robot, params, *self._settings[1:])
        twin.axis_parts = self.axis_parts
        return twin

    def use_axis(self, parts: tuple[str, str] | None) -> None:
        """Yaw from here on is the direction from part ``parts[0]`` to ``parts[1]`` (body
        names, e.g. "S1.A_outer"); None: the default body axis."""
        if parts is None:
            self.axis_parts = self.default_axis
            return
        try:
            a, b = (self.model.body(n).id for n in parts)
        except KeyError:
            raise ValueError(f"axis parts {list(parts)}: not parts of {self.robot.name}") from None
        self.axis_parts = (a, b)

    def close(self) -> None:
        self.pool.close()

    def __enter__(self) -> WalkWorld:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def start_states(self, n: int, rng: np.random.Generator | None) -> np.ndarray:
        """(n, nstate) starts, joint angles perturbed by N(0, perturb) when ``rng`` is given."""
        states = np.tile(self.state0, (n, 1))
        if rng is not None:
            noise = rng.normal(0.0, self.perturb, (n, len(self.hinge_qpos)))
            states[:, 1 + self.hinge_qpos] += noise
        return states

    def part_poses(self, state: np.ndarray, data: mujoco.MjData) -> tuple[np.ndarray, np.ndarray]:
        """(B, 3) part positions (world m) and (B, 4) quaternions of one state."""
        mujoco.mj_setState(self.model, data, state, STATE_SPEC)
        mujoco.mj_kinematics(self.model, data)
        return data.xpos[self.part_ids].copy(), data.xquat[self.part_ids].copy()

    def at_rest(self, states: np.ndarray) -> Running:
        """Episodes about to start from ``states``: CPG at phase 0, amplitude 0."""
        states = np.array(states, dtype=np.float64)
        cpg = initial_state(len(states), self.net.n)
        return Running(states, cpg, states[:, 1 + self.hinge_qpos].copy())

    def run(
        self,
        law: CPGLaw,
        controller: Controller,
        start: np.ndarray | Running,
        duration: float,
        on_frames: Callable[[np.ndarray, np.ndarray], None] | None = None,
        frame_every: int = 6,
        should_stop: Callable[[], bool] | None = None,
    ) -> Walk:
        """Run episodes from ``start`` (start states (P, nstate) at rest, or episodes under way)
        for at most ``duration`` s under ``controller``; ``on_frames(times (T,), states (T,
        nstate))`` receives episode 0's states every ``frame_every`` physics steps as each
        segment ends (for pose streams). Times count from the start of this run."""
        run0 = start if isinstance(start, Running) else self.at_rest(start)
        states = np.array(run0.states, dtype=np.float64)
        n = len(states)
        dt = self.model.opt.timestep
        cpg = CPGState(run0.cpg.phi.copy(), run0.cpg.r.copy())
        cur = run0.current.copy()
        nseg = int(np.ceil(duration / self.segment - 1e-9))
        xy = np.zeros((n, nseg + 1, 2))
        xy[:, 0] = self._com(states) - self.origin
        yaw = np.zeros((n, nseg + 1))
        yaw[:, 0] = self._yaw(states)
        t_start = states[:, 0].copy()
        times = np.arange(nseg + 1) * self.segment
        finished = np.zeros(n, bool)
        end_time = np.full(n, nseg * self.segment)
        touching = np.zeros(n, bool)
        contacts = np.zeros(n, int)
        self_contact = np.zeros(n, bool)
        diverged = np.zeros(n, bool)
        clock = states[:, 0] - dt
        k_done = nseg
        for k in range(nseg):
            t = k * self.segment
            if isinstance(controller, Observer):
                controller.observe(Running(states, cpg, cur), np.flatnonzero(~finished & ~diverged))
            turn, speed, done = controller.decide(t, xy[:, k], yaw[:, k])
            _finish(done, t, finished, end_time)
            alive = np.flatnonzero(~finished & ~diverged)
            if not len(alive) or (should_stop is not None and should_stop()):
                k_done = k
                break
            st, sens = self._segment(law, turn, speed, alive, states, cpg, cur)
            if on_frames is not None and len(alive) and alive[0] == 0:
                pick = np.arange(frame_every - 1, st.shape[1], frame_every)
                on_frames(st[0, pick, 0] - t_start[0], st[0, pick])
            states[alive] = st[:, -1]
            ck = np.concatenate([clock[alive, None], sens[:, :, CLOCK]], axis=1)
            bad = (np.diff(ck, axis=1) < 0.5 * dt).any(axis=1) | ~np.isfinite(sens).all(axis=(1, 2))
            clock[alive] = sens[:, -1, CLOCK]
            diverged[alive] |= bad
            self_contact[alive] |= (sens[:, :, SELF] > 0).any(axis=1)
            touch = (sens[:, :, OBSTACLE] > 0).any(axis=1)
            contacts[alive] += touch & ~touching[alive]
            touching[alive] = touch
            xy[:, k + 1] = xy[:, k]
            xy[alive, k + 1] = sens[:, -1, COM][:, :2] - self.origin
            yaw[:, k + 1] = yaw[:, k]
            y = self._yaw(states[alive])
            yaw[alive, k + 1] = yaw[alive, k] + (y - yaw[alive, k] + np.pi) % (2 * np.pi) - np.pi
        else:
            done = controller.decide(nseg * self.segment, xy[:, nseg], yaw[:, nseg])[2]
            _finish(done, nseg * self.segment, finished, end_time)
        if k_done < nseg:
            xy[:, k_done + 1 :] = xy[:, k_done : k_done + 1]
            yaw[:, k_done + 1 :] = yaw[:, k_done : k_done + 1]
        return Walk(
            times[: k_done + 1],
            xy[:, : k_done + 1],
            yaw[:, : k_done + 1],
            end_time,
            finished,
            contacts,
            self_contact,
            diverged,
            Running(states, cpg, cur),
        )

    def _segment(
        self,
        law: CPGLaw,
        turn: np.ndarray,
        speed: np.ndarray,
        alive: np.ndarray,
        states: np.ndarray,
        cpg: CPGState,
        cur: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """One segment of the ``alive`` episodes: their CPG (``cpg`` and ``cur`` advanced in
        place) under the inputs, then the physics; (states (A, T, nstate), sensors (A, T, 6))."""
        modes, amp, off, psi = law.cpg_parameters(turn[alive], speed[alive], alive)
        prog = cpg_program(self.net, modes, amp, off, psi)
        sub_state = CPGState(cpg.phi[alive], cpg.r[alive])
        lim, nxt, cur_a = run_segment(
            prog, sub_state, self.cdt, self.seg_control, (cur[alive], self.robot.joint_speed)
        )
        cpg.phi[alive], cpg.r[alive], cur[alive] = nxt.phi, nxt.r, cur_a
        ctrl = np.repeat(lim, self.sub, axis=1)
        return self.pool.rollout(
            self.model,
            self.datas,
            states[alive],
            ctrl,
            nstep=ctrl.shape[1],
            initial_warmstart=np.zeros((len(alive), self.model.nv)),
        )

    def _axis_parts(self) -> tuple[int, int]:
        d = self.datas[0]
        mujoco.mj_setState(self.model, d, self.state0, STATE_SPEC)
        mujoco.mj_kinematics(self.model, d)
        xy = d.xpos[self.part_ids][:, :2]
        dist = np.linalg.norm(xy[:, None] - xy[None], axis=-1)
        i, j = np.unravel_index(int(np.argmax(dist)), dist.shape)
        return int(self.part_ids[min(i, j)]), int(self.part_ids[max(i, j)])

    def _yaw(self, states: np.ndarray) -> np.ndarray:
        d = self.datas[0]
        a, b = self.axis_parts
        out = np.empty(len(states))
        for i, s in enumerate(states):
            mujoco.mj_setState(self.model, d, s, STATE_SPEC)
            mujoco.mj_kinematics(self.model, d)
            v = d.xpos[b] - d.xpos[a]
            out[i] = np.arctan2(v[1], v[0])
        return out

    def _com(self, states: np.ndarray) -> np.ndarray:
        d = self.datas[0]
        out = np.empty((len(states), 2))
        for i, s in enumerate(states):
            mujoco.mj_setState(self.model, d, s, STATE_SPEC)
            mujoco.mj_kinematics(self.model, d)
            mujoco.mj_comPos(self.model, d)
            out[i] = d.subtree_com[self.root][:2]
        return out


def _finish(done: np.ndarray, t: float, finished: np.ndarray, end_time: np.ndarray) -> None:
    """Mark the episodes the controller finished at ``t`` (in place)."""
    done = np.asarray(done, bool)
    end_time[done & ~finished] = t
    finished |= done
