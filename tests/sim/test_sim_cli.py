"""`roombots gait`, `replay` and `fig10` end to end (tiny budgets, real MuJoCo)."""

from __future__ import annotations

import json

import pytest

from studio.cli import main


def test_gait_then_replay_gives_the_same_number(tmp_path, capsys):
    out = tmp_path / "g.json"
    args = ["gait", "--robot", "module", "--mode", "hybrid", "--particles", "4"]
    args += ["--iterations", "2", "--duration", "3", "--seed", "3", "-o", str(out), "--json"]
    assert main(args) == 0
    printed = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    record = json.loads(out.read_text())
    assert record["robot"] == "module" and record["mode"] == "hybrid" and record["seed"] == 3
    assert len(record["joints"]) == 3 and len(record["couplings"]) == 2
    assert {"name", "mode", "R", "X"} <= set(record["joints"][0])
    assert printed["mean_cm_s"] == record["validated"]["mean_cm_s"]
    assert main(["replay", str(out), "--json"]) == 0
    replayed = json.loads(capsys.readouterr().out)
    assert replayed["mean_cm_s"] == record["validated"]["mean_cm_s"]
    assert replayed["spread_cm_s"] == record["validated"]["spread_cm_s"]


def test_bad_arguments_exit_2(tmp_path):
    with pytest.raises(SystemExit) as exc:
        main(["gait", "--robot", "PER", "--mode", "fly", "-o", str(tmp_path / "x.json")])
    assert exc.value.code == 2
    with pytest.raises(SystemExit) as exc:
        main(["gait", "--robot", "nosuch", "--mode", "hybrid", "-o", str(tmp_path / "x.json")])
    assert exc.value.code == 2
    with pytest.raises(SystemExit) as exc:
        main(["replay", str(tmp_path / "missing.json")])
    assert exc.value.code == 2


@pytest.mark.slow
def test_fig10_writes_outputs_and_resumes(tmp_path, capsys):
    args = ["fig10", "--runs", "1", "--particles", "3", "--iterations", "1", "--duration", "3"]
    args += ["--robots", "PER", "--settings", "oscillation", "hybrid", "--baselines", "random"]
    args += ["--out", str(tmp_path)]
    assert main(args) == 0
    first = json.loads((tmp_path / "fig10.json").read_text())
    assert set(first["cells"]["PER"]) == {"oscillation", "hybrid", "hybrid (random)"}
    assert (tmp_path / "fig10.png").stat().st_size > 1000
    assert "| PER |" in (tmp_path / "fig10.md").read_text()
    assert len(list((tmp_path / "runs").glob("*.json"))) == 3
    capsys.readouterr()
    assert main(args) == 0  # every run is kept: nothing is recomputed
    assert capsys.readouterr().out.count("(kept)") == 3
    again = json.loads((tmp_path / "fig10.json").read_text())
    assert again == first
