"""Steerable gaits and navigation: the shipped gait files, the turn input's sign, reaching a
target in open space and round a wall (MuJoCo; a few seconds of CPU each)."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest

from planner.floor_nav import NavError, obstacles_from_json, open_floor
from sim.locomotion.robots import get_robot
from sim.locomotion.steering.measure import measure, warm_up
from sim.locomotion.steering.navigate import NavParams, navigate, turn_for
from sim.locomotion.steering.optimize import law_from_record
from sim.locomotion.steering.record import check_steering
from sim.locomotion.steering.world import WalkWorld

ROOT = Path(__file__).resolve().parents[3]
GAITS = ROOT / "web_assets" / "gaits"
SCHEMA = json.loads((ROOT / "planner" / "io" / "schemas" / "steering.schema.json").read_text())
WALKERS = ("PER", "PAR", "SRS", "SRZ", "Quad6")
WALL = {
    "format": "roombots-obstacles",
    "version": 1,
    "bounds_m": [-2, -2, 3, 2],
    "boxes": [{"min_m": [0.7, -0.5], "max_m": [0.8, 0.5]}],
}


def _gait(name: str) -> dict:
    return json.loads((GAITS / f"{name}.json").read_text())


@pytest.mark.parametrize("name", WALKERS)
def test_every_shipped_gait_is_steerable_and_meets_the_schema(name):
    rec = _gait(name)
    robot = get_robot(rec["robot"])
    st = check_steering(rec, robot.n_joints)
    jsonschema.validate(st, SCHEMA)
    full = [e for e in st["map"] if e["speed"] == 1]
    assert {e["turn"] for e in full} == {-1.0, -0.5, 0.0, 0.5, 1.0}


def test_the_golden_steering_object_meets_the_schema():
    golden = json.loads((ROOT / "tests" / "golden" / "steering_v1.json").read_text())
    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    jsonschema.validate(golden, SCHEMA)
    n = len(golden["offset_bias_rad"])
    assert check_steering({"steering": golden}, n) == golden
    with pytest.raises(ValueError, match="offset_bias_rad"):
        check_steering({"steering": golden}, n + 1)


def test_the_turn_rate_changes_sign_with_the_turn_input():
    rec = _gait("PAR")
    robot = get_robot(rec["robot"])
    law = law_from_record(rec, robot)
    with WalkWorld(robot, nthread=1) as w:
        pool = warm_up(w, law, w.start_states(2, np.random.default_rng(3)))
        start = pool.take(np.array([0, 1, 0, 1]))
        m = measure(w, law, np.array([-1.0, -1.0, 1.0, 1.0]), np.ones(4), start, 12.0)
    assert not m.bad.any()
    assert m.turn_rate[:2].max() < 0 < m.turn_rate[2:].min(), m.turn_rate


def test_the_controller_inverts_a_map_that_is_not_monotonic():
    turns = np.array([-1.0, -0.5, 0.0, 0.5, 1.0])
    rates = np.array([-0.2, -0.3, 0.0, 0.3, 0.2])
    assert turn_for(turns, rates, 0.0) == 0.0
    assert turn_for(turns, rates, 1.0) == pytest.approx(0.5)
    assert turn_for(turns, rates, -0.15) == pytest.approx(-0.25)


def test_a_target_in_open_space_is_reached_from_most_starts():
    """Three perturbed starts (one seed). Not every target is this kind: from the same starts
    SRZ reaches (1, 0) m once and (0, 1) m once of three (bench/bench_navigate.py has the
    rates)."""
    rec = _gait("SRZ")
    robot = get_robot(rec["robot"])
    targets = np.array([[-1.0, 0.0]] * 3)
    with WalkWorld(robot, nthread=1) as w:
        res = navigate(
            w,
            law_from_record(rec, robot),
            rec["steering"],
            open_floor([(-1.0, 0.0)]),
            targets,
            np.random.default_rng(0),
            NavParams(max_time_s=80),
        )
    assert sum(r.reached for r in res) >= 2, res
    assert all(r.final_error_m < 0.3 and r.collisions == 0 and not r.diverged for r in res)


def test_a_wall_in_the_way_is_walked_round():
    rec = _gait("SRZ")
    robot = get_robot(rec["robot"])
    wall = obstacles_from_json(WALL)
    with WalkWorld(robot, obstacles=wall, nthread=1) as w:
        res = navigate(
            w,
            law_from_record(rec, robot),
            rec["steering"],
            wall,
            np.array([[1.5, 0.0]]),
            np.random.default_rng(0),
            NavParams(max_time_s=100),
        )[0]
    assert res.planned_length_m > 1.8  # round the wall's end, not through it
    assert res.reached and res.final_error_m <= 0.15, res


def test_a_target_inside_an_obstacle_is_refused_before_anything_runs():
    rec = _gait("SRZ")
    robot = get_robot(rec["robot"])
    wall = obstacles_from_json(WALL)
    with (
        WalkWorld(robot, obstacles=wall, nthread=1) as w,
        pytest.raises(NavError, match=r"inside obstacle boxes\[0\]"),
    ):
        navigate(
            w,
            law_from_record(rec, robot),
            rec["steering"],
            wall,
            np.array([[0.75, 0.0]]),
            None,
        )


def _walk_past(params: NavParams) -> tuple[list[float], list[bool]]:
    """Speeds and finished flags of a navigator whose robot stops 0.05 m short of its target
    and coasts on to 0.3 m past it."""
    from planner.floor_nav import FloorMap
    from sim.locomotion.steering.navigator import Navigator

    fmap = FloorMap.build(open_floor([(1.0, 0.0)]), 0.2)
    nav = Navigator(
        fmap,
        np.array([[1.0, 0.0]]),
        np.array([-1.0, 1.0]),
        np.array([-0.1, 0.1]),
        np.zeros(2),
        0.25,
        4.0,
        params,
    )
    speeds, done = [], []
    for k in range(12):
        x = 0.5 if k == 0 else (0.95 if k == 1 else 1.3)
        _, v, d = nav.decide(0.25 * k, np.array([[x, 0.0]]), np.zeros(1))
        speeds.append(float(v[0]))
        done.append(bool(d[0]))
    return speeds, done


def test_a_robot_at_rest_past_its_target_walks_on_again():
    speeds, done = _walk_past(NavParams(retries=0))
    assert speeds[1] == 0.0 and done[-1] and not any(speeds[1:])
    speeds, done = _walk_past(NavParams(retries=1))
    assert speeds[1] == 0.0 and not any(done)
    assert speeds[8] == 1.0  # at rest for settle_s, 0.3 m off: the gait starts again
