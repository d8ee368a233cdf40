"""The solve pool: solves in forked children, a bounded number at once, 429 beyond its queue,
killed past their time limit; the API's recipe generation goes through it."""

from __future__ import annotations

import os
import threading
import time

import pytest
from fastapi.testclient import TestClient

from studio.core import solve_pool
from studio.core.jobs import JobManager
from studio.core.library import Library
from studio.core.solve_pool import Busy, SolvePool, TimedOut
from studio.web import api


def _nap(s: float) -> int:
    time.sleep(s)
    return os.getpid()


def test_a_solve_runs_in_a_child_of_its_own():
    pool = SolvePool(workers=1)
    assert pool.run(_nap, (0.0,), 5) != os.getpid()
    with pytest.raises(RuntimeError, match="ZeroDivisionError"):
        pool.run(divmod, (1, 0), 5)


def test_beyond_workers_and_queue_it_is_busy_at_once():
    pool = SolvePool(workers=1, queued=1)
    threads = [threading.Thread(target=pool.run, args=(_nap, (1.0,), 5)) for _ in range(2)]
    for t in threads:
        t.start()
    time.sleep(0.3)
    t0 = time.monotonic()
    with pytest.raises(Busy):
        pool.run(_nap, (0.0,), 5)
    assert time.monotonic() - t0 < 0.2
    assert pool.running == 1  # one solving, one waiting for it
    for t in threads:
        t.join()
    assert pool.run(_nap, (0.0,), 5) > 0


def test_a_solve_past_its_limit_is_killed(monkeypatch):
    monkeypatch.setattr(solve_pool, "GRACE_S", 0.2)
    t0 = time.monotonic()
    with pytest.raises(TimedOut):
        SolvePool(workers=1).run(_nap, (30.0,), 0.3)
    assert time.monotonic() - t0 < 2.0


def test_the_api_answers_429_when_the_pool_is_full(tmp_path, monkeypatch):
    monkeypatch.setattr(api, "_solve", lambda *args: _nap(1.0) and {"ok": False, "error": None})
    jobs = JobManager(max_running=1)
    app = api.create_app(Library(tmp_path / "l.sqlite3"), jobs, solve_pool=SolvePool(1, 0))
    client = TestClient(app, base_url="http://127.0.0.1")
    body = {"cells": [[0, 0, 0]], "time_limit_s": 5}
    first = threading.Thread(
        target=client.post, args=("/api/recipes/generate",), kwargs={"json": body}
    )
    first.start()
    time.sleep(0.3)
    try:
        r = client.post("/api/recipes/generate", json=body)
        assert r.status_code == 429 and "try again" in r.json()["detail"]
    finally:
        first.join()
        jobs.shutdown()
