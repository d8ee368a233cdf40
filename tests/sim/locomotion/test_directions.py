"""Walking directions: mirrored gaits, the direction search, the file field and the direction
navigator's choice (MuJoCo for the walking ones; a few seconds of CPU each)."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import jsonschema
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.floor_nav import FloorMap, open_floor
from sim.locomotion.gait import Layout
from sim.locomotion.robots import get_robot
from sim.locomotion.steering.direction_nav import DirectionNavigator, Directions
from sim.locomotion.steering.direction_set import keep
from sim.locomotion.steering.directions import (
    DirectionGait,
    DirectionSearch,
    GaitChoice,
    measure_gaits,
    search_direction,
)
from sim.locomotion.steering.measure import ConstantInputs
from sim.locomotion.steering.mirror import (
    AXIS_PARTS,
    QUAD6_MIRRORS,
    joint_mirror,
    mirror_base,
)
from sim.locomotion.steering.navigate import NavParams, navigate
from sim.locomotion.steering.optimize import law_from_record
from sim.locomotion.steering.record import check_steering, straight_speed
from sim.locomotion.steering.world import WalkWorld
from sim.model_builder import PhysicsParams

ROOT = Path(__file__).resolve().parents[3]
SCHEMA = json.loads((ROOT / "planner" / "io" / "schemas" / "steering.schema.json").read_text())
QUAD6 = json.loads((ROOT / "web_assets" / "gaits" / "Quad6.json").read_text())
FORWARD = json.loads((ROOT / "tests" / "golden" / "quad6_walk_0deg.json").read_text())
"""A Quad6 gait the direction search found to walk along its spine."""


@pytest.fixture(scope="module")
def world():
    robot = get_robot("quad6")
    with WalkWorld(robot, PhysicsParams(**QUAD6["physics"]), nthread=1) as w:
        yield w


@pytest.fixture(scope="module")
def maps(world):
    names = world.robot.joint_names
    return {k: joint_mirror(names, world.model, m) for k, m in QUAD6_MIRRORS.items()}


def _base():
    law = law_from_record(QUAD6, get_robot("quad6"))
    return law.modes, (law.amplitude, law.offset, law.psi)


def test_quad6s_mirrors_swap_the_legs_and_turn_the_angles_round(maps, world):
    names = world.robot.joint_names
    perm, sign = maps["front-back"]
    assert [names[j] for j in perm] == ["S2.j2", "S1.j2", "BL.j1", "BR.j1", "FL.j1", "FR.j1"]
    perm, sign = maps["left-right"]
    assert [names[j] for j in perm] == ["S1.j2", "S2.j2", "FR.j1", "FL.j1", "BR.j1", "BL.j1"]
    assert (sign == -1).all()  # every axis is its image's reflection: angles change sign


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 2**31 - 1), st.sampled_from(sorted(QUAD6_MIRRORS)))
def test_a_gait_mirrored_twice_is_itself(maps, world, seed, name):
    rng = np.random.default_rng(seed)
    base = (rng.uniform(0, 3, 6), rng.uniform(-3, 3, 6), rng.uniform(-math.pi, math.pi, 5))
    perm, sign = maps[name]
    twice = mirror_base(
        world.robot.edges, perm, sign, mirror_base(world.robot.edges, perm, sign, base)
    )
    np.testing.assert_allclose(twice[0], base[0])
    np.testing.assert_allclose(twice[1], base[1])
    wrapped = (twice[2] - base[2] + math.pi) % (2 * math.pi) - math.pi
    np.testing.assert_allclose(wrapped, 0.0, atol=1e-12)


def test_a_choice_of_one_gait_gives_the_steering_laws_parameters_at_turn_zero():
    law = law_from_record(QUAD6, get_robot("quad6"))
    choice = GaitChoice.of(law.modes, [(law.amplitude, law.offset, law.psi)])
    speed = np.array([1.0, 0.5, 0.0])
    want = law.cpg_parameters(np.zeros(3), speed)
    got = choice.cpg_parameters(np.zeros(3), speed)
    for a, b in zip(want, got, strict=True):
        np.testing.assert_array_equal(a, b)


def test_the_left_right_mirror_of_a_quad6_gait_walks_the_mirrored_course(maps, world):
    modes, _ = _base()
    amp, off, psi = Layout(6, 5).decode(np.array(FORWARD["u"])[None])
    base = (amp[0], off[0], psi[0])
    world.use_axis(AXIS_PARTS["quad6"])
    perm, sign = maps["left-right"]
    mirrored = mirror_base(world.robot.edges, perm, sign, base)
    g, m = measure_gaits(
        world, modes, [base, mirrored], ["file", "mirror"], np.random.default_rng(3), starts=2
    )
    world.use_axis(None)
    assert g.speed_m_s > 0.1 and m.speed_m_s > 0.1
    assert 5 < math.degrees(g.course_offset_rad) < 30  # it walks a little left of the spine ...
    # ... and its mirror image as far right
    assert abs(math.degrees(g.course_offset_rad + m.course_offset_rad)) < 5


def test_the_direction_search_is_the_same_for_the_same_seed(world):
    modes, base = _base()
    world.use_axis(AXIS_PARTS["quad6"])
    opts = DirectionSearch(seed=4, popsize=4, generations=2)
    a = search_direction(world, modes, base, 0.0, opts)
    b = search_direction(world, modes, base, 0.0, opts)
    world.use_axis(None)
    assert a[1]["history"] == b[1]["history"]
    for x, y in zip(a[0], b[0], strict=True):
        np.testing.assert_array_equal(x, y)


def _gait(origin, deg, speed, spread_deg=5.0, bad=0):
    z = np.zeros(1)
    return DirectionGait(
        (z, z, z), math.radians(deg), speed, 0.0, math.radians(spread_deg), bad, origin
    )


def test_the_file_keeps_the_files_gait_first_and_drops_slow_unsteady_and_near_ones():
    gaits = [
        _gait("file", -95, 0.12),
        _gait("a", 10, 0.15),
        _gait("b", 20, 0.14),  # within 20 deg of a faster one
        _gait("c", 100, 0.05),  # under 0.6 x the fastest
        _gait("d", 170, 0.13, spread_deg=40),  # unsteady
        _gait("e", -170, 0.13, bad=1),  # self contact
        _gait("f", 95, 0.11),
    ]
    assert [g.origin for g in keep(gaits)] == ["file", "a", "f"]


def _directions_record(gaits):
    rec = copy.deepcopy(QUAD6)
    layout = Layout(6, 5)
    rec["steering"]["directions"] = {
        "axis_parts": list(AXIS_PARTS["quad6"]),
        "gaits": [
            {
                "origin": o,
                "u": [float(v) for v in layout.encode(*b)[0]],
                "course_offset_rad": off,
                "speed_m_s": 0.12,
                "turn_rate_rad_s": 0.0,
            }
            for o, b, off in gaits
        ],
    }
    return rec


def test_walking_directions_are_checked_and_meet_the_schema():
    _, base = _base()
    rec = _directions_record([("file", base, -1.6)])
    st_ = check_steering(rec, 6, 5)
    jsonschema.validate(st_, SCHEMA)
    assert straight_speed(st_) == max(0.12, straight_speed(QUAD6["steering"]))
    bad = copy.deepcopy(rec)
    bad["steering"]["directions"]["gaits"][0]["u"] = [0.5] * 10
    with pytest.raises(ValueError, match=r"directions.gaits\[0\].u: must be a list of 17"):
        check_steering(bad, 6, 5)
    bad = copy.deepcopy(rec)
    bad["steering"]["directions"]["gaits"][0]["u"][0] = 1.5
    with pytest.raises(ValueError, match="amplitudes"):
        check_steering(bad, 6, 5)
    bad = copy.deepcopy(rec)
    bad["steering"]["directions"]["speed"] = 1
    with pytest.raises(ValueError, match="directions: unknown key 'speed'"):
        check_steering(bad, 6, 5)
    bad = copy.deepcopy(rec)
    bad["steering"]["directions"]["axis_parts"] = ["S1.A_outer"]
    with pytest.raises(ValueError, match="axis_parts"):
        check_steering(bad, 6, 5)


def test_the_navigator_walks_the_gait_whose_course_points_at_the_look_ahead_point():
    fmap = FloorMap.build(open_floor([(2.0, 0.0)]), 0.3)
    z = np.zeros((2, 1))
    dirs = Directions(
        GaitChoice(np.zeros(1, int), z, z, np.zeros((2, 0))),
        np.array([0.0, math.pi]),
        np.array([0.1, 0.1]),
        ("a", "b"),
    )
    nav = DirectionNavigator(
        fmap,
        np.array([[2.0, 0.0]]),
        np.zeros(2),
        np.zeros(2),
        np.zeros(2),
        0.25,
        4.0,
        directions=dirs,
    )
    nav.yaws.append(np.array([math.pi]))  # the body faces away: gait 1 walks toward +x
    assert nav.steer(0, 0.0, (0.0, 0.0), (0.3, 0.0), 2.0) == 1.0
    nav.yaws.append(np.array([0.0]))  # turned round, but the gait is held one period
    assert nav.steer(0, 1.0, (0.0, 0.0), (0.3, 0.0), 2.0) == 1.0
    nav.yaws.extend([np.array([0.0])] * 20)
    assert nav.steer(0, 5.0, (0.0, 0.0), (0.3, 0.0), 2.0) == 0.0
    assert nav.switches[0] == 1


def test_a_choice_of_the_files_gait_walks_as_the_steering_law_goes_straight(world):
    """Oracle: the same physics, step for step, through GaitChoice as through SteeringLaw."""
    modes, base = _base()
    law = law_from_record(QUAD6, world.robot)
    start = world.start_states(1, np.random.default_rng(2))
    straight = world.run(law, ConstantInputs(np.zeros(1), np.ones(1)), start, 4.0)
    choice = GaitChoice.of(modes, [base])
    again = world.run(choice, ConstantInputs(np.zeros(1), np.ones(1)), start, 4.0)
    np.testing.assert_array_equal(straight.xy, again.xy)


def test_navigate_walks_a_files_directions_on_its_heading_axis(world):
    _, base = _base()
    rec = _directions_record([("file", base, -1.6)])
    law = law_from_record(rec, world.robot)
    res = navigate(
        world,
        law,
        rec["steering"],
        open_floor([(0.0, 3.0)]),
        np.array([[-0.3, 3.0]]),
        np.random.default_rng(2),
        NavParams(max_time_s=6.0, controller="feedback"),
    )
    ids = tuple(world.model.body(n).id for n in AXIS_PARTS["quad6"])
    assert world.axis_parts == ids
    world.use_axis(None)
    assert world.axis_parts != ids
    assert res[0].path_length_m > 0.2 and not res[0].reached
    off = NavParams(max_time_s=6.0, directions=False, controller="feedback")
    navigate(
        world, law, rec["steering"], open_floor([(0.0, 3.0)]), np.array([[-0.3, 3.0]]), None, off
    )
    assert world.axis_parts == world.default_axis


def test_no_steady_gait_keeps_nothing():
    assert keep([_gait("file", 0, 0.1, bad=1), _gait("a", 90, 0.1, spread_deg=45)]) == []


def test_a_heading_axis_of_parts_the_robot_lacks_is_refused_naming_the_field(tmp_path):
    from sim.locomotion.steering.record import check_axis_parts, read_steerable

    robot = get_robot("quad6")
    _, base = _base()
    rec = _directions_record([("file", base, -1.6)])
    check_axis_parts(rec["steering"], robot.part_names)
    rec["steering"]["directions"]["axis_parts"] = ["S1.A_outer", "S9.A_outer"]
    with pytest.raises(ValueError, match=r"steering.directions.axis_parts: 'S9.A_outer'"):
        check_axis_parts(rec["steering"], robot.part_names)
    path = tmp_path / "Quad6.json"
    path.write_text(json.dumps(rec))
    with pytest.raises(ValueError, match=f"{path}: steering.directions.axis_parts"):
        read_steerable(str(path))
