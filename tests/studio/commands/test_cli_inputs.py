"""The command line's file inputs and outputs: a bad one exits 2 with one line naming it, never a
traceback, never after the run; a gait file is checked against its schema and bounds."""

from __future__ import annotations

import copy
import dataclasses
import json
import time
from typing import Any

import pytest

from studio.cli import main
from studio.core import gait_file

GAIT = {
    "format": "roombots-gait/1",
    "robot": "module",
    "mode": "oscillation",
    "optimizer": "pso",
    "seed": 0,
    "episode": {"duration": 3.0, "settle": 2.0, "control_dt": 0.02, "perturb": 0.001},
    "physics": {"timestep": 0.02 / 3, "iterations": 20},
    "joints": [
        {"name": "M.j1", "mode": "oscillation", "R": 2.0, "X": -3.0},
        {"name": "M.j2", "mode": "oscillation", "R": 0.8, "X": 1.9},
        {"name": "M.j3", "mode": "oscillation", "R": 0.1, "X": 2.6},
    ],
    "couplings": [{"i": 0, "j": 1, "psi": 0.67}, {"i": 1, "j": 2, "psi": 1.44}],
    "u": [0.63, 0.27, 0.04, 0.02, 0.81, 0.91, 0.6, 0.73],
    "r_max": 3.141592653589793,
    "validated": {"mean_cm_s": 16.05},
}


def _with(path: str, value):
    """GAIT with the value at ``path`` (dotted, list indices as numbers) set, or removed when
    ``value`` is the string "<del>"."""
    doc = copy.deepcopy(GAIT)
    *head, last = [int(k) if k.isdigit() else k for k in path.split(".")]
    node: Any = doc
    for k in head:
        node = node[k]
    if value == "<del>":
        del node[last]
    else:
        node[last] = value
    return doc


def _exit_2(capsys, argv, within_s: float = 20.0) -> str:
    t0 = time.monotonic()
    with pytest.raises(SystemExit) as exc:
        main(argv)
    err = capsys.readouterr().err
    assert exc.value.code == 2, err
    assert time.monotonic() - t0 < within_s
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1, err
    return err


BAD_GAITS = {
    "a list": [GAIT],
    "null": None,
    "a string": "gait",
    "joints not a list": _with("joints", 3),
    "a joint null": _with("joints.0", None),
    "a joint's mode unknown": _with("joints.0.mode", "wiggle"),
    "duration 0": _with("episode.duration", 0),
    "duration 1e7": _with("episode.duration", 1e7),
    "duration 3000": _with("episode.duration", 3000),
    "duration a string": _with("episode.duration", "3"),
    "timestep 0": _with("physics.timestep", 0),
    "timestep tiny": _with("physics.timestep", 1e-9),
    "too many steps": _with("physics.timestep", 0.001) | {"episode": {"duration": 50.0}},
    "settle after the end": _with("episode.settle", 5.0),
    "solver iterations a float": _with("physics.iterations", 2.5),
    "an unknown key": GAIT | {"extra": 1},
    "an unknown episode key": _with("episode.x", 1),
    "a wrong format": _with("format", "roombots-gait/9"),
    "no format": _with("format", "<del>"),
    "u too short": _with("u", [0.5]),
    "u a string": _with("u.0", "0.5"),
    "u a boolean": _with("u.0", True),
    "robot not a string": _with("robot", 5),
    "robot unknown": _with("robot", "no-such-robot.json"),
    "robot of other joints": _with("robot", "PER"),
    "mode unknown": _with("mode", "dance"),
    "seed negative": _with("seed", -1),
}


@pytest.mark.parametrize("case", BAD_GAITS)
def test_replay_refuses_a_bad_gait_file_in_one_line(tmp_path, capsys, case):
    path = tmp_path / "g.json"
    path.write_text(json.dumps(BAD_GAITS[case]))
    _exit_2(capsys, ["replay", str(path)], within_s=5.0)


@pytest.mark.parametrize(
    "text", ['{"u": [NaN]}', json.dumps(GAIT).replace("0.63", "NaN"), "{", "[" * 5000, ""]
)
def test_replay_refuses_what_is_not_strict_json(tmp_path, capsys, text):
    path = tmp_path / "g.json"
    path.write_text(text)
    _exit_2(capsys, ["replay", str(path)])


