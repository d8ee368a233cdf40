"""The Fig. 10 campaign resumed after an interruption gives the records of an uninterrupted run;
a kept run of another budget is refused; the report's significance test and cell fields."""

from __future__ import annotations

import json

import pytest

from sim.locomotion.fig10 import campaign, load_record, run_campaign, summarise
from sim.locomotion.fig10_report import mann_whitney

TIMING = ("optimisation_s",)


class Interrupt(Exception):
    pass


def _specs(iterations: int = 2):
    return campaign(
        runs=2,
        particles=4,
        iterations=iterations,
        duration=3.0,
        robots=("SRZ",),
        settings=("hybrid",),
        baselines=("pso-paper",),
    )


def _strip(rec: dict) -> dict:
    return {k: v for k, v in rec.items() if k not in TIMING}


@pytest.mark.slow
def test_interrupted_then_resumed_gives_the_uninterrupted_records(tmp_path):
    specs = _specs()
    whole = run_campaign(tmp_path / "whole", specs, "local")
    done: list[str] = []

    def stop_after_two(spec, record, cached):
        done.append(spec.key)
        if len(done) == 2:
            raise Interrupt

    with pytest.raises(Interrupt):
        run_campaign(tmp_path / "cut", specs, "local", on_done=stop_after_two)
    kept = sorted(p.name for p in (tmp_path / "cut" / "runs").glob("*.json"))
    assert len(kept) == 2 and not list((tmp_path / "cut" / "runs").glob("*.tmp"))
    seen: list[bool] = []
    resumed = run_campaign(
        tmp_path / "cut", specs, "local", on_done=lambda s, r, cached: seen.append(cached)
    )
    assert seen == [True, True, False, False]
    assert set(resumed) == set(whole) == {s.key for s in specs}
    for key in whole:
        assert _strip(resumed[key]) == _strip(whole[key]), key
    a, b = (summarise(specs, r)["cells"]["SRZ"] for r in (whole, resumed))
    for col in a:
        assert a[col]["mean_cm_s"] == b[col]["mean_cm_s"]
        assert {
            k: a[col][k]
            for k in ("robot", "setting", "optimizer", "particles", "iterations", "runs")
        } == {
            "robot": "SRZ",
            "setting": "hybrid",
            "optimizer": "pso" if col == "hybrid" else "pso-paper",
            "particles": 4,
            "iterations": 2,
            "runs": 2,
        }
    # another budget in the same directory is refused, naming the file and the field
    other = _specs(iterations=3)
    with pytest.raises(ValueError, match="iterations is 2, this campaign's is 3"):
        run_campaign(tmp_path / "cut", other, "local")


def test_kept_record_of_another_run_is_refused(tmp_path):
    spec = _specs()[0]
    path = tmp_path / f"{spec.key}.json"
    rec = {
        "robot": "SRZ",
        "mode": "hybrid",
        "optimizer": "pso",
        "seed": 0,
        "particles": 4,
        "iterations": 2,
        "episode": {"duration": 3.0},
    }
    path.write_text(json.dumps(rec))
    assert load_record(path, spec) == rec
    path.write_text(json.dumps({**rec, "episode": {"duration": 10.0}}))
    with pytest.raises(ValueError, match="episode.duration is 10.0"):
        load_record(path, spec)


def test_summary_of_a_partial_campaign_counts_runs_per_cell():
    specs = _specs()
    rec = {
        "validated": {"mean_cm_s": 5.0, "spread_cm_s": 0.1},
        "best_fitness_cm_s": 6.0,
        "joints": [{"mode": "oscillation"}],
        "diverged_episodes": 0,
        "optimisation_s": 1.0,
        "evaluations": 8,
    }
    records = {
        specs[0].key: rec,
        specs[1].key: {**rec, "validated": {"mean_cm_s": 4.0, "spread_cm_s": 0}},
    }
    s = summarise(specs, records)
    assert s["budget"]["runs_done"] == 2 and s["budget"]["runs_planned"] == 4
    assert s["cells"]["SRZ"]["hybrid"]["runs"] == 1
    assert s["cells"]["SRZ"]["hybrid (pso-paper)"]["runs"] == 1
    assert s["significance"]["SRZ"]["hybrid (pso-paper)"]["n_hybrid"] == 1


def test_mann_whitney_one_sided():
    hi = [10.0, 11.0, 12.0, 13.0, 14.0]
    lo = [1.0, 2.0, 3.0, 4.0, 5.0]
    assert mann_whitney(hi, lo)["p"] < 0.01  # exact: 1 / C(10, 5)
    assert mann_whitney(lo, hi)["p"] > 0.99
    assert mann_whitney(hi, [])["p"] is None
