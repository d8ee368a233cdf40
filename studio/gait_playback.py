"""Playback frames of a gait record: one MuJoCo rollout, body poses and joint angles over time.

A thin adapter over sim/: the robot, episode, physics and CPG targets all come from sim (the
same ones the optimiser scored); this only steps the model and samples what a viewer draws.
Positions are returned in cell units (scene units), quaternions (w, x, y, z).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from planner.lattice import PITCH_M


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
    """Net horizontal speed of the robot's centre over the rollout (after settling)."""


def gait_frames(record: dict, fps: float = 25.0) -> GaitFrames:
    """Roll the gait ``record`` (a gait file's data) out once from the nominal start."""
    from sim.evaluate import STATE_SPEC, EpisodeSpec, Evaluator
    from sim.gait import gait_from_json
    from sim.model_builder import MODULE_PARTS, PhysicsParams
    from sim.robots import get_robot

    robot = get_robot(str(record["robot"]))
    episode = EpisodeSpec(**record.get("episode", {}))
    params = PhysicsParams(**record.get("physics", {}))
    modes, u = gait_from_json(record, robot.n_joints, len(robot.edges))
    with Evaluator(robot, params, episode, nthread=1) as ev:
        model = ev.model
        states = ev.initial_states(1)
        ctrl = ev.targets(modes[None], u[None], states)[0]
        hinge = ev.hinge_qpos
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
    times, pos, quat, joints, com = [], [], [], [], []
    for t in range(ctrl.shape[0]):
        if t % every == 0:
            times.append(data.time)
            pos.append(data.xpos[ids_a] / PITCH_M)
            quat.append(data.xquat[ids_a].copy())
            joints.append(data.qpos[hinge].copy())
            com.append(data.xpos[ids_a].mean(axis=0))
        data.ctrl[:] = ctrl[t]
        mujoco.mj_step(model, data)
    com_a = np.array(com)
    i0 = int(np.searchsorted(np.array(times), episode.settle))
    span = max(times[-1] - times[min(i0, len(times) - 1)], 1e-9)
    speed = float(np.linalg.norm(com_a[-1, :2] - com_a[min(i0, len(com_a) - 1), :2]) / span)
    return GaitFrames(
        robot=str(record["robot"]),
        times=np.array(times),
        bodies=tuple(names),
        kinds=tuple(n.rsplit(".", 1)[-1] for n in names),
        pos=np.array(pos),
        wxyz=np.array(quat),
        joints=np.array(joints),
        joint_names=tuple(robot.joint_names),
        speed_cm_s=speed * 100.0,
    )