def test_replay_refuses_a_missing_file_or_a_folder(tmp_path, capsys):
    _exit_2(capsys, ["replay", str(tmp_path / "none.json")])
    _exit_2(capsys, ["replay", str(tmp_path)])
    _exit_2(capsys, ["replay", str(tmp_path / "none.json"), "--threads", "0"])


def test_a_good_gait_file_passes_its_check():
    assert gait_file.check_gait(copy.deepcopy(GAIT)) == GAIT
    gait_file.check_against_robot(GAIT, 3, 2)


def test_the_schema_names_every_field_the_simulation_has():
    from sim.locomotion.cpg import MODE_NAMES
    from sim.locomotion.evaluate import EpisodeSpec
    from sim.locomotion.gait import SETTINGS
    from sim.locomotion.optimize import FORMAT
    from sim.model_builder import PhysicsParams

    assert set(gait_file.EPISODE) == {f.name for f in dataclasses.fields(EpisodeSpec)}
    assert set(gait_file.PHYSICS) == {f.name for f in dataclasses.fields(PhysicsParams)}
    assert gait_file.FORMAT == FORMAT and set(gait_file.MODES) == set(MODE_NAMES)
    assert set(gait_file.SETTINGS) == set(SETTINGS)


def _outputs(tmp_path):
    """Paths no file can be written to: in a missing folder, a folder, under a file."""
    (tmp_path / "file").write_text("x")
    return [tmp_path / "missing" / "out.json", tmp_path, tmp_path / "file" / "out.json"]


def test_gait_checks_its_output_before_the_run(tmp_path, capsys):
    argv = ["gait", "--robot", "module", "--mode", "oscillation", "--particles", "200"]
    argv += ["--iterations", "500"]  # minutes, if it ran
    for out in _outputs(tmp_path):
        assert "-o" in _exit_2(capsys, [*argv, "-o", str(out)], within_s=5.0)
    for bad in (["--duration", "1e7"], ["--duration", "nan"], ["--threads", "0"]):
        _exit_2(capsys, [*argv, *bad, "-o", str(tmp_path / "g.json")], within_s=5.0)
    robot = tmp_path / "robot.json"
    robot.write_text('{"modules": 3}')
    _exit_2(capsys, [*argv, "--robot", str(robot), "-o", str(tmp_path / "g.json")])


def test_recipe_checks_its_output_before_the_solve(tmp_path, capsys):
    for out in _outputs(tmp_path):
        code = main(
            ["recipe", "--template", "sofa", "--type", "SRZ", "--for-assembly"]
            + [
                "-o",
                str(out),
            ]
        )
        err = capsys.readouterr().err
        assert code == 2 and "-o" in err and "Traceback" not in err
    assert main(["recipe", "--template", "chair", "--type", "SRZ", "--time-limit", "nan"]) == 2


@pytest.mark.parametrize("name", ["\ud800", "a\u202eb", "esc\x1b[2J"])
def test_recipe_refuses_a_shape_whose_name_is_not_printable(tmp_path, capsys, name):
    shape = tmp_path / "s.json"
    doc = {"format": "roombots-shape", "version": 1, "name": name, "cells": [[0, 0, 0]]}
    shape.write_text(json.dumps(doc))
    assert main(["recipe", str(shape), "--type", "SRZ"]) == 2
    err = capsys.readouterr().err
    assert "printable" in err and len(err.strip().splitlines()) == 1


def test_assemble_checks_its_trace_before_the_run(tmp_path, capsys):
    recipe = tmp_path / "r.json"
    assert main(["recipe", "--template", "cube16", "--type", "SRZ", "-o", str(recipe)]) == 0
    capsys.readouterr()
    for out in _outputs(tmp_path):
        assert "--trace" in _exit_2(capsys, ["assemble", str(recipe), "--trace", str(out)], 5.0)


def test_table1_checks_its_folder_before_the_runs(tmp_path, capsys):
    (tmp_path / "file").write_text("x")
    assert "--out" in _exit_2(capsys, ["table1", "--out", str(tmp_path / "file" / "t")], 5.0)
    assert "--out" in _exit_2(capsys, ["table1", "--out", str(tmp_path / "file")], 5.0)
