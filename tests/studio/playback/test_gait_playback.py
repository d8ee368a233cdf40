"""Gait playback steps exactly as the evaluator: its speed is replay's."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from sim.locomotion.evaluate import EpisodeSpec, Evaluator
from sim.locomotion.gait import gait_to_json
from sim.locomotion.optimize import replay
from sim.locomotion.robots import get_robot
from sim.model_builder import PhysicsParams
from studio.playback.gait import gait_frames

EPISODE = EpisodeSpec(duration=3.0, settle=1.0)


def _record(robot_name: str, seed: int) -> dict:
    robot = get_robot(robot_name)
    rng = np.random.default_rng(seed)
    dim = 2 * robot.n_joints + len(robot.edges)
    u = rng.random(dim)
    u[: robot.n_joints] *= 0.4  # moderate amplitudes: the episode should not self-collide
    modes = np.zeros(robot.n_joints, int)  # all oscillating
    modes[1] = 1  # one rotating joint: the rotation output is played too
    return {
        "robot": robot_name,
        "seed": seed,
        "episode": dataclasses.asdict(EPISODE),
        "physics": dataclasses.asdict(PhysicsParams()),
        **gait_to_json(robot.joint_names, robot.edges, modes, u),
    }


@pytest.mark.parametrize("robot_name", ["SRS", "quad6"])
def test_playback_speed_is_replays_and_the_evaluators(robot_name):
    record = _record(robot_name, 4)
    val = replay(record, nthread=2)
    for k in (0, 4):
        frames = gait_frames(record, start=k)
        assert not frames.collided
        assert frames.speed_cm_s > 0.1  # it moves, so the comparison means something
        assert frames.speed_cm_s == pytest.approx(val["starts_cm_s"][k], rel=1e-9, abs=1e-12)
    # the unperturbed start is the optimiser's score
    robot = get_robot(robot_name)
    modes = np.array([0 if j["mode"] == "oscillation" else 1 for j in record["joints"]])
    with Evaluator(robot, episode=EPISODE) as ev:
        fit = ev.evaluate(modes[None], np.array(record["u"])[None]).fitness[0] * 100.0
    nominal = gait_frames(record, start=None)
    assert nominal.speed_cm_s == pytest.approx(fit, rel=1e-9, abs=1e-12)
    assert nominal.start is None
    # frames: 25 per second, one pose per body, the joints' angles
    assert nominal.times.shape[0] == pytest.approx(EPISODE.duration * 25, abs=1)
    assert nominal.pos.shape[1] == len(nominal.bodies) == nominal.wxyz.shape[1]
    assert nominal.joints.shape[1] == robot.n_joints
    # perturbed starts give (slightly) different motions: the start really is the replay's
    assert not np.array_equal(frames.joints, nominal.joints)


def test_playback_refuses_a_start_replay_does_not_have():
    with pytest.raises(ValueError):
        gait_frames(_record("SRS", 4), start=10)
