"""Batched evaluation against a plain Python step loop, determinism, penalties."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from sim.locomotion.evaluate import STATE_SPEC, EpisodeSpec, Evaluator, fitness_from_sensors
from sim.locomotion.robots import get_robot
from sim.model_builder import PhysicsParams

EPISODE = EpisodeSpec(duration=3.0, settle=1.0)


def _gaits(rng, n, dim, joints):
    return rng.integers(0, 3, (n, joints)), rng.random((n, dim))


@pytest.mark.slow
def test_batched_evaluation_matches_a_plain_step_loop():
    robot = get_robot("SRS")
    rng = np.random.default_rng(11)
    with Evaluator(robot, episode=EPISODE) as ev:
        modes, u = _gaits(rng, 6, ev.layout.dim, robot.n_joints)
        states = ev.initial_states(6, np.random.default_rng(1))
        res = ev.evaluate(modes, u, np.random.default_rng(1))
        ctrl = ev.targets(modes, u, states)
        model = ev.model
        data = mujoco.MjData(model)
        sens = np.empty((6, ev.nstep, model.nsensordata))
        contacts = np.zeros(6, bool)
        seg = ev.seg_control * ev.sub
        for p in range(6):
            mujoco.mj_setState(model, data, states[p], STATE_SPEC)
            for t in range(ev.nstep):
                if t % seg == 0:  # each physics segment starts from a zero warm start
                    data.qacc_warmstart[:] = 0
                data.ctrl[:] = ctrl[p, t]
                mujoco.mj_step(model, data)
                sens[p, t] = data.sensordata
                for c in data.contact[: data.ncon]:
                    if model.geom_bodyid[c.geom1] != 0 and model.geom_bodyid[c.geom2] != 0:
                        contacts[p] = True
        oracle = fitness_from_sensors(sens, model.opt.timestep, EPISODE)
    np.testing.assert_allclose(res.fitness, oracle.fitness, rtol=1e-9, atol=1e-12)
    np.testing.assert_array_equal(res.collided, oracle.collided)
    assert res.collided.any() and not res.collided.all()
    # collided episodes stop at the end of their segment, the others run to the end
    assert (res.steps[~res.collided] == ev.nstep).all()
    assert (res.steps[res.collided] < ev.nstep).any()
    np.testing.assert_allclose(res.speed[~res.collided], oracle.speed[~res.collided], rtol=1e-9)
    # the contact sensor flags exactly the episodes with a module-module contact
    np.testing.assert_array_equal(oracle.collided, contacts)
    assert not oracle.diverged.any()
    assert (res.fitness >= 0).all() and (res.fitness < 1.0).all()  # m/s: plausible speeds


def test_same_gaits_same_fitness_on_one_or_two_threads():
    robot = get_robot("PAR")
    rng = np.random.default_rng(12)
    modes, u = _gaits(rng, 8, 17, 6)
    out = []
    for nthread in (1, 2):
        with Evaluator(robot, episode=EPISODE, nthread=nthread) as ev:
            out.append(ev.evaluate(modes, u).fitness)
            out.append(ev.evaluate(modes, u, np.random.default_rng(3)).fitness)
    np.testing.assert_array_equal(out[0], out[2])
    np.testing.assert_array_equal(out[1], out[3])
    # stopping collided episodes early does not change any fitness
    with Evaluator(robot, episode=EPISODE, early_stop=False) as ev:
        res = ev.evaluate(modes, u)
        np.testing.assert_array_equal(out[0], res.fitness)
        assert (res.steps == ev.nstep).all()


def test_collisions_score_zero():
    robot = get_robot("PER")
    rng = np.random.default_rng(13)
    with Evaluator(robot, episode=EPISODE) as ev:
        modes, u = _gaits(rng, 24, ev.layout.dim, 6)
        u[:, :6] = 1.0  # large amplitudes: many self-collisions
        res = ev.evaluate(modes, u)
    assert res.collided.any() and (~res.collided).any()
    assert (res.fitness[res.collided] == 0).all()
    with Evaluator(robot, episode=EPISODE, early_stop=False) as ev:
        full = ev.evaluate(modes, u)
    np.testing.assert_array_equal(full.collided, res.collided)
    assert (full.speed[full.collided] > 0).any()  # they moved, but score 0


def test_a_diverging_episode_is_detected_scored_zero_and_counted(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # MuJoCo's default handler would log the warning here
    # a far too stiff servo at a far too long step blows up; MuJoCo resets it silently in rollout
    params = PhysicsParams(timestep=0.03, kp=3000.0, armature=0.0, kv=0.0, noload_factor=1e6)
    with Evaluator(get_robot("PER"), params, EpisodeSpec(duration=3.0, settle=1.0)) as ev:
        u = np.random.default_rng(0).random((4, 17))
        u[:, :6] = 1.0
        res = ev.evaluate(np.zeros((4, 6), int), u)
        assert res.diverged.all() and (res.fitness == 0).all()
        assert ev.diverged_total == 4
    assert not (tmp_path / "MUJOCO_LOG.TXT").exists()


def test_fitness_is_net_horizontal_speed_after_settling():
    dt = 0.01
    t = np.arange(300) * dt
    sens = np.zeros((1, 300, 5))
    sens[0, :, 0] = t
    sens[0, :, 1] = np.where(t < 1.0, 5.0, 0.1 * t)  # anything may happen while settling
    sens[0, :, 3] = 0.05 + 0.01 * np.sin(t)  # height changes do not count
    res = fitness_from_sensors(sens, dt, EpisodeSpec(duration=3.0, settle=1.0))
    assert res.fitness[0] == pytest.approx(0.1 * (t[-1] - t[100]) / 2.0)
    sens[0, 200:, 0] -= 1.0  # the clock going backwards means MuJoCo reset a diverged state
    assert fitness_from_sensors(sens, dt, EpisodeSpec(duration=3.0, settle=1.0)).diverged[0]
