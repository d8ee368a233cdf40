"""MuJoCo models of every robot: they compile, step without warnings, match planner kinematics."""

from __future__ import annotations

import json

import mujoco
import numpy as np
import pytest

from planner.geometry.metamodule import MODULE_MASS_KG, TYPES
from sim.locomotion.robots import ROBOT_NAMES, get_robot, quad6_structure
from sim.model_builder import PhysicsParams, add_metamodule, new_spec

PARAMS = PhysicsParams()


def _step_with_motion(model: mujoco.MjModel, seconds: float) -> mujoco.MjData:
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    phase = np.arange(model.nu)
    while data.time < seconds:
        data.ctrl[:] = 0.6 * np.sin(2 * np.pi * 0.26 * data.time + phase)
        mujoco.mj_step(model, data)
    return data


@pytest.mark.parametrize("name", ROBOT_NAMES)
def test_every_robot_compiles_and_steps_without_warnings(name):
    robot = get_robot(name)
    model = robot.compile(PARAMS)
    assert model.nu == robot.n_joints
    n_modules = len(robot.structure.modules)
    assert model.body_subtreemass[model.body(robot.structure.name + ".root").id] == pytest.approx(
        n_modules * MODULE_MASS_KG, abs=2e-3
    )
    data = _step_with_motion(model, 3.0)
    assert all(w.number == 0 for w in data.warning), [w.number for w in data.warning]
    assert np.isfinite(data.qpos).all()
    # resting on the floor, not sunk into it or flying
    assert 0.03 < data.sensordata[3] < 0.2


@pytest.mark.parametrize("type_name", sorted(TYPES))
def test_metamodule_joint_axes_match_planner_kinematics(type_name):
    robot = get_robot(type_name)
    model = robot.compile(PARAMS)
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    ids = [model.joint(n).id for n in robot.joint_names]
    anchors = data.xanchor[ids] / 0.11
    np.testing.assert_allclose(data.xaxis[ids], TYPES[type_name].axis_dirs, atol=1e-9)
    np.testing.assert_allclose(anchors - anchors[0], TYPES[type_name].axis_points, atol=1e-9)


def test_add_metamodule_prefixes_names_and_two_can_share_a_world():
    spec = new_spec(PARAMS)
    add_metamodule(spec, "a", "SRZ", PARAMS, pos=np.array([0.0, 0.0, 0.5]))
    add_metamodule(spec, "b", "PAR", PARAMS, pos=np.array([0.0, 3.0, 0.5]))
    model = spec.compile()
    assert model.nu == 12
    assert model.actuator("b.M2.j3").id >= 0
    assert model.body("a.M1.A_outer").id >= 0
    data = _step_with_motion(model, 1.0)
    assert all(w.number == 0 for w in data.warning)


def test_servo_limits_are_the_hardware_torques():
    model = get_robot("PER").compile(PARAMS)
    np.testing.assert_allclose(model.actuator_forcerange[:, 1], [7, 5, 7, 7, 5, 7])


def test_quad6_layout_is_six_modules_with_six_oscillators():
    s = quad6_structure()
    assert len(s.modules) == 6
    robot = get_robot("quad6")
    assert robot.joint_names == ["S1.j2", "S2.j2", "FL.j1", "FR.j1", "BL.j1", "BR.j1"]
    # spine joints coupled together, each leg to its end's spine joint
    assert robot.edges == ((0, 1), (0, 2), (0, 3), (1, 4), (1, 5))
    model = robot.compile(PARAMS)
    data = mujoco.MjData(model)
    for _ in range(250):
        mujoco.mj_step(model, data)
    feet = [data.body(f"{leg}.B_outer").xpos[2] for leg in ("FL", "FR", "BL", "BR")]
    spine = data.body("S1.B_inner").xpos[2]
    assert max(feet) < 0.06 < spine  # it stands on its four feet


def test_structure_file(tmp_path):
    path = tmp_path / "two.json"
    path.write_text(
        json.dumps(
            {
                "name": "pair",
                "modules": [
                    {"name": "a", "pos": [0, 0, 0]},
                    {"name": "b", "pos": [0, 1, 0], "actuated": [True, False, True]},
                ],
                "bolts": [[0, 0, 1, 0]],
            }
        )
    )
    robot = get_robot(str(path))
    assert robot.n_joints == 5
    data = _step_with_motion(robot.compile(PARAMS), 1.0)
    assert all(w.number == 0 for w in data.warning)
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"modules": [{"name": "a"}]}))
    with pytest.raises(ValueError, match="pos"):
        get_robot(str(bad))
