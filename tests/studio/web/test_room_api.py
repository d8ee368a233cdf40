"""The rooms of the REST API and their jobs, through a real ASGI client, a real SQLite file and a
real job pool: bad input answers 4xx naming the field and saves or starts nothing."""

from __future__ import annotations

import copy
import time

import pytest
from fastapi.testclient import TestClient

from studio.core.job_kinds import register_default_kinds
from studio.core.jobs import JobManager
from studio.core.library import Library
from studio.web.api import create_app

pytestmark = pytest.mark.usefixtures("cloud_tables")

ROOM = {
    "format": "roombots-room",
    "version": 1,
    "name": "two cubes",
    "type": "SRZ",
    "floor": {"min": [0, 0], "max": [16, 18]},
    "walls": [{"min": [-1, 18, 0], "max": [16, 18, 5]}],
    "obstacles": [],
    "storage": {"min": [0, 0], "max": [16, 9]},
    "pieces": [
        {"name": "left", "design": {"template": "cube16"}, "at": [2, 12], "yaw": 0},
        {"name": "right", "design": {"template": "cube16"}, "at": [9, 12], "yaw": 0},
    ],
}
"""Two cube stools (4 x 2 x 2 cells, 4 metamodules each) in front of a wall."""
CELLS = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]


@pytest.fixture()
def client(tmp_path):
    jobs = register_default_kinds(JobManager(max_running=1))
    lib = Library(tmp_path / "lib.sqlite3")
    with TestClient(create_app(lib, jobs), base_url="http://127.0.0.1") as c:
        c.library = lib  # type: ignore[attr-defined]
        c.jobs = jobs  # type: ignore[attr-defined]
        yield c
    jobs.shutdown()


def room(**changes):
    out = copy.deepcopy(ROOM)
    out.update(changes)
    return out


def test_openapi_lists_the_room_operations(client):
    paths = client.get("/openapi.json").json()["paths"]
    for p in ("/api/rooms", "/api/rooms/{room_id}", "/api/jobs/room", "/api/jobs/reshape"):
        assert p in paths


def test_room_crud(client):
    r = client.post("/api/rooms", json={"room": ROOM})
    assert r.status_code == 201, r.text
    saved = r.json()
    assert saved["name"] == "two cubes" and saved["room"] == ROOM
    rid = saved["id"]
    assert client.post("/api/rooms", json={"room": ROOM}).status_code == 409
    assert client.post("/api/rooms", json={"room": ROOM, "overwrite": True}).json()["id"] == rid
    listed = client.get("/api/rooms").json()
    assert [(x["id"], x["name"], x["type"], x["pieces"]) for x in listed] == [
        (rid, "two cubes", "SRZ", 2)
    ]
    assert client.get(f"/api/rooms/{rid}").json()["room"] == ROOM
    one = room(pieces=ROOM["pieces"][:1])
    p = client.patch(f"/api/rooms/{rid}", json={"name": "den", "room": one})
    assert p.status_code == 200, p.text
    assert p.json()["name"] == "den" and p.json()["room"] == {**one, "name": "den"}
    assert client.post("/api/rooms", json={"room": ROOM, "name": "den"}).status_code == 409
    other = client.post("/api/rooms", json={"room": ROOM, "name": "attic"}).json()["id"]
    assert client.patch(f"/api/rooms/{other}", json={"name": "den"}).status_code == 409
    assert client.delete(f"/api/rooms/{rid}").status_code == 204
    assert client.get(f"/api/rooms/{rid}").status_code == 404
    assert client.delete(f"/api/rooms/{rid}").status_code == 404
    assert client.patch(f"/api/rooms/{rid}", json={"name": "x"}).status_code == 404


def test_bad_rooms_name_the_field_and_save_nothing(client):
    overlapping = room()
    overlapping["pieces"][1]["at"] = [4, 12]
    r = client.post("/api/rooms", json={"room": overlapping})
    assert r.status_code == 422
    body = r.json()
    assert body["field"] == "pieces[1].at" and body["piece"] == "right"
    assert "overlaps 'left'" in body["detail"] and [4, 12, 0] in body["cells"]
    for bad, field in (
        (room(format="roombots-shape"), "format"),
        (room(type="XYZ"), "type"),
        (room(storage={"min": [0, 0], "max": [0, 9]}), "storage.max"),
        (room(pieces=[{"name": "a", "design": {"template": "nope"}, "at": [2, 12]}]), "template"),
        (room(pieces=[{"name": "a", "design": {"library": "nope"}, "at": [2, 12]}]), "library"),
        (room(pieces=[{"name": "a", "design": {"template": "cube16"}, "at": [2, 12], "yaw": 45}]),
         "pieces[0].yaw"),
    ):  # fmt: skip
        r = client.post("/api/rooms", json={"room": bad})
        assert r.status_code == 422, (field, r.text)
        assert field in (r.json().get("field") or "") + r.json()["detail"], r.json()
    assert client.post("/api/rooms", json={"room": ROOM, "extra": 1}).status_code == 422
    assert client.get("/api/rooms").json() == []
    rid = client.post("/api/rooms", json={"room": ROOM}).json()["id"]
    assert client.patch(f"/api/rooms/{rid}", json={"room": overlapping}).status_code == 422
    assert client.get(f"/api/rooms/{rid}").json()["room"] == ROOM  # unchanged


