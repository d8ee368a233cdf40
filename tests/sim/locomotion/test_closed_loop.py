"""The closed-loop steering search (sim.locomotion.steering.closed_loop) and its heading law."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import jsonschema
import numpy as np
import pytest

from sim.locomotion.robots import get_robot
from sim.locomotion.steering.closed_loop import (
    AMP_STEP,
    HeadingLaw,
    SearchOptions,
    closed_loop_gait,
    closed_loop_search,
)
from sim.locomotion.steering.navigate import NavParams, gait_law
from sim.locomotion.steering.optimize import law_from_record
from sim.locomotion.steering.record import check_steering, straight_speed
from sim.locomotion.steering.to_targets import (
    course_heading,
    heading_turn,
    target_score,
    training_targets,
)
from sim.locomotion.steering.world import WalkWorld

ROOT = Path(__file__).resolve().parents[3]
SCHEMA = json.loads((ROOT / "planner" / "io" / "schemas" / "steering.schema.json").read_text())


def _gait(name: str) -> dict:
    return json.loads((ROOT / "web_assets" / "gaits" / f"{name}.json").read_text())


def test_the_shipped_per_gait_carries_the_law_its_directions_were_searched_for():
    st = _gait("PER")["steering"]
    jsonschema.validate(st, SCHEMA)
    law = check_steering({"steering": st}, 6)["law"]
    assert law["kind"] == "proportional" and law["search"]["check_reached"] >= 20


def test_the_shipped_quad6_gait_steers_its_phase_lags_too():
    rec = _gait("Quad6")
    robot = get_robot(rec["robot"])
    st = check_steering(rec, robot.n_joints, len(robot.edges))
    assert len(st["phase_bias_rad"]) == len(robot.edges) and "law" in st


def test_course_heading_waits_until_the_robot_has_moved():
    track = np.zeros((10, 2, 2))
    track[:, 1, 0] = np.linspace(0, 0.2, 10)  # the second walks along +x
    h = course_heading(track, 8)
    assert np.isnan(h[0]) and h[1] == pytest.approx(0.0)
    assert np.isnan(course_heading(track[:5], 8)).all()


def test_the_heading_law_turns_towards_the_target_and_saturates():
    want = np.array([0.5, -0.5, 3.0, np.pi - 0.1])
    yaw = np.zeros(4)
    turn = heading_turn(want, yaw, np.full(4, 1.0), np.array([0.0, 0.0, 0.0, -0.2]))
    assert turn[0] == pytest.approx(0.5) and turn[1] == pytest.approx(-0.5)
    assert turn[2] == 1.0
    # error pi - 0.1 + 0.2 wraps to -(pi - 0.1): the short way round is clockwise
    assert turn[3] == -1.0


def test_the_score_ranks_reached_sooner_above_later_above_closer_above_away():
    reached = np.array([True, True, False, False, False])
    end = np.array([20.0, 60.0, 66.0, 66.0, 66.0])
    err = np.array([0.05, 0.1, 0.5, 3.0, 0.5])
    bad = np.array([False, False, False, False, True])
    s = target_score(reached, end, err, bad, 66.0)
    assert s[0] > s[1] > 1.0 > s[2] > 0 > s[3] > s[4] == -1.0


def test_training_targets_are_evenly_round_the_start():
    t = training_targets(12, 2.0)
    assert np.allclose(np.linalg.norm(t, axis=1), 2.0)
    ang = np.sort(np.arctan2(t[:, 1], t[:, 0]) % (2 * np.pi))
    assert np.allclose(np.diff(ang), np.pi / 6)


def test_the_gait_law_is_checked_and_taken_by_the_navigator():
    rec = _gait("SRZ")
    assert "law" not in rec["steering"]
    st = copy.deepcopy(rec["steering"])
    st["law"] = HeadingLaw(1.5, -2.6).as_json()
    jsonschema.validate(st, SCHEMA)
    assert check_steering({"steering": st}, len(st["offset_bias_rad"]))["law"]["gain"] == 1.5
    params = gait_law(NavParams(), st)
    assert params.proportional_gain == 1.5 and params.heading_offset_rad == -2.6
    assert params.predict == 0.0
    assert gait_law(NavParams(proportional_gain=0.5), st).proportional_gain == 0.5
    assert gait_law(NavParams(), rec["steering"]) == NavParams()
    for bad, field in (
        ({**st["law"], "kind": "bang-bang"}, "kind"),
        ({**st["law"], "gain": 0}, "gain"),
        ({**st["law"], "extra": 1}, "unknown key"),
        ({**st["law"], "source": "gps"}, "source"),
    ):
        with pytest.raises(ValueError, match=field):
            check_steering({"steering": {**st, "law": bad}}, len(st["offset_bias_rad"]))


def test_a_law_on_the_heading_axis_is_checked_and_walked_on_that_axis():
    rec = _gait("Quad6")
    st = copy.deepcopy(rec["steering"])
    st["law"] = HeadingLaw(0.5, 0.3, "body", ("S1.A_outer", "S2.B_outer"), 3.8).as_json()
    jsonschema.validate(st, SCHEMA)
    check_steering({"steering": st}, 6, 5)
    params = gait_law(NavParams(), st)
    assert params.axis_parts == ("S1.A_outer", "S2.B_outer") and params.heading_window_s == 3.8
    assert gait_law(NavParams(), rec["steering"]).axis_parts is None
    for bad, field in (
        ({**st["law"], "axis_parts": ["S1.A_outer"]}, "axis_parts"),
        ({**st["law"], "window_s": 0}, "window_s"),
    ):
        with pytest.raises(ValueError, match=field):
            check_steering({"steering": {**st, "law": bad}}, 6, 5)
    robot = get_robot("quad6")
    with WalkWorld(robot, nthread=1) as w:
        _, heading, _ = closed_loop_search(
            w,
            law_from_record(rec, robot),
            rec["steering"],
            SearchOptions(popsize=4, generations=1, axis=True),
        )
        assert heading.axis_parts == ("S1.A_outer", "S2.B_outer")
        assert heading.window_s == pytest.approx(1 / w.net.nu)
        assert w.axis_parts == tuple(w.model.body(n).id for n in heading.axis_parts)
        with pytest.raises(ValueError, match="no heading axis"):
            per = get_robot("PER")
            with WalkWorld(per, nthread=1) as pw:
                closed_loop_search(
                    pw,
                    law_from_record(_gait("PER"), per),
                    _gait("PER")["steering"],
                    SearchOptions(popsize=4, generations=1, axis=True),
                )


@pytest.mark.slow
def test_the_search_is_the_same_for_the_same_seed():
    rec = _gait("PER")
    robot = get_robot(rec["robot"])
    law = law_from_record(rec, robot)
    out = []
    for _ in range(2):
        with WalkWorld(robot, nthread=1) as w:
            found, heading, info = closed_loop_search(
                w, law, rec["steering"], SearchOptions(seed=3, popsize=4, generations=1)
            )
        out.append((found.offset_bias.tolist(), heading, info["history"], info["check_score"]))
    assert out[0] == out[1]


@pytest.mark.slow
def test_a_search_of_the_base_gait_rewrites_u_and_keeps_the_speed_it_started_from():
    rec = _gait("PER")
    before = straight_speed(rec["steering"])
    out = closed_loop_gait(rec, SearchOptions(seed=2, popsize=4, generations=1, base=True))
    robot = get_robot(out["robot"])
    st = check_steering(out, robot.n_joints)
    jsonschema.validate(st, SCHEMA)
    assert st["law"]["search"]["base_from"] == {"straight_m_s": before, "u": rec["u"]}
    assert out["u"] != rec["u"]
    assert straight_speed(st) >= before
    # the file's joints and couplings are its u decoded, and the law read back is the one found
    law = law_from_record(out, robot)
    assert [j["R"] for j in out["joints"]] == pytest.approx(law.amplitude.tolist())
    assert [c["psi"] for c in out["couplings"]] == pytest.approx(law.psi.tolist())
    old = law_from_record(rec, robot)
    assert np.abs(law.amplitude - old.amplitude).max() <= AMP_STEP + 1e-9
    assert np.abs(law.psi - old.psi).max() > 0


def test_a_phase_bias_moves_the_phase_lags_with_the_turn_input_and_is_checked():
    rec = _gait("Quad6")
    rec["steering"].pop("phase_bias_rad", None)
    robot = get_robot(rec["robot"])
    e = len(robot.edges)
    st = copy.deepcopy(rec["steering"])
    st["phase_bias_rad"] = [0.5, -0.5, 1.0, 0.0, np.pi]
    jsonschema.validate(st, SCHEMA)
    out = {**rec, "steering": st}
    assert check_steering(out, robot.n_joints, e) is st
    law = law_from_record(out, robot)
    _, _, _, psi = law.cpg_parameters(np.array([-1.0, 0.0, 0.5]), np.ones(3))
    assert psi[1] == pytest.approx(law.psi)
    assert psi[2] - psi[1] == pytest.approx(0.5 * np.array(st["phase_bias_rad"]))
    assert psi[0] - psi[1] == pytest.approx(-np.array(st["phase_bias_rad"]))
    # without one the phase lags stay the base's whatever the turn
    _, _, _, psi0 = law_from_record(rec, robot).cpg_parameters(np.array([1.0]), np.ones(1))
    assert psi0[0] == pytest.approx(law.psi)
    for bad, field in (
        ([0.0] * (e - 1), "phase_bias_rad: must be a list of 5"),
        ([4.0] * e, r"phase_bias_rad\[0\]"),
    ):
        with pytest.raises(ValueError, match=field):
            check_steering({**rec, "steering": {**st, "phase_bias_rad": bad}}, robot.n_joints, e)
