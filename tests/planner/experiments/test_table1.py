"""roombots table1's scheduling: every run once, in table order, whatever order they finish in."""

from __future__ import annotations

import pytest

import planner.experiments.table1 as table1
from planner.geometry.metamodule import TYPE_NAMES


def _fake_run(job):
    t, s, c = job
    return {"type": t, "strategy": s, "condition": c, "job": list(job)}


@pytest.mark.parametrize("workers", [1, 2])
def test_runs_come_back_once_each_in_table_order(monkeypatch, workers):
    monkeypatch.setattr(table1, "run_one", _fake_run)
    monkeypatch.setattr(table1, "prepare_type", str)  # picklable, for the pool
    seen = []
    runs = table1.run_table1(workers, lambda done, total: seen.append((done, total)))
    want = [
        (t, s, c) for t in TYPE_NAMES for s in table1.STRATEGY_COLUMNS for c in table1.CONDITIONS
    ]
    assert [(r["type"], r["strategy"], r["condition"]) for r in runs] == want
    assert seen == [(k, 48) for k in range(1, 49)]
    assert sorted(table1.LONGEST_FIRST) == sorted(TYPE_NAMES)


def test_long_runs_are_handed_out_first(monkeypatch):
    order = []
    monkeypatch.setattr(table1, "run_one", lambda job: order.append(job) or _fake_run(job))
    monkeypatch.setattr(table1, "prepare_type", lambda t: None)
    table1.run_table1(1)
    assert [j[0] for j in order[:12]] == ["PAR"] * 12
    assert [j[0] for j in order[-12:]] == [table1.LONGEST_FIRST[-1]] * 12
