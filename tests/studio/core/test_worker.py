"""The live-recipe worker: solves in the background, the newest edit supersedes older solves."""

from __future__ import annotations

import threading
import time

import pytest

from studio.core.recipe_worker import RecipeWorker
from studio.core.service import RecipeOutcome, generate_recipe

pytestmark = pytest.mark.usefixtures("cloud_tables")


def _slow_solver(log: list):
    def solve(cells, type_name):
        log.append(len(cells))
        time.sleep(0.3)
        out = RecipeOutcome(cells, type_name)
        out.error = {"code": "count", "message": f"{len(cells)}", "cells": [], "other_types": []}
        return out

    return solve


def test_newest_edit_wins_and_submit_never_blocks():
    results: list[tuple[int, int]] = []
    started: list[int] = []
    done = threading.Event()

    def on_result(gen, outcome):
        results.append((gen, len(outcome.cells)))
        done.set()

    w = RecipeWorker(on_result, solver=_slow_solver(started))
    t0 = time.perf_counter()
    for n in range(1, 21):  # a burst of 20 edits
        w.submit([(i, 0, 0) for i in range(n)], "SRZ")
    assert time.perf_counter() - t0 < 0.1  # the UI thread never waits for the solver
    assert w.wait_idle(10)
    w.stop()
    # only the newest request's result is delivered, and at most one stale solve ran
    assert results == [(20, 20)]
    assert started[-1] == 20 and len(started) <= 2


def test_solver_exception_is_reported_not_fatal():
    got = []

    def boom(cells, t):
        raise RuntimeError("kaput")

    w = RecipeWorker(lambda g, o: got.append(o), solver=boom)
    w.submit([(0, 0, 0)], "SRZ")
    assert w.wait_idle(5)
    assert got and got[0].error["code"] == "internal" and "kaput" in got[0].error["message"]
    w.submit([(0, 0, 0)], "SRZ")  # still alive
    assert w.wait_idle(5) and len(got) == 2
    w.stop()


def test_generate_recipe_reports_count_problem():
    out = generate_recipe([(0, 0, 0), (1, 0, 0), (2, 0, 0)], "SRZ", time_limit_s=2)
    assert not out.ok
    assert out.error["code"] in ("count", "unavailable")
    out = generate_recipe([], "SRZ")
    assert out.error["code"] == "count" and "empty" in out.error["message"]


@pytest.mark.slow
def test_lattice_assembly_job_runs_in_a_child_and_cancel_kills_it():
    import multiprocessing

    from studio.core import service
    from studio.core.editor import Bounds
    from studio.core.job_kinds import register_default_kinds
    from studio.core.jobs import JobManager
    from studio.ui.design_panel import centred

    if not service.feature_status()["assembly"]:
        pytest.skip("planner.worlds.assemble is not in this checkout yet")
    out = service.generate_recipe(
        centred(service.load_template("cube16")[1], Bounds()), "SRZ", time_limit_s=30
    )
    assert out.ok, out.error
    jobs = register_default_kinds(JobManager(max_running=1))
    try:
        params = {
            "recipe": out.recipe_json,
            "strategy": service.assembly_strategies()[0],
            "world": "lattice",
            "seed": 0,
        }
        job = jobs.submit("assembly", params)
        end = time.monotonic() + 60
        while len(job.stream) < 2 and job.state != "done" and time.monotonic() < end:
            time.sleep(0.01)
        assert job.stream and job.stream[0]["stream"] == "lattice"  # the header, from the child
        assert multiprocessing.active_children() or job.state == "done"
        jobs.cancel(job.id)
        job = jobs.wait(job.id, 30)
        assert job.state in ("cancelled", "done")
        time.sleep(0.2)
        assert not multiprocessing.active_children()  # the child is gone either way
        # a whole run through the child: its streamed records are the result's trace
        job = jobs.wait(jobs.submit("assembly", params).id, 300)
        assert job.state == "done", job.error
        records = [item["record"] for item in job.stream if "record" in item]
        assert len(records) == len(job.result["trace"])
    finally:
        jobs.shutdown()


def test_the_assembly_job_builds_another_cover_when_the_recipe_has_no_build_order(monkeypatch):
    # the sofa drawn in the studio, in small: the last seed of the design's own recipe can
    # never be approached (a fake map, whatever the order); the job must say so, assemble
    # another cover of the same cells, and return that recipe
    import planner.recipes.build_order as ao
    from planner.recipes.solver import solve_recipe
    from studio.core import job_kinds, service
    from studio.core.jobs import JobManager

    if not service.feature_status()["assembly"]:
        pytest.skip("planner.worlds.assemble is not in this checkout yet")
    cells = service.load_template("cube16")[1]
    first = solve_recipe(cells, "SRZ", time_limit_s=30.0)
    bad = set(first.seeds[-1].cells)
    monkeypatch.setattr(
        ao, "approach_map", lambda t, c, f, e: {} if set(c) == bad else {(0, 0, (-30, 0, 0)): 1}
    )
    monkeypatch.setattr(job_kinds, "IN_PROCESS", True)
    jobs = job_kinds.register_default_kinds(JobManager(max_running=1))
    messages: list[str] = []
    try:
        params = {"recipe": service.recipe_to_json(first), "strategy": "reserve", "seed": 0}
        job = jobs.submit("assembly", params, listener=lambda j, d: messages.append(j.message))
        job = jobs.wait(job.id, 300)
        assert job.state == "done", job.error
    finally:
        jobs.shutdown()
    res = job.result
    assert res["recipe_changed"] is True
    built = service.recipe_from_json(res["recipe"])
    assert sorted(built.cells) == sorted(first.cells)
    assert all(set(s.cells) != bad for s in built.seeds)
    assert any("cannot all be reached" in m for m in messages)
    assert res["success"], res["deadlock"]
    folded = {frozenset(map(tuple, r["cells_after"])) for r in res["trace"] if r["kind"] == "fold"}
    assert folded == {frozenset(s.cells) for s in built.seeds}  # it built the new cover
    from studio.ui.assembly_panel import result_figures

    assert "another cover" in result_figures(res)
