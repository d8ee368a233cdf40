"""The MuJoCo world's parts: the start checks it shares with the lattice world, a motion's
servo path, and its result's JSON."""

from __future__ import annotations

import pathlib

import numpy as np
import pytest

from planner.control.messages import Move
from planner.geometry.kinematics import FOOT
from planner.io.formats import load_json_file, recipe_from_json
from planner.navigation.moves import MetamoduleState
from planner.worlds.grid import world_grid
from planner.worlds.lattice import LatticeWorld
from planner.worlds.starts import standing_pose
from sim.assembly.motion import Motion, Paths
from sim.assembly.params import AssemblyPhysics
from sim.assembly.results import MujocoAssemblyResult
from sim.assembly.stepping import step_times
from sim.assembly.world import MujocoWorld

GOLDEN = pathlib.Path(__file__).resolve().parents[2] / "golden" / "traces"


@pytest.fixture(scope="module")
def recipe():
    return recipe_from_json(load_json_file(GOLDEN / "recipe-cube16-SRZ.json"))


def _standing(cell) -> MetamoduleState:
    cfg, rot = standing_pose("SRZ")
    return MetamoduleState("SRZ", cfg, FOOT, rot, cell)


def _refusal(make) -> str:
    with pytest.raises(ValueError) as err:
        make()
    return str(err.value)


@pytest.mark.parametrize(
    ("starts", "why"),
    [
        ([(-12, 0, 0), (-12, 0, 0)], "both start in cell"),
        ([(-12, 0, 0), (-12, 0, 1)], "both start in cell"),
        ([(-12, 0, 1)], "does not start on a connector"),
    ],
)
def test_both_worlds_refuse_the_same_starts_alike(recipe, starts, why):
    states = [_standing(c) for c in starts]
    rng = np.random.default_rng

    def lattice():
        LatticeWorld(recipe, states, "reserve", world_grid(recipe, states), rng(0))

    lat = _refusal(lattice)
    muj = _refusal(lambda: MujocoWorld(recipe, states, "reserve", rng(0)))
    assert why in lat
    assert lat == muj


def _motion(duration: float, time_scale: float = 1.0) -> Motion:
    s = _standing((0, 0, 0))
    move = Move(0, "turn", np.zeros((0, 3)), duration, s, np.zeros(3))
    return Motion.begin(move, np.zeros(6), np.full(6, 2.0), now=10.0, time_scale=time_scale)


def test_a_motion_goes_and_comes_back_along_its_path():
    mo = _motion(4.0)
    assert mo.t_start == 10.0 and mo.t_end == 14.0
    np.testing.assert_allclose(mo.servo_targets(11.0), 0.5)
    np.testing.assert_allclose(mo.servo_targets(20.0), 2.0)  # holds the target after the end
    mo.reverse(12.0, "collision")  # half way: back in half the time
    assert (mo.phase, mo.why, mo.s_from, mo.t_end) == ("back", "collision", 0.5, 14.0)
    np.testing.assert_allclose(mo.servo_targets(13.0), 0.5)
    np.testing.assert_allclose(mo.servo_targets(15.0), 0.0)
    np.testing.assert_allclose(mo.target, 2.0)


def test_a_slower_path_scales_the_motion_and_bad_scales_are_refused():
    mo = _motion(4.0, time_scale=1.5)
    assert mo.t_end == 16.0
    np.testing.assert_allclose(mo.servo_targets(13.0), 1.0)
    for bad in (0.0, -1.0, float("nan")):
        with pytest.raises(ValueError, match="path_time_scale"):
            AssemblyPhysics(path_time_scale=bad)
    with pytest.raises(ValueError, match="placement_settle_s"):
        AssemblyPhysics(placement_settle_s=-0.1)


def test_the_mujoco_result_is_the_lattice_result_and_the_physics_figures():
    r = MujocoAssemblyResult(
        success=True,
        moves_total=3,
        moves_per_metamodule=[3],
        collisions=0,
        deadlock=False,
        sim_time_s=1.23456,
        wall_time_s=0.5,
        seeds_filled=1,
        physics_time_s=1.23456,
        real_time_factor=2.469,
        max_weld_error_mm=0.1234,
    )
    out = r.as_json(with_trace=True)
    assert list(out)[:8] == [
        "success",
        "moves_total",
        "moves_per_metamodule",
        "collisions",
        "deadlock",
        "sim_time_s",
        "wall_time_s",
        "seeds_filled",
    ]
    assert list(out)[8:] == [
        "physics_time_s",
        "real_time_factor",
        "max_weld_error_mm",
        "failed_latches",
        "servo_failures",
        "failure",
        "placement_error_mm",
        "physics_wall_s",
        "starts",
        "trace",
        "collision_log",
        "events",
    ]
    assert out["sim_time_s"] == 1.235 and out["real_time_factor"] == 2.47


def test_a_held_motion_waits_for_a_lagging_joint():
    move = Move(0, "turn", np.zeros((0, 3)), 2.0, _standing((0, 0, 0)), np.zeros(3))
    a0, delta = np.zeros(6), np.full(6, 1.0)
    offset = np.array([0.01, 0, 0, 0, 0, 0])  # joint 1 stands 0.01 rad off its target
    mo = Motion.begin(move, a0, delta, 0.0, a0 + offset)
    assert mo.lag(a0 + offset, 0.0) == pytest.approx(0.0)  # its standing offset is no lag
    assert mo.lag(a0 + offset, 1.0) == pytest.approx(0.5)  # halfway: every joint 0.5 behind
    mo.hold(0.25)
    assert mo.held == 0.25 and mo.t_end == pytest.approx(2.25)
    np.testing.assert_allclose(mo.servo_targets(1.25), np.full(6, 0.5))  # as at 1.0 unheld


def test_paths_give_each_motion_its_servo_targets_bit_for_bit():
    going = _motion(4.0)
    back = _motion(3.0)
    back.reverse(11.3, "collision")
    acts = [np.arange(6), np.arange(6, 12)]
    paths = Paths.of([going, back], acts)
    times = np.array([10.0, 10.004, 11.7, 13.999, 14.2])
    got = paths.targets(times)
    assert got.shape == (5, 12) and paths.acts.tolist() == list(range(12))
    for k, t in enumerate(times):
        assert got[k, :6].tolist() == going.servo_targets(float(t)).tolist()
        assert got[k, 6:].tolist() == back.servo_targets(float(t)).tolist()


def test_step_times_follow_the_clock_and_stop_short_of_an_event():
    assert step_times(1.0, 0.004, 5, lambda t: False) == [1.0, 1.004, 1.008, 1.012, 1.016]
    t = 1.0
    for _ in range(3):
        t += 0.004
    assert step_times(1.0, 0.004, 5, lambda s: s >= t) == [1.0, 1.004, 1.008]
    assert step_times(1.0, 0.004, 5, lambda s: True) == [1.0]  # at least the step under way
