"""`roombots recipe` on the command line: templates, shape files, --check, --json, exit status 2."""

from __future__ import annotations

import json

import pytest

from planner.io.formats import save_json_file, shape_to_json
from planner.io.templates import list_templates
from studio.cli import main

pytestmark = pytest.mark.usefixtures("cloud_tables")


def run(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("name", ["cube16", "chair"])
def test_template_to_recipe_and_check(tmp_path, capsys, name):
    out_file = tmp_path / f"{name}.json"
    code, out, _ = run(
        capsys, "recipe", "--template", name, "--type", "SRZ", "-o", str(out_file), "--json"
    )
    assert code == 0
    summary = json.loads(out)
    assert summary["ok"] and summary["type"] == "SRZ" and summary["seeds"] * 4 == summary["cells"]
    assert sum(summary["shapes"].values()) == summary["seeds"]
    assert summary["solve_time_s"] >= 0
    code, out, _ = run(capsys, "recipe", "--check", str(out_file), "--json")
    assert code == 0 and json.loads(out)["valid"] is True


def test_shape_file_to_recipe(tmp_path, capsys):
    shape = tmp_path / "s.json"
    save_json_file(shape, shape_to_json("bar", [(i, 0, 0) for i in range(8)]))
    code, out, _ = run(
        capsys, "recipe", str(shape), "--type", "PAR", "-o", str(tmp_path / "r.json")
    )
    assert code == 0 and "2 PAR seeds" in out
    code, out, _ = run(
        capsys, "recipe", "--check", str(tmp_path / "r.json"), "--shape-file", str(shape)
    )
    assert code == 0 and "valid" in out


def test_errors_exit_2_with_the_cells(tmp_path, capsys):
    shape = tmp_path / "s.json"
    save_json_file(shape, shape_to_json("odd", [(i, 0, 0) for i in range(5)]))
    code, _, err = run(capsys, "recipe", str(shape), "--type", "SRZ")
    assert code == 2 and "not a multiple of 4" in err and "cells:" in err
    code, out, _ = run(capsys, "recipe", "--template", "stool", "--type", "PAR", "--json")
    data = json.loads(out)
    assert code == 2 and data["error"] == "type" and data["other_types"] == ["SRS", "SRZ"]
    assert data["cells"]


def test_bad_recipe_file_exit_2(tmp_path, capsys):
    bad = tmp_path / "bad.json"
    bad.write_text(
        '{"format": "roombots-recipe", "version": 1, "name": "x", "pitch_m": 0.11,'
        ' "type": "SRZ", "seeds": [{"order": 0}]}'
    )
    code, out, _ = run(capsys, "recipe", "--check", str(bad), "--json")
    data = json.loads(out)
    assert code == 2 and data["error"] == "format" and data["seed"] == 0
    assert data["field"].startswith("seeds[0].")


def test_usage_errors(capsys):
    code, _, err = run(capsys, "recipe", "--type", "SRZ")
    assert code == 2 and "shape file or --template" in err
    code, _, err = run(capsys, "recipe", "--template", "chair")
    assert code == 2 and "--type" in err
    code, _, err = run(capsys, "recipe", "--template", "nope", "--type", "SRZ")
    assert code == 2 and "no template" in err
    with pytest.raises(SystemExit) as e:
        main(["recipe", "--template", "chair", "--type", "XYZ"])
    assert e.value.code == 2


def test_list_templates(capsys):
    code, out, _ = run(capsys, "recipe", "--list-templates", "--json")
    assert code == 0 and sorted(json.loads(out)) == list_templates()


def test_for_assembly_writes_a_recipe_whose_seeds_can_all_be_reached(tmp_path, capsys):
    import numpy as np

    from planner.io.formats import load_recipe_file
    from planner.navigation.seeds import approach_map
    from planner.recipes.build_order import opens_to_floor

    out_file = tmp_path / "cube.json"
    code, _, err = run(
        capsys, "recipe", "--template", "cube16", "--type", "SRZ", "--for-assembly", "-o",
        str(out_file),
    )  # fmt: skip
    assert code == 0 and "cover 1" in err
    recipe = load_recipe_file(out_file)
    cells = np.array(recipe.cells)
    lo, hi = cells.min(axis=0)[:2], cells.max(axis=0)[:2]
    for k, s in enumerate(recipe.seeds):
        earlier = tuple(c for x in recipe.seeds[:k] for c in x.cells)
        steps = approach_map(recipe.type_name, s.cells, s.foot_face, earlier)
        assert opens_to_floor(steps, lo, hi, s.cells)
    code, _, err = run(
        capsys, "recipe", "--template", "cube16", "--type", "SRZ", "--for-assembly",
        "--time-limit", "-1",
    )  # fmt: skip
    assert code == 2 and "time_limit_s" in err
