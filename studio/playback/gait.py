"""Playback frames of a gait record: one MuJoCo rollout, body poses and joint angles over time.

A thin adapter over sim/: the robot, episode, physics, CPG targets and start states all come from
sim (the same ones the optimiser scored and ``roombots replay`` validates); this steps the model
exactly as the evaluator does and samples what a viewer draws.
Positions are returned in cell units (scene units), quaternions (w, x, y, z).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from planner.geometry.lattice import PITCH_M


@dataclass(frozen=True)
class GaitFrames:
    robot: str
    times: np.ndarray
    """(T,) seconds."""
    bodies: tuple[str, ...]
    """Body names ``<module>.<part>``."""
    kinds: tuple[str, ...]
    """Mesh kind of each body (A_outer, A_inner, B_inner, B_outer)."""
    pos: np.ndarray
    """(T, B, 3) body positions (cells)."""
    wxyz: np.ndarray
    """(T, B, 4) body orientations."""
    joints: np.ndarray
    """(T, J) joint angles (rad)."""
    joint_names: tuple[str, ...]
    speed_cm_s: float
    """Net horizontal speed of the robot's centre of mass after settling, computed as the
    evaluator does (``sim.locomotion.evaluate.fitness_from_sensors``), before the collision
    penalty."""
    collided: bool = False
    """A module–module contact happened (the evaluator scores such an episode 0)."""
    start: int | None = 0
    """Which start was played: k = the k-th of ``roombots replay``'s validation starts, None =
    the unperturbed start the optimiser scored from."""


def gait_frames(record: dict, fps: float = 25.0, start: int | None = 0) -> GaitFrames:
    """Roll the gait ``record`` (a gait file's data) out once, stepping exactly as the evaluator
    does (``mj_step`` with a zero solver warm start at each of its physics segments, the same
    targets), from ``start``: the k-th validation start of ``roombots replay`` (default the
    first, so ``speed_cm_s`` is ``replay``'s first start), or None for the unperturbed one."""
    from sim.locomotion.evaluate import STATE_SPEC, EpisodeSpec, Evaluator, fitness_from_sensors
    from sim.locomotion.gait import gait_from_json
    from sim.locomotion.optimize import VALIDATION_STARTS, validation_rng
    from sim.locomotion.robots import get_robot
    from sim.model_builder import MODULE_PARTS, PhysicsParams

    robot = get_robot(str(record["robot"]))
    episode = EpisodeSpec(**record.get("episode", {}))
    params = PhysicsParams(**record.get("physics", {}))
    modes, u = gait_from_json(record, robot.n_joints, len(robot.edges))
    with Evaluator(robot, params, episode, nthread=1) as ev:
        model = ev.model
        if start is None:
            states = ev.initial_states(1)
        else:
            if not 0 <= start < VALIDATION_STARTS:
                raise ValueError(f"start must be in 0..{VALIDATION_STARTS - 1} or None")
            rng = validation_rng(int(record.get("seed", 0)))
            states = ev.initial_states(VALIDATION_STARTS, rng)[start : start + 1]
        ctrl = ev.targets(modes[None], u[None], states)[0]
        hinge = ev.hinge_qpos
        segment = ev.seg_control * ev.sub
    data = mujoco.MjData(model)
    mujoco.mj_setState(model, data, states[0], STATE_SPEC)
    mujoco.mj_forward(model, data)
    names = []
    ids = []
    for b in range(model.nbody):
        name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) or ""
        kind = name.rsplit(".", 1)[-1]
        if kind in MODULE_PARTS:
            names.append(name)
            ids.append(b)
    ids_a = np.array(ids)
    every = max(1, int(round(1.0 / (fps * model.opt.timestep))))
    times, pos, quat, joints = [], [], [], []
    sens = np.empty((1, ctrl.shape[0], model.nsensordata))
    for t in range(ctrl.shape[0]):
        if t % every == 0:
            times.append(data.time)
            pos.append(data.xpos[ids_a] / PITCH_M)
            quat.append(data.xquat[ids_a].copy())
            joints.append(data.qpos[hinge].copy())
        if t % segment == 0:  # the evaluator runs each physics segment from a zero warm start
            data.qacc_warmstart[:] = 0.0
        data.ctrl[:] = ctrl[t]
        mujoco.mj_step(model, data)
        sens[0, t] = data.sensordata
    res = fitness_from_sensors(sens, model.opt.timestep, episode)
    return GaitFrames(
        robot=str(record["robot"]),
        times=np.array(times),
        bodies=tuple(names),
        kinds=tuple(n.rsplit(".", 1)[-1] for n in names),
        pos=np.array(pos),
        wxyz=np.array(quat),
        joints=np.array(joints),
        joint_names=tuple(robot.joint_names),
        speed_cm_s=float(res.speed[0] * 100.0),
        collided=bool(res.collided[0]),
        start=start,
    )
