"""Cancel ends a job within a second, whatever its kind: a gait job between two progress
reports (a big swarm's iteration takes tens of seconds) included."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from studio.core.job_kinds import register_default_kinds
from studio.core.jobs import JobManager


def _children() -> list[int]:
    out = []
    for task in Path(f"/proc/{os.getpid()}/task").glob("*"):
        f = task / "children"
        out += [int(c) for c in f.read_text().split()] if f.is_file() else []
    return out


def _busy(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state not in ("Z", "X")


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="reads /proc")
def test_a_gait_job_stops_within_a_second_of_its_cancel():
    jobs = register_default_kinds(JobManager(max_running=1))
    try:
        params = {"robot": "PER", "mode": "hybrid", "particles": 200, "iterations": 50}
        job = jobs.submit("gait", {**params, "duration": 30.0, "seed": 0})
        deadline = time.monotonic() + 30
        while not (job.state == "running" and _children()):
            assert time.monotonic() < deadline, job.state
            time.sleep(0.05)
        children = _children()
        time.sleep(1.0)  # well inside the first iteration
        t0 = time.monotonic()
        jobs.cancel(job.id)
        jobs.wait(job.id, 10)
        took = time.monotonic() - t0
        assert job.state == "cancelled" and took < 1.0, (job.state, took)
        assert not any(_busy(c) for c in children)  # it uses no CPU any more
    finally:
        jobs.shutdown()


@pytest.mark.slow
@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="reads /proc")
def test_a_mujoco_assembly_stops_within_a_second_of_its_cancel():
    from planner.io.formats import recipe_to_json
    from planner.recipes.solver import solve_recipe
    from studio.core.job_kinds import mujoco_world_available

    if not mujoco_world_available():
        pytest.skip("no MuJoCo assembly world")
    from studio.core import service

    # the chair: about 9 s of job here (a 4-seed box is done in under 2 s, faster than a cancel)
    recipe = recipe_to_json(solve_recipe(list(service.load_template("chair")[1]), "SRZ", 30.0))
    jobs = register_default_kinds(JobManager(max_running=1))
    try:
        params = {"recipe": recipe, "world": "mujoco", "strategy": "reserve", "seed": 0}
        job = jobs.submit("assembly", params)
        deadline = time.monotonic() + 60
        while not (job.state == "running" and _children()):
            assert time.monotonic() < deadline, job.state
            time.sleep(0.05)
        children = _children()
        time.sleep(0.5)  # finding its build order, or building: no report comes in between
        t0 = time.monotonic()
        jobs.cancel(job.id)
        jobs.wait(job.id, 10)
        took = time.monotonic() - t0
        assert job.state == "cancelled" and took < 1.0, (job.state, took)
        assert not any(_busy(c) for c in children)
    finally:
        jobs.shutdown()
