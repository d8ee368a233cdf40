"""MuJoCo's warnings never land in a MUJOCO_LOG.TXT in the working directory, and a gait with a
non-finite parameter is refused before it feeds NaN servo targets to the physics."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

import sim  # noqa: F401 - importing sim is what turns the log file off
from sim.locomotion.evaluate import EpisodeSpec, Evaluator
from sim.locomotion.optimize import validation_rng
from sim.locomotion.robots import get_robot

BADCTRL = mujoco.mjtWarning.mjWARN_BADCTRL
HINGE = """<mujoco><worldbody><body><joint name="j" type="hinge"/><geom size=".1"/></body>
</worldbody><actuator><position joint="j"/></actuator></mujoco>"""


def test_a_warning_is_counted_but_leaves_no_log_file_in_the_cwd(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    model = mujoco.MjModel.from_xml_string(HINGE)
    data = mujoco.MjData(model)
    data.ctrl[0] = np.nan
    mujoco.mj_step(model, data)
    assert data.warning[BADCTRL].number == 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("bad", [np.nan, np.inf])
def test_a_gait_with_a_non_finite_parameter_is_refused_before_any_step(bad, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    robot = get_robot("PER")
    with Evaluator(robot, episode=EpisodeSpec(duration=1.5, settle=0.5)) as ev:
        u = np.full(ev.layout.dim, 0.5)
        u[robot.n_joints] = bad  # an offset X: inf wraps to NaN
        with pytest.raises(ValueError, match=r"u: gait parameters must be finite.*\[0, 6\]"):
            ev.validate(np.zeros(robot.n_joints, int), u, validation_rng(0), starts=10)
        with pytest.raises(ValueError, match="u: gait parameters must be finite"):
            ev.targets(np.zeros((1, robot.n_joints), int), u[None], ev.initial_states(1))
    assert list(tmp_path.iterdir()) == []


def test_the_same_gait_with_finite_parameters_steps_without_a_warning():
    robot = get_robot("PER")
    with Evaluator(robot, episode=EpisodeSpec(duration=1.5, settle=0.5)) as ev:
        u = np.full(ev.layout.dim, 0.5)
        modes = np.zeros((1, robot.n_joints), int)
        states = ev.initial_states(1)
        ctrl = ev.targets(modes, u[None], states)[0]
        model = ev.model
        data = mujoco.MjData(model)
        mujoco.mj_setState(model, data, states[0], mujoco.mjtState.mjSTATE_FULLPHYSICS)
        for t in range(ctrl.shape[0]):
            data.ctrl[:] = ctrl[t]
            mujoco.mj_step(model, data)
    assert np.isfinite(ctrl).all()
    assert all(data.warning[w].number == 0 for w in range(len(data.warning)))
