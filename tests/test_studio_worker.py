"""The live-recipe worker: solves in the background, the newest edit supersedes older solves."""

from __future__ import annotations

import threading
import time

from studio.recipe_worker import RecipeWorker
from studio.service import RecipeOutcome, generate_recipe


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
