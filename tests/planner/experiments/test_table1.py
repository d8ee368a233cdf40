"""roombots table1's scheduling: every run once, in table order, whatever order they finish in."""

from __future__ import annotations

import pytest

import planner.experiments.table1 as table1
from planner.geometry.metamodule import TYPE_NAMES


def _fake_run(job):
    m, t, s, c = job
    return {"mode": m, "type": t, "strategy": s, "condition": c, "job": list(job)}


def _prepare(type_name, modes=()):
    return None


@pytest.mark.parametrize("workers", [1, 2])
def test_runs_come_back_once_each_in_table_order(monkeypatch, workers):
    monkeypatch.setattr(table1, "run_one", _fake_run)
    monkeypatch.setattr(table1, "prepare_type", _prepare)  # picklable, for the pool
    seen = []
    runs = table1.run_table1(workers, lambda done, total: seen.append((done, total)))
    want = [
        (m, t, s, c)
        for m in table1.MODES
        for t in TYPE_NAMES
        for s in table1.MODE_STRATEGIES[m]
        for c in table1.CONDITIONS
    ]
    assert [(r["mode"], r["type"], r["strategy"], r["condition"]) for r in runs] == want
    assert len(want) == 36 + 36 + 12
    assert seen == [(k, len(want)) for k in range(1, len(want) + 1)]
    assert sorted(table1.LONGEST_FIRST) == sorted(TYPE_NAMES)


def test_long_runs_are_handed_out_first(monkeypatch):
    order = []
    monkeypatch.setattr(table1, "run_one", lambda job: order.append(job) or _fake_run(job))
    monkeypatch.setattr(table1, "prepare_type", _prepare)
    table1.run_table1(1, modes=("augmented", "ours"))
    assert [j[1] for j in order[:12]] == ["PAR"] * 12
    assert [j[1] for j in order[-12:]] == [table1.LONGEST_FIRST[-1]] * 12


def test_a_mode_runs_its_strategies_only():
    with pytest.raises(ValueError, match="mode 'paper' runs greedy, slope, step"):
        table1.run_one(("paper", "SRZ", "reserve", 0))
    with pytest.raises(ValueError, match="unknown mode"):
        table1.run_table1(1, modes=("papers",))  # type: ignore[arg-type]
