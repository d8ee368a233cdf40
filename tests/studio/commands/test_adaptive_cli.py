"""`roombots room`, `roombots reshape` and `roombots assemble --fail`: results and bad input."""

from __future__ import annotations

import json
import pathlib
import subprocess
import sys

import pytest

from planner.io.formats import recipe_to_json, shape_to_json
from planner.io.templates import load_template
from planner.recipes.for_assembly import assembly_recipe

pytestmark = pytest.mark.usefixtures("cloud_tables")
ROOMS = pathlib.Path(__file__).resolve().parents[3] / "web_assets" / "rooms"


def _cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "studio.cli", *args], capture_output=True, text=True, timeout=600
    )


@pytest.fixture(scope="module")
def cube_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("cube") / "cube.json"
    cube = assembly_recipe(load_template("cube16").cells, "SRZ", name="cube16")
    path.write_text(json.dumps(recipe_to_json(cube)))
    return path


@pytest.mark.slow
def test_room_assembles_every_piece_at_once():
    p = _cli("room", str(ROOMS / "two_stools.json"), "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["success"] and out["collisions"] == 0
    assert set(out["pieces"]) == {"stool", "cube"}
    assert all(v["success"] for v in out["pieces"].values())


def test_room_with_overlapping_pieces_is_refused_naming_the_piece(tmp_path):
    room = json.loads((ROOMS / "two_stools.json").read_text())
    room["pieces"][1]["at"] = room["pieces"][0]["at"]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(room))
    p = _cli("room", str(bad))
    assert p.returncode == 2
    assert "piece 'cube'" in p.stderr or "piece 'stool'" in p.stderr
    assert "pieces[" in p.stderr


def test_reshape_into_itself_moves_nothing(cube_file):
    p = _cli("reshape", str(cube_file), str(cube_file), "--json", "--no-baseline")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["success"] and out["moves_total"] == 0
    assert out["kept_metamodules"] == 4 and out["moved_metamodules"] == 0


@pytest.mark.slow
def test_reshape_moves_a_piece_with_at(cube_file, tmp_path):
    p = _cli("reshape", str(cube_file), str(cube_file), "--at", "10,0", "--json")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    assert out["success"] and out["collisions"] == 0
    assert out["moves_total"] < out["moves_from_scratch"]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--at", "1,2,45"], "--at: yaw must be 0, 90, 180 or 270"),
        (["--at", "x,y"], "--at must be X,Y"),
        (["--fail", "99"], "--fail must be 0..64"),
    ],
)
def test_reshape_bad_arguments_exit_2(cube_file, args, needle):
    p = _cli("reshape", str(cube_file), str(cube_file), *args)
    assert p.returncode == 2 and needle in p.stderr


def test_reshape_missing_file_exit_2(cube_file, tmp_path):
    p = _cli("reshape", str(cube_file), str(tmp_path / "none.json"))
    assert p.returncode == 2 and "cannot read" in p.stderr


def test_reshape_into_an_unbuildable_shape_exit_2(cube_file, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(shape_to_json("three", [[0, 0, 0], [0, 0, 1], [0, 0, 2]])))
    p = _cli("reshape", str(cube_file), str(bad))
    assert p.returncode == 2 and "reshape:" in p.stderr


@pytest.mark.slow
def test_assemble_with_faults_reports_them(cube_file):
    p = _cli("assemble", str(cube_file), "--fail", "1", "--seed", "2", "--json")
    out = json.loads(p.stdout)
    assert out["failures"]["injected"] == 1
    assert out["failures"]["finished"] == out["success"]
    assert p.returncode == (0 if out["success"] else 1)
