"""The predictive navigator: its model predicts the world exactly from the same state, and
Quad6's shipped gait, which names it, reaches targets in the open and round a wall."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

from planner.floor_nav import Box, NavError, Obstacles, open_floor
from sim.locomotion.robots import get_robot
from sim.locomotion.steering.navigate import NavParams, PredictiveParams, navigate
from sim.locomotion.steering.optimize import law_from_record
from sim.locomotion.steering.record import check_steering
from sim.locomotion.steering.world import WalkWorld
from sim.model_builder import PhysicsParams

ROOT = Path(__file__).resolve().parents[3]
QUAD6 = json.loads((ROOT / "web_assets" / "gaits" / "Quad6.json").read_text())
ROBOT = get_robot(QUAD6["robot"])
LAW = law_from_record(QUAD6, ROBOT)
PHYSICS = PhysicsParams(**QUAD6.get("physics", {}))


class _Held:
    def __init__(self, turn: float, n: int) -> None:
        self.turn = np.full(n, turn)

    def decide(self, t, xy, yaw):
        return self.turn, np.ones(len(self.turn)), np.zeros(len(self.turn), bool)


def test_the_twin_predicts_what_the_world_then_does():
    with WalkWorld(ROBOT, PHYSICS, nthread=2) as world, world.twin() as model:
        start = world.start_states(3, np.random.default_rng(0))
        walked = world.run(LAW, _Held(0.5, 3), start, 2.0)
        ahead = world.run(LAW, _Held(-0.5, 3), walked.end, 1.5)
        predicted = model.run(LAW, _Held(-0.5, 3), walked.end, 1.5)
    assert np.array_equal(ahead.xy, predicted.xy)
    assert np.array_equal(ahead.end.states, predicted.end.states)
    assert np.abs(ahead.xy[:, -1] - ahead.xy[:, 0]).max() > 0.05  # it walked


def _walk(obstacles: Obstacles, targets: np.ndarray, seed: int, **kw):
    with WalkWorld(ROBOT, PHYSICS, obstacles, nthread=2) as world:
        return navigate(
            world,
            LAW,
            QUAD6["steering"],
            obstacles,
            targets,
            np.random.default_rng(seed),
            NavParams(**{"max_time_s": 60.0, **kw}),
        )


def test_quad6_reaches_targets_in_the_open_from_several_seeds():
    assert QUAD6["steering"]["controller"] == "predictive"
    targets = np.array([[1.2, 0.0], [-0.6, 1.0]])
    for seed in (0, 1):
        res = _walk(open_floor([tuple(t) for t in targets]), targets, seed)
        assert all(r.reached and r.collisions == 0 for r in res), res
        assert all(r.time_s < 40 for r in res), res


def test_quad6_walks_round_a_wall():
    wall = Obstacles((-2.0, -2.0, 3.0, 2.0), (Box((0.7, -0.5), (0.8, 0.5)),), "wall")
    res = _walk(wall, np.array([[1.5, 0.0]]), 0)[0]
    assert res.planned_length_m > 1.8  # round the wall's end
    assert res.reached and res.collisions == 0, res


def test_the_same_seed_walks_the_same_and_another_seed_does_not():
    targets = np.array([[0.8, 0.4]])
    floor = open_floor([(0.8, 0.4)])
    a, b = (_walk(floor, targets, 3, max_time_s=4.0) for _ in range(2))
    c = _walk(floor, targets, 4, max_time_s=4.0)
    assert a == b
    assert a[0].path_length_m != c[0].path_length_m


def test_a_controller_the_reader_does_not_know_is_refused_by_name():
    rec = copy.deepcopy(QUAD6)
    rec["steering"]["controller"] = "oracle"
    with pytest.raises(ValueError, match="steering.controller: must be one of"):
        check_steering(rec, ROBOT.n_joints)
    floor = open_floor([(1.0, 0.0)])
    with WalkWorld(ROBOT, PHYSICS, floor, nthread=1) as world, pytest.raises(NavError):
        navigate(
            world,
            LAW,
            QUAD6["steering"],
            floor,
            np.array([[1.0, 0.0]]),
            None,
            NavParams(controller="oracle"),
        )


def test_without_sensor_noise_the_choice_is_the_same_from_any_seed():
    """The noise is the only draw of the navigator: without it and from the same start (no
    perturbation), two seeds walk the same."""
    targets = np.array([[0.8, 0.4]])
    floor = open_floor([(0.8, 0.4)])
    quiet = PredictiveParams(sense_noise_rad=0.0)
    out = []
    for seed in (5, 6):
        with WalkWorld(ROBOT, PHYSICS, floor, nthread=2, perturb=0.0) as world:
            out.append(
                navigate(
                    world,
                    LAW,
                    QUAD6["steering"],
                    floor,
                    targets,
                    np.random.default_rng(seed),
                    NavParams(max_time_s=3.0),
                    predictive=quiet,
                )
            )
    assert out[0] == out[1]


def test_the_command_lines_controllers_are_the_readers():
    from sim.locomotion.steering.record import CONTROLLERS
    from studio.cli import build_parser

    argv = ["navigate", "g.json", "--to", "1,0", "--controller"]
    for name in CONTROLLERS:
        assert build_parser().parse_args([*argv, name]).controller == name
    with pytest.raises(SystemExit):
        build_parser().parse_args([*argv, "oracle"])


def test_a_twin_with_other_friction_is_wrong_by_that_much():
    with WalkWorld(ROBOT, PHYSICS, nthread=1) as world, world.twin(0.5) as model:
        assert model.model.geom("floor").friction[0] == pytest.approx(
            0.5 * world.model.geom("floor").friction[0]
        )
        assert model.params.friction == pytest.approx(0.5 * world.params.friction)
