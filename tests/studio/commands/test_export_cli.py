"""`roombots export`: GLB, STL and the build plan (JSON, Markdown, pictures); bad input exits 2
with one line and writes nothing."""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

import jsonschema
import pytest
import trimesh

from planner.io.formats import load_recipe_file
from planner.io.plan_format import replay_plan
from studio.cli import main

pytestmark = pytest.mark.usefixtures("cloud_tables")

ROOT = pathlib.Path(__file__).resolve().parents[3]
RECIPE = ROOT / "tests" / "golden" / "traces" / "recipe-cube16-SRZ.json"
SCHEMA = json.loads((ROOT / "planner" / "io" / "schemas" / "plan.schema.json").read_text())


def test_glb_and_stl(tmp_path, capsys):
    assert main(["export", str(RECIPE), "--format", "glb", "-o", str(tmp_path / "c.glb")]) == 0
    scene = trimesh.load_scene(tmp_path / "c.glb")
    (geo,) = scene.geometry.values()
    assert len({tuple(c[:3]) for c in geo.visual.vertex_colors}) >= 4
    assert main(["export", str(RECIPE), "--format", "stl", "-o", str(tmp_path / "c.stl")]) == 0
    assert trimesh.load_mesh(tmp_path / "c.stl").is_watertight
    assert "c.stl" in capsys.readouterr().out


def test_plan_json_markdown_and_pictures(tmp_path, capsys):
    out = tmp_path / "build.json"
    assert main(["export", str(RECIPE), "--format", "plan", "-o", str(out)]) == 0
    plan = json.loads(out.read_text())
    jsonschema.validate(plan, SCHEMA)
    recipe = load_recipe_file(RECIPE)
    assert replay_plan(plan) == sorted([int(v) for v in c] for c in recipe.cells)
    page = (tmp_path / "build.md").read_text()
    pictures = sorted((tmp_path / "build_pictures").iterdir())
    assert len(pictures) == len(plan["seeds"])
    for p in pictures:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert f"(build_pictures/{p.name})" in page
    assert (
        page.count("| step |") + page.count("| turn |") + page.count("| fold into")
        == plan["moves_total"]
    )


def _cli(*argv: str, cwd: pathlib.Path) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run(
        [sys.executable, "-m", "studio.cli", "export", *argv],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path):
    broken = tmp_path / "broken.json"
    broken.write_text(json.dumps({"format": "roombots-recipe", "version": 1, "name": "x"}))
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    cases = [
        (["--format", "obj"], "unknown --format 'obj'"),
        (["--format", "glb", "-o", str(tmp_path / "no" / "x.glb")], "does not exist"),
        (["--format", "stl", "-o", str(tmp_path)], "is a folder"),
        (["--format", "glb", "-o", str(broken / "x.glb")], "is not a folder"),
        (["--format", "plan", "--strategy", "fast"], "unknown --strategy"),
    ]
    if os.geteuid() != 0:  # root writes into a read-only folder
        cases.append((["--format", "glb", "-o", str(locked / "x.glb")], "not writable"))
    try:
        for argv, said in cases:
            r = _cli(str(RECIPE), *argv, cwd=tmp_path)
            assert r.returncode == 2, (argv, r.stderr)
            assert r.stderr.count("\n") == 1 and said in r.stderr, (argv, r.stderr)
            assert "Traceback" not in r.stderr
        for recipe in (broken, tmp_path / "missing.json"):
            r = _cli(str(recipe), "--format", "glb", cwd=tmp_path)
            assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
            assert str(recipe.name) in r.stderr
    finally:
        locked.chmod(0o700)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.json", "locked"]
    assert list(locked.iterdir()) == []
