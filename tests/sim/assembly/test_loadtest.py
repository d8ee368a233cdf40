"""The furniture load test: load cases from the shape, a hand-calculated cantilever, determinism,
every template's model free of MuJoCo warnings, and the `roombots loadtest` command."""

from __future__ import annotations

import json

import numpy as np
import pytest

from planner.geometry.configurations import config_table
from planner.geometry.kinematics import FOOT, part_poses
from planner.geometry.lattice import PITCH_M, ROTATIONS
from planner.geometry.metamodule import TYPES
from planner.io.formats import recipe_to_json, save_json_file
from planner.io.templates import load_template
from planner.navigation.moves import MetamoduleState
from planner.recipes.solver import solve_recipe
from planner.worlds.starts import standing_pose
from sim.assembly.loads import (
    backrest_cells,
    builtin_load,
    person_load,
    point_load,
    seat_cells,
    shelf_levels,
    table_load,
)
from sim.assembly.loadtest import load_test
from sim.assembly.stands import recipe_states
from studio.cli import main

pytestmark = pytest.mark.usefixtures("cloud_tables")

NATURAL = {"chair": "person", "stool": "person", "table": "table", "cube16": "table"}
SLOW_NATURAL = {"bench": "person", "sofa": "person", "shelf": "shelf"}


def _recipe(name: str):
    _, cells = load_template(name)
    return solve_recipe(cells, "SRZ", time_limit_s=30.0)


def _column() -> MetamoduleState:
    """One stretched SRZ metamodule standing on the floor at the origin (cells z 0..3)."""
    cfg, rot = standing_pose("SRZ")
    s = MetamoduleState("SRZ", cfg, FOOT, rot, (0, 0, 0))
    assert s.cells().tolist() == [[0, 0, z] for z in range(4)]
    return s


def _hand_j1(s: MetamoduleState) -> tuple[np.ndarray, float]:
    """Hand calculation for the column: the horizontal unit force at the top cube's centre that
    loads joint 1 (the foot cube's outer joint, its axis a body diagonal through that cube's
    centre) most, and the torque per newton it gives there: lever (3 cells) x the horizontal
    part of the axis (|u_xy| = sqrt(2/3)). Gravity along the column gives that joint no torque."""
    mt = TYPES[s.type_name]
    pp = part_poses(
        mt,
        config_table(s.type_name).angles[s.config],
        s.fixed_end,
        ROTATIONS[s.rot].astype(np.float64),
        np.asarray(s.cell, dtype=np.float64) + 0.5,
    )
    u = pp.rot[0] @ np.asarray(mt.axis_dirs[0], dtype=np.float64)
    direction = np.array([u[1], -u[0], 0.0]) / np.hypot(u[0], u[1])
    arm = np.array([0.0, 0.0, 3.0 * PITCH_M])  # top cube centre above the foot cube centre
    per_newton = abs(float(np.cross(arm, direction) @ u))
    assert per_newton == pytest.approx(3 * PITCH_M * np.sqrt(2 / 3))
    return direction, per_newton


def test_the_built_in_load_cases_find_their_cells():
    _, chair = load_template("chair")
    seat = seat_cells(chair)
    assert {c[2] for c in seat} == {3} and len(seat) == 12
    back, direction = backrest_cells(chair, seat)
    assert direction == (0, 1, 0) and len(back) == 12 and min(c[2] for c in back) == 4
    case = person_load(chair)
    assert case.total_n() == pytest.approx(95 * 9.81)
    _, stool = load_template("stool")
    assert person_load(stool).plates == ()  # no backrest on a stool
    _, table = load_template("table")
    assert {f.cell[2] for f in table_load(table).forces} == {6}
    _, shelf = load_template("shelf")
    assert [lv[0][2] for lv in shelf_levels(shelf)] == [0, 4, 8, 11]
    assert builtin_load("shelf", shelf).total_n() == pytest.approx(40 * 9.81)
    with pytest.raises(ValueError, match="no shelf"):
        builtin_load("shelf", [(0, 0, z) for z in range(4)])
    with pytest.raises(ValueError, match="unknown load case"):
        builtin_load("piano", chair)


