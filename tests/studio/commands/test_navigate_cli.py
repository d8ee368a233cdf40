"""`roombots navigate`: every bad input exits 2 with one line naming it and writes nothing."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from studio.cli import main

ROOT = Path(__file__).resolve().parents[3]
GAIT = ROOT / "web_assets" / "gaits" / "Quad6.json"
WALL = {
    "format": "roombots-obstacles",
    "version": 1,
    "bounds_m": [-2, -2, 4, 2],
    "boxes": [{"min_m": [0.9, -0.6], "max_m": [1.1, 0.6]}],
}

pytestmark = pytest.mark.skipif(not GAIT.is_file(), reason="web_assets/gaits not shipped")


@pytest.fixture
def wall(tmp_path):
    f = tmp_path / "wall.json"
    f.write_text(json.dumps(WALL))
    return f


def _refused(capsys, argv: list[str]) -> str:
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    return err


@pytest.mark.parametrize(
    ("extra", "words"),
    [
        (["--to", "1,0"], "inside obstacle boxes[0]"),
        (["--to", "9,0"], "off the map"),
        (["--to", "1.2,0"], "within the robot's radius"),
        (["--to", "1.6,0", "--heading", "0"], "heading: the approach"),
        (["--to", "one,0"], "--to must be X,Y"),
        (["--to", "1,2,3"], "--to must be X,Y"),
        (["--to", "nan,0"], "finite"),
        (["--to", "2,0", "--max-time", "0"], "--max-time"),
        (["--to", "2,0", "--bumps-cm", "20"], "--bumps-cm"),
        (["--to", "2,0", "--bumps-cm", "nan"], "--bumps-cm"),
    ],
)
def test_bad_targets_are_refused_by_name_and_nothing_is_written(
    capsys, tmp_path, wall, extra, words
):
    frames = tmp_path / "f.npz"
    argv = ["navigate", str(GAIT), "--obstacles", str(wall), "--frames", str(frames), *extra]
    assert words in _refused(capsys, argv)
    assert not frames.exists()


def test_bad_files_are_refused_by_name(capsys, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({**WALL, "version": 7}))
    assert "version" in _refused(
        capsys, ["navigate", str(GAIT), "--to", "1,0", "--obstacles", str(bad)]
    )
    assert "cannot read" in _refused(
        capsys, ["navigate", str(GAIT), "--to", "1,0", "--obstacles", str(tmp_path / "no.json")]
    )
    plain = json.loads(GAIT.read_text())
    del plain["steering"]
    g = tmp_path / "plain.json"
    g.write_text(json.dumps(plain))
    assert "not a steerable gait" in _refused(capsys, ["navigate", str(g), "--to", "1,0"])
    broken = json.loads(GAIT.read_text())
    broken["steering"]["map"][0]["turn"] = 3
    g.write_text(json.dumps(broken))
    assert "steering.map[0].turn" in _refused(capsys, ["navigate", str(g), "--to", "1,0"])
    quad6 = json.loads(GAIT.read_text())
    quad6["steering"]["law"]["axis_parts"] = ["S1.A_outer", "nope"]
    g.write_text(json.dumps(quad6))
    assert "steering.law.axis_parts: 'nope'" in _refused(
        capsys, ["navigate", str(g), "--to", "1,0"]
    )


def test_a_short_walk_prints_its_figures_and_writes_the_pose_stream(capsys, tmp_path):
    from sim.assembly.frames import load_frames

    frames = tmp_path / "walk.npz"
    argv = ["navigate", str(GAIT), "--to", "1,0", "--max-time", "2", "--json"]
    assert main([*argv, "--frames", str(frames)]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"reached", "final_error_m", "time_s", "path_length_m", "collisions"}
    assert out["reached"] is False and 2.0 <= out["time_s"] < 2.5  # whole 0.24 s segments
    f = load_frames(frames)
    assert (
        len(f) == round(out["time_s"] * 25) and f.pos.shape[1] == len(f.part_names) == 24
    )  # Quad6: 6 modules, 4 parts each
    assert f.meta["target_m"] == [1.0, 0.0]
