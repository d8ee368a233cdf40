"""The studio's REST API through a real ASGI client, a real SQLite file and a real job pool."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import pytest
import schemathesis
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, settings
from schemathesis.checks import not_a_server_error

from studio.core.job_kinds import register_default_kinds
from studio.core.jobs import JobManager
from studio.core.library import Library
from studio.web.api import create_app
from studio.web.guards import LOOPBACK_HOSTS

pytestmark = pytest.mark.usefixtures("cloud_tables")

_TMP = Path(tempfile.mkdtemp(prefix="roombots-api-"))
FUZZ_APP = create_app(
    Library(_TMP / "fuzz.sqlite3"),
    register_default_kinds(JobManager(1)),
    allowed_hosts=[*LOOPBACK_HOSTS, "testserver"],  # schemathesis's ASGI client's Host
)
SCHEMA = schemathesis.openapi.from_asgi("/openapi.json", FUZZ_APP).exclude(
    # solving (up to 60 s per request) and job starts are exercised by the tests below (the
    # room and reshape jobs by tests/studio/web/test_room_api.py)
    path_regex=r"^/api/(recipes/generate|jobs/(assembly|gait|room|reshape))$"
)


@pytest.mark.slow
@SCHEMA.parametrize()
@settings(max_examples=25, deadline=None, suppress_health_check=list(HealthCheck))
def test_fuzz_schema_never_500(case):
    """Property: any request the schema admits (or nearly) gets an answer, never a 5xx."""
    response = case.call()
    if response.status_code == 503:  # a planner feature not in this checkout: named, not a crash
        assert "not available" in response.json()["detail"]
        return
    case.validate_response(response, checks=[not_a_server_error])


@pytest.fixture()
def client(tmp_path):
    jobs = register_default_kinds(JobManager(max_running=1))
    app = create_app(Library(tmp_path / "lib.sqlite3"), jobs, max_body_bytes=20_000)
    jobs.register("sleep", _sleep_job)
    jobs.register("boom", _boom_job)
    with TestClient(app, base_url="http://127.0.0.1") as c:
        c.jobs = jobs  # type: ignore[attr-defined]
        yield c
    jobs.shutdown()


def _sleep_job(params, ctx):
    for n in range(int(params.get("steps", 50))):
        ctx.progress(n / 50, f"step {n}")
        time.sleep(0.02)
    return {"slept": True}


def _boom_job(params, ctx):
    raise RuntimeError("the solver exploded")


CELLS = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]


def test_openapi_lists_the_operations(client):
    paths = client.get("/openapi.json").json()["paths"]
    for p in ("/api/recipes/generate", "/api/designs", "/api/jobs/assembly", "/api/jobs/{job_id}"):
        assert p in paths


def test_shape_validate_and_bad_cells(client):
    r = client.post("/api/shapes/validate", json={"cells": CELLS})
    assert r.status_code == 200 and r.json() == {
        "count": 4,
        "size_cm": [44.0, 11.0, 11.0],
        "multiple_of_4": True,
    }
    r = client.post("/api/shapes/validate", json={"cells": [[0, 0, -1]]})
    assert r.status_code == 422 and "below the floor" in r.json()["detail"]
    r = client.post("/api/shapes/validate", json={"cells": [[0, 0, 0], [0, 0, 0]]})
    assert r.status_code == 422 and "twice" in r.json()["detail"]


def test_library_crud(client):
    r = client.post("/api/designs", json={"name": "stool", "cells": CELLS})
    assert r.status_code == 201
    d = r.json()
    assert client.post("/api/designs", json={"name": "stool", "cells": CELLS}).status_code == 409
    r = client.patch(f"/api/designs/{d['id']}", json={"name": "bench", "places": [{"x": 1}]})
    assert r.status_code == 200 and r.json()["name"] == "bench"
    assert [x["name"] for x in client.get("/api/designs").json()] == ["bench"]
    assert client.get(f"/api/designs/{d['id']}").json()["places"] == [{"x": 1}]
    assert client.delete(f"/api/designs/{d['id']}").status_code == 204
    assert client.get(f"/api/designs/{d['id']}").status_code == 404
    assert client.delete(f"/api/designs/{d['id']}").status_code == 404


def test_body_size_limit(client):
    big = {"name": "big", "cells": [[i % 90, i // 90, 0] for i in range(4000)]}
    r = client.post("/api/designs", json=big)
    assert r.status_code == 413
    assert client.get("/api/designs").json() == []


@pytest.mark.slow
def test_jobs_queue_progress_cancel_and_failure(client):
    jobs = client.jobs
    a = jobs.submit("sleep", {"steps": 50})
    b = jobs.submit("sleep", {"steps": 50})
    boom = jobs.submit("boom", {})
    # one worker: b waits in the queue while a runs
    time.sleep(0.2)
    assert client.get(f"/api/jobs/{a.id}").json()["state"] == "running"
    assert client.get(f"/api/jobs/{b.id}").json()["state"] == "queued"
    assert client.post(f"/api/jobs/{b.id}/cancel").json()["state"] == "cancelled"
    jobs.wait(a.id, 10)
    st = client.get(f"/api/jobs/{a.id}").json()
    assert st["state"] == "done" and st["progress"] == 1.0
    assert client.get(f"/api/jobs/{a.id}/result").json() == {"slept": True}
    jobs.wait(boom.id, 10)
    st = client.get(f"/api/jobs/{boom.id}").json()
    assert st["state"] == "failed" and "exploded" in st["error"]
    assert client.get(f"/api/jobs/{boom.id}/result").status_code == 409
    assert client.get("/api/health").json()["ok"]  # the server survived
    c = jobs.submit("sleep", {"steps": 500})
    time.sleep(0.2)
    client.post(f"/api/jobs/{c.id}/cancel")
    assert jobs.wait(c.id, 5).state == "cancelled"
    assert client.get("/api/jobs/nope").status_code == 404


@pytest.mark.slow
def test_gait_job_runs_with_progress(client):
    body = {"robot": "PER", "mode": "oscillation", "particles": 4, "iterations": 2, "duration": 3.0}
    r = client.post("/api/jobs/gait", json=body)
    assert r.status_code == 202
    job = client.jobs.wait(r.json()["id"], 120)
    assert job.state == "done", job.error
    res = client.get(f"/api/jobs/{job.id}/result").json()
    assert res["robot"] == "PER" and len(res["history_cm_s"]) == 2
    assert res["validated"]["mean_cm_s"] >= 0
    assert client.post("/api/jobs/gait", json={**body, "robot": "nope"}).status_code == 422


def test_bad_recipe_refused(client):
    r = client.post("/api/recipes/validate", json={"version": 1, "seeds": "lots"})
    assert r.status_code in (422, 503)
    r = client.post("/api/jobs/assembly", json={"recipe": {"seeds": 3}})
    assert r.status_code in (422, 503)
    assert client.get("/api/jobs").json() == []


def _recipe(client, cells=CELLS):
    r = client.post("/api/recipes/generate", json={"cells": cells, "type": "SRZ"})
    if r.status_code == 503:
        pytest.skip("recipes are not in this checkout")
    assert r.status_code == 200, r.text
    return r.json()["recipe"]


def test_assembly_job_streams_its_records(client):
    recipe = _recipe(client)
    r = client.post("/api/jobs/assembly", json={"recipe": recipe, "strategy": "reserve"})
    if r.status_code == 503:
        pytest.skip("planner.worlds.assemble is not in this checkout")
    assert r.status_code == 202, r.text
    job = client.jobs.wait(r.json()["id"], 120)
    assert job.state == "done", job.error
    res = client.get(f"/api/jobs/{job.id}/result").json()
    assert res["recipe_changed"] is False and "recipe" not in res  # its order works
    items, since = [], 0
    while True:  # page through the stream
        page = client.get(f"/api/jobs/{job.id}/stream", params={"since": since, "limit": 7}).json()
        items += page["items"]
        if page["next"] == since:
            break
        since = page["next"]
    header, records = items[0], [it["record"] for it in items[1:]]
    assert header["stream"] == "lattice" and header["starts"] == res["starts"]
    assert records == res["trace"]  # the stream is the trace, in the order it was computed
    assert client.get(f"/api/jobs/{job.id}").json()["streamed"] == len(items)
    world = client.post(
        "/api/jobs/assembly", json={"recipe": recipe, "world": "mujoco", "strategy": "reserve"}
    )
    from studio.core.job_kinds import mujoco_world_available

    if mujoco_world_available():
        assert world.status_code == 202
        client.post(f"/api/jobs/{world.json()['id']}/cancel")
    else:
        assert world.status_code == 422 and "not available" in world.json()["detail"]


def test_gait_job_for_the_design(client, tmp_path, monkeypatch):
    monkeypatch.setenv("ROOMBOTS_STUDIO_DATA", str(tmp_path))
    body = {
        "robot": "design",
        "mode": "oscillation",
        "particles": 2,
        "iterations": 1,
        "duration": 3.0,
    }
    r = client.post("/api/jobs/gait", json=body)
    assert r.status_code == 422 and "recipe" in r.json()["detail"]
    r = client.post("/api/jobs/gait", json={**body, "recipe": {"seeds": 3}})
    assert r.status_code in (422, 503)
    r = client.post("/api/jobs/gait", json={**body, "robot": "PER", "recipe": _recipe(client)})
    assert r.status_code == 422
    r = client.post("/api/jobs/gait", json={**body, "recipe": _recipe(client)})
    assert r.status_code == 202, r.text
    job = client.jobs.wait(r.json()["id"], 180)
    assert job.state == "done", job.error
    res = client.get(f"/api/jobs/{job.id}/result").json()
    # the structure file by its name, not by where it is on the server
    assert res["robot"].endswith(".structure.json") and "/" not in res["robot"]
    assert (tmp_path / "structures" / res["robot"]).is_file()
    assert job.result is not None and Path(job.result["robot"]).is_file()  # the UI's record
    assert len(res["history_cm_s"]) == 1