def test_the_cantilever_agrees_with_the_hand_calculation():
    s = _column()
    direction, per_newton = _hand_j1(s)
    limit = 7.0 / per_newton  # the force at which joint 1 reaches its rated 7 N m
    for factor in (0.8, 1.25):
        force = factor * limit * direction
        res = load_test([s], point_load((0, 0, 3), force), floor_latched=True)
        j1 = next(p for p in res.joints if p.name == "mm0.M1.j1")
        assert j1.value == pytest.approx(factor * 7.0, rel=0.10)
        assert res.warnings == 0
        if factor < 1:
            assert res.verdict == "holds", res.overloaded
        else:
            assert res.verdict == "overloaded"
            assert "mm0.M1.j1" in {p.name for p in res.overloaded}
            head = {p.name for p in res.overloaded if p.kind == "joint"}
            assert head <= {"mm0.M1.j1", "mm0.M1.j3"}  # the lower joints give way, not the top


def test_a_push_on_a_single_column_tips_it_on_a_plain_floor():
    s = _column()
    direction, _ = _hand_j1(s)
    res = load_test([s], point_load((0, 0, 3), 10.0 * direction), hold_s=1.0)
    assert res.tipped and res.verdict == "tips"
    # the same push with the foot latched to a floor connector: the connector holds it
    latched = load_test(
        [s], point_load((0, 0, 3), 10.0 * direction), hold_s=1.0, floor_latched=True
    )
    assert latched.tipped and latched.verdict == "holds"


def test_a_load_on_a_cell_outside_the_piece_is_refused():
    with pytest.raises(ValueError, match=r"cell \[5, 5, 5\] is not in the piece"):
        load_test([_column()], point_load((5, 5, 5), (0.0, 0.0, -10.0)), hold_s=0.1)


def _figures(res) -> tuple:
    return (
        res.verdict,
        res.max_torque_ratio,
        res.max_connector_ratio,
        res.max_deflection_mm,
        tuple(p.value for p in res.joints + res.connectors),
    )


def test_loads_are_deterministic():
    recipe = _recipe("chair")
    states = recipe_states(recipe)
    a = load_test(states, person_load(recipe.cells), hold_s=1.0)
    b = load_test(states, person_load(recipe.cells), hold_s=1.0)
    assert _figures(a) == _figures(b)


def _natural(name: str, load: str) -> None:
    recipe = _recipe(name)
    res = load_test(recipe_states(recipe), builtin_load(load, recipe.cells))
    assert res.warnings == 0
    assert res.verdict in ("holds", "overloaded", "tips")
    assert len(res.joints) == 6 * len(recipe.seeds)
    assert res.max_torque_ratio > 0 and res.max_deflection_mm > 0
    assert all(p.ratio > 1 for p in res.overloaded)
    assert (res.verdict == "holds") == (not res.overloaded and not res.tipped)


@pytest.mark.parametrize("name", sorted(NATURAL))
def test_every_template_model_compiles_and_steps_without_warnings(name):
    _natural(name, NATURAL[name])


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SLOW_NATURAL))
def test_every_large_template_model_compiles_and_steps_without_warnings(name):
    _natural(name, SLOW_NATURAL[name])


