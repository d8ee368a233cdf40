"""Strong recipes: the search returns the first cover that holds, proves by exhaustion when none
does (naming the weakest cells), and `roombots recipe --strength` says so."""

from __future__ import annotations

import json

import pytest

from sim.assembly.loads import point_load
from sim.assembly.strong import loaded_cells, strong_recipe
from studio.cli import main

pytestmark = pytest.mark.usefixtures("cloud_tables")

COLUMN = [(0, 0, z) for z in range(4)]
PUSH = point_load((0, 0, 3), (40.0, 0.0, 0.0))
"""40 N sideways at the top of a one-cell column: 40 N x 3.5 cells = 15 N m at its foot face,
over the connector's 10 N m (and it tips: a one-cell foot)."""


def test_a_column_that_cannot_hold_a_push_is_proved_by_exhausting_its_covers():
    found = strong_recipe(COLUMN, "SRZ", PUSH, time_limit_s=60.0)
    assert not found.holds and found.recipe is None
    assert found.exhausted and len(found.tried) == 1  # a column has one cover
    assert found.result is not None and found.result.verdict in ("overloaded", "tips")
    assert (0, 0, 0) in found.weakest_cells


def test_a_light_press_is_held_by_the_first_cover():
    found = strong_recipe(COLUMN, "SRZ", point_load((0, 0, 3), (0.0, 0.0, -20.0)), 60.0)
    assert found.holds and len(found.tried) == 1 and not found.exhausted
    assert found.result is not None and found.result.verdict == "holds"
    assert sorted(found.recipe.cells) == COLUMN  # type: ignore[union-attr]


def test_loaded_cells_are_the_cells_a_case_presses():
    assert loaded_cells(PUSH) == [(0, 0, 3)]


def test_cli_recipe_strength(tmp_path, capsys):
    shape = tmp_path / "column.json"
    shape.write_text(
        json.dumps({"format": "roombots-shape", "version": 1, "name": "column", "cells": COLUMN})
    )
    press = tmp_path / "press.json"
    push = tmp_path / "push.json"
    for path, force in ((press, [0, 0, -20]), (push, [40, 0, 0])):
        path.write_text(
            json.dumps(
                {
                    "format": "roombots-load",
                    "version": 1,
                    "name": path.stem,
                    "forces": [{"cell": [0, 0, 3], "force_n": force}],
                }
            )
        )
    out = tmp_path / "strong.json"
    argv = ["recipe", str(shape), "--type", "SRZ", "--strength", "--load"]
    assert main([*argv, str(press), "-o", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["ok"] and summary["load_test"]["verdict"] == "holds" and out.exists()
    assert len(summary["tried"]) == 1
    assert main([*argv, str(push)]) == 2
    err = capsys.readouterr().err
    assert "no recipe found that holds the push load (every cover was load-tested)" in err
    assert "[0, 0, 0]" in err
    assert main([*argv, str(tmp_path / "none.json")]) == 2
    assert "cannot read" in capsys.readouterr().err
    assert main([*argv, "person", "--max-candidates", "0"]) == 2
    assert "--max-candidates must be 1 to 200" in capsys.readouterr().err