def test_library_designs_in_rooms(client):
    lib = client.library
    lib.save("bar", [[i, j, k] for i in range(4) for j in range(2) for k in range(2)])
    doc = room()
    doc["pieces"][0]["design"] = {"library": "bar"}
    r = client.post("/api/rooms", json={"room": doc})
    assert r.status_code == 201, r.text
    assert r.json()["room"]["pieces"][0]["design"] == {"library": "bar"}  # kept a reference


def test_room_job_inputs_are_checked_before_anything_starts(client):
    for body, field in (
        ({"room": ROOM, "strategy": "nope"}, "strategy"),
        ({"room": room(pieces=[])}, "room.pieces"),
        ({}, "room"),
        ({"room": ROOM, "room_id": 1}, "room"),
        ({"room_id": 99}, "room_id"),
        ({"room": ROOM, "fail": 5}, "fail"),
    ):
        r = client.post("/api/jobs/room", json=body)
        assert r.status_code == 422, (body, r.text)
        assert field in str(r.json()["detail"]), r.json()
    for body, field in (
        ({"room": ROOM, "piece": "sofa"}, "piece"),
        ({"room": ROOM, "piece": "left", "to": {"template": "nope"}}, "nope"),
        ({"room": ROOM, "piece": "left", "to": {"library": "nope"}}, "to"),
        ({"room": ROOM, "piece": "left", "at": [1, 2, 45]}, "yaw"),
        ({"room": ROOM, "piece": "left", "at": [1, 2]}, "at"),
    ):
        r = client.post("/api/jobs/reshape", json=body)
        assert r.status_code == 422, (body, r.text)
        assert field in str(r.json()["detail"]), r.json()
    from studio.core.room_jobs import mujoco_rooms_available

    if not mujoco_rooms_available():  # listed, refused in words
        r = client.post("/api/jobs/room", json={"room": ROOM, "world": "mujoco"})
        assert r.status_code == 422 and "world: 'mujoco' is not available" in r.json()["detail"]
    assert client.get("/api/jobs").json() == []


def _finish(client, job_id: str, timeout_s: float) -> dict:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        status = client.get(f"/api/jobs/{job_id}").json()
        if status["state"] in ("done", "failed", "cancelled"):
            return status
        time.sleep(0.5)
    raise AssertionError(f"job {job_id} still {status['state']} after {timeout_s} s")


@pytest.mark.slow
def test_room_job_streams_and_builds_a_stored_room(client):
    rid = client.post("/api/rooms", json={"room": ROOM}).json()["id"]
    r = client.post("/api/jobs/room", json={"room_id": rid, "strategy": "reserve"})
    assert r.status_code == 202, r.text
    status = _finish(client, r.json()["id"], 600)
    assert status["state"] == "done", status["error"]
    res = client.get(f"/api/jobs/{status['id']}/result").json()
    assert res["success"] and set(res["pieces"]) == {"left", "right"}
    items = client.get(f"/api/jobs/{status['id']}/stream", params={"limit": 2000}).json()["items"]
    header, records = items[0], items[1:]
    assert header["stream"] == "lattice" and header["type"] == "SRZ"
    assert header["starts"] == res["starts"]
    assert [it["record"] for it in records] == res["trace"][: len(records)]
    assert len(records) == min(len(res["trace"]), 1999)


@pytest.mark.slow
def test_reshape_and_move_jobs(client):
    r = client.post(
        "/api/jobs/reshape", json={"room": ROOM, "piece": "right", "to": {"template": "stool"}}
    )
    assert r.status_code == 202, r.text
    status = _finish(client, r.json()["id"], 600)
    assert status["state"] == "done", status["error"]
    res = client.get(f"/api/jobs/{status['id']}/result").json()
    assert res["success"], res["deadlock"]
    assert res["from_storage"] == 3  # a stool is 7 metamodules, the cube 4
    assert res["room_after"]["pieces"][1]["design"] == {"template": "stool"}
    header = client.get(f"/api/jobs/{status['id']}/stream", params={"limit": 1}).json()
    assert header["items"][0]["starts"] == res["starts"]
    # a move: the piece's own design at another corner, the other piece standing
    r = client.post("/api/jobs/reshape", json={"room": ROOM, "piece": "left", "at": [1, 12, 0]})
    status = _finish(client, r.json()["id"], 600)
    res = client.get(f"/api/jobs/{status['id']}/result").json()
    assert res["success"] and res["kept_metamodules"] >= 1
    assert res["room_after"]["pieces"][0]["at"] == [1, 12]
    # a move into the wall's gap is refused before it starts
    r = client.post("/api/jobs/reshape", json={"room": ROOM, "piece": "left", "at": [2, 15, 0]})
    assert r.status_code == 422 and r.json()["field"] == "pieces[0].at"