def test_cli_loadtest(tmp_path, capsys):
    path = tmp_path / "stool.json"
    save_json_file(path, recipe_to_json(_recipe("stool")))
    assert main(["loadtest", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["load"] == "person" and out["verdict"] in ("holds", "overloaded", "tips")
    for key in ("max_torque_ratio", "max_connector_ratio", "max_deflection_mm", "tipped"):
        assert key in out
    for p in out["overloaded"]:
        assert p["ratio"] > 1 and p["cells"]
    assert main(["loadtest", str(path), "--load", "table"]) == 0
    text = capsys.readouterr().out
    assert "verdict:" in text and "max_torque_ratio:" in text


def test_cli_loadtest_bad_input_exits_2(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "roombots-recipe"}')
    for argv in (
        ["loadtest", str(tmp_path / "missing.json")],
        ["loadtest", str(bad)],
        ["loadtest", str(bad), "--holding-factor", "-1"],
    ):
        with pytest.raises(SystemExit) as exc:
            main(argv)
        assert exc.value.code == 2
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and err.startswith("roombots loadtest: error:"), err
    column = tmp_path / "column.json"
    obj = recipe_to_json(_recipe_of_column())
    save_json_file(column, obj)
    bad_load = tmp_path / "load.json"
    bad_load.write_text(
        '{"format": "roombots-load", "version": 1, "name": "x", '
        '"bodies": [{"cells": [[0, 0, 3]], "mass_kg": -1}]}'
    )
    for argv, says in (
        (["--load", "piano"], "'piano' is not a load case"),
        (["--load", "point", "--force", "1,0,0"], "needs --at"),
        (["--load", "point", "--at", "0,0,3"], "needs --force"),
        (["--load", "point", "--at", "0,0", "--force", "1,0,0"], "--at must be three integers"),
        (["--load", "point", "--at", "0,0,3", "--force", "1,nan,0"], "--force must be three"),
        (["--load", "point", "--at", "5,0,3", "--force", "1,0,0"], "[5, 0, 3] is not in the piece"),
        (["--load", "table", "--at", "0,0,3"], "go with --load point"),
        (["--load", str(bad_load)], "bodies[0].mass_kg: must be between 0 and 1000"),
        (["--load", str(tmp_path / "none.json")], "cannot read"),
    ):
        with pytest.raises(SystemExit) as exc:
            main(["loadtest", str(column), *argv])
        assert exc.value.code == 2
        err = capsys.readouterr().err.strip()
        assert err.count("\n") == 0 and says in err, (argv, err)
    with pytest.raises(SystemExit) as exc:
        main(["loadtest", str(column), "--load", "shelf"])
    assert exc.value.code == 2
    assert "no shelf" in capsys.readouterr().err


def test_cli_loadtest_point_and_file_loads(tmp_path, capsys):
    column = tmp_path / "column.json"
    save_json_file(column, recipe_to_json(_recipe_of_column()))
    argv = ["loadtest", str(column), "--latched-floor", "--json", "--load"]
    assert main([*argv, "point", "--at", "0,0,3", "--force", "0,0,-20"]) == 0
    point = json.loads(capsys.readouterr().out)
    load = tmp_path / "load.json"
    load.write_text(
        '{"format": "roombots-load", "version": 1, "name": "press", '
        '"forces": [{"cell": [0, 0, 3], "force_n": [0, 0, -20]}]}'
    )
    assert main([*argv, str(load)]) == 0
    from_file = json.loads(capsys.readouterr().out)
    assert point["load"] == "point" and from_file["load"] == "press"
    for key in ("verdict", "max_torque_ratio", "max_connector_ratio", "max_deflection_mm"):
        assert point[key] == from_file[key], key  # the same force, the same figures


def _recipe_of_column():
    return solve_recipe([(0, 0, z) for z in range(4)], "SRZ", time_limit_s=10.0)


def test_arm_rests_alone_are_no_backrest_and_a_back_is_found_on_any_side():
    seat = [(x, y, 1) for x in range(1, 5) for y in range(3)] + [
        (x, y, 0) for x in range(1, 5) for y in range(3)
    ]
    arms = [(x, y, z) for x in (0, 5) for y in range(3) for z in range(3)]
    cells = seat + arms
    found = seat_cells(cells)
    assert {c[2] for c in found} == {1} and len(found) == 12
    assert backrest_cells(cells, found) == ([], None)
    back = [(x, -1, z) for x in range(0, 6) for z in range(4)]
    b, direction = backrest_cells(cells + back, seat_cells(cells + back))
    assert direction == (0, -1, 0)
    assert b and all(c[1] == -1 and c[2] >= 2 and 1 <= c[0] <= 4 for c in b)
