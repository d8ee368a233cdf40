"""`roombots assemble`: result and trace files, another cover when the recipe has no order, bad input."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

from planner.io.templates import load_template
from planner.recipes.solver import solve_recipe

pytestmark = pytest.mark.usefixtures("cloud_tables")


@pytest.fixture(scope="module")
def cube_recipe():
    _, cells = load_template("cube16")
    return solve_recipe(cells, "SRZ", time_limit_s=30.0)


def _cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "studio.cli", *args], capture_output=True, text=True, timeout=300
    )


@pytest.mark.slow
def test_cli_assemble_writes_result_and_trace(tmp_path, cube_recipe):
    from planner.io.formats import recipe_to_json

    rec = tmp_path / "cube.json"
    rec.write_text(json.dumps(recipe_to_json(cube_recipe)))
    trace = tmp_path / "trace.json"
    p = _cli("assemble", str(rec), "--seed", "1", "--json", "--trace", str(trace))
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    for key in (
        "success",
        "moves_total",
        "moves_per_metamodule",
        "collisions",
        "deadlock",
        "sim_time_s",
        "wall_time_s",
    ):
        assert key in out
    assert out["success"] is True
    assert len(json.loads(trace.read_text())["trace"]) >= out["moves_total"]


@pytest.mark.slow
def test_cli_assemble_builds_another_cover_when_the_recipe_has_no_order(
    tmp_path, cube_recipe, monkeypatch, capsys
):
    # the sofa's file from solve_recipe, in small: the last seed can never be approached (a
    # fake map, whatever the order); the command assembles another cover and says so
    import planner.recipes.build_order as ao
    from planner.io.formats import recipe_to_json
    from studio.cli import main

    bad = set(cube_recipe.seeds[-1].cells)
    monkeypatch.setattr(
        ao, "approach_map", lambda t, c, f, e: {} if set(c) == bad else {(0, 0, (-30, 0, 0)): 1}
    )
    rec = tmp_path / "cube.json"
    rec.write_text(json.dumps(recipe_to_json(cube_recipe)))
    assert main(["assemble", str(rec), "--json", "--trace", str(tmp_path / "t.json")]) == 0
    out = capsys.readouterr()
    assert "another cover" in out.err and "cannot" not in out.out
    assert json.loads(out.out)["success"] is True
    trace = json.loads((tmp_path / "t.json").read_text())["trace"]
    folded = {frozenset(map(tuple, r["cells_after"])) for r in trace if r["kind"] == "fold"}
    assert frozenset(bad) not in folded and len(folded) == len(cube_recipe.seeds)


@pytest.mark.slow
def test_cli_assemble_rejects_bad_input(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "roombots-recipe", "version": 1}')
    p = _cli("assemble", str(bad))
    assert p.returncode == 2 and "bad.json" in p.stderr
    p = _cli("assemble", str(bad), "--strategy", "fastest")
    assert p.returncode == 2 and "greedy" in p.stderr
    p = _cli("assemble", str(bad), "--param", "handover=60")
    assert p.returncode == 2 and "--param: unknown controller parameter 'handover'" in p.stderr
