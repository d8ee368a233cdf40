"""Who may drive the API: requests naming another Host are refused (DNS rebinding), job ids
cannot be guessed, and no answer names a path on the server."""

from __future__ import annotations

import re
import socket
import sqlite3
import threading
import time

import httpx
import pytest
import uvicorn
from fastapi.testclient import TestClient

from studio.core.jobs import JobManager
from studio.core.library import Library
from studio.web.api import create_app
from studio.web.guards import host_name, is_loopback, without_paths
from studio.web.server import ApiServer, allowed_hosts, start_api


@pytest.fixture()
def app(tmp_path):
    jobs = JobManager(max_running=1)
    jobs.register("sleep", lambda params, ctx: {"ok": True})
    yield create_app(Library(tmp_path / "lib.sqlite3"), jobs)
    jobs.shutdown()


@pytest.mark.parametrize(
    "host", ["evil.example", "127.0.0.1.evil.example", "testserver", "0.0.0.0"]
)
def test_another_host_is_refused_before_anything_is_read(app, tmp_path, host):
    client = TestClient(app, base_url=f"http://{host}")
    assert client.get("/api/health").status_code == 400
    r = client.post("/api/designs", json={"name": "rebound", "cells": []})
    assert r.status_code == 400 and "not allowed" in r.json()["detail"]
    db = sqlite3.connect(tmp_path / "lib.sqlite3")
    assert db.execute("SELECT count(*) FROM designs").fetchone()[0] == 0


@pytest.mark.parametrize(
    "base", ["http://127.0.0.1", "http://localhost:8000", "http://[::1]:8000", "http://LOCALHOST"]
)
def test_the_loopback_names_are_allowed(app, base):
    assert TestClient(app, base_url=base).get("/api/health").status_code == 200


def test_host_names_and_the_bound_host():
    assert host_name("[::1]:8000") == "::1" and host_name("Localhost:80") == "localhost"
    assert host_name("::1") == "::1"
    assert "0.0.0.0" not in allowed_hosts("0.0.0.0")
    assert "192.168.1.5" in allowed_hosts("192.168.1.5")
    assert "studio.lan" in allowed_hosts("0.0.0.0", ["studio.lan"])


def test_a_real_server_refuses_a_rebound_name(tmp_path):
    jobs = JobManager(max_running=1)
    api = start_api(Library(tmp_path / "lib.sqlite3"), jobs, "127.0.0.1", 0)
    try:
        url = f"http://127.0.0.1:{api.port}/api/health"
        assert httpx.get(url).status_code == 200
        assert httpx.get(url, headers={"host": f"evil.example:{api.port}"}).status_code == 400
    finally:
        api.stop()
        jobs.shutdown()


def test_job_ids_cannot_be_guessed():
    jobs = JobManager(max_running=1)
    jobs.register("sleep", lambda params, ctx: {"ok": True})
    try:
        ids = [jobs.submit("sleep", {}).id for _ in range(3)]
    finally:
        jobs.shutdown()
    assert len(set(ids)) == 3
    for job_id in ids:
        assert re.fullmatch(r"sleep-[A-Za-z0-9_-]{20,}", job_id), job_id
    assert not any(job_id.endswith(("-1", "-2", "-3")) for job_id in ids)


@pytest.mark.parametrize(
    ("text", "shown"),
    [
        (
            "/home/me/.local/share/roombots-studio/structures/chair-1.structure.json",
            "chair-1.structure.json",
        ),
        ("cannot read '/srv/x/y.json': gone", "cannot read 'y.json': gone"),
        (
            "16.05 cm/s, see http://127.0.0.1:8000/docs",
            "16.05 cm/s, see http://127.0.0.1:8000/docs",
        ),
        ("module A/B", "module A/B"),
    ],
)
def test_paths_are_cut_to_their_file_name(text, shown):
    assert without_paths({"a": [text]}) == {"a": [shown]}


def test_no_answer_names_a_server_folder(tmp_path):
    jobs = JobManager(max_running=1)

    def leaky(params, ctx):
        raise FileNotFoundError(f"[Errno 2] No such file: '{tmp_path}/secret/robot.json'")

    jobs.register("leaky", leaky)
    jobs.register("writes", lambda params, ctx: {"robot": str(tmp_path / "s" / "r.json")})
    client = TestClient(
        create_app(Library(tmp_path / "l.sqlite3"), jobs), base_url="http://127.0.0.1"
    )
    try:
        bad, good = jobs.submit("leaky", {}), jobs.submit("writes", {})
        jobs.wait(bad.id, 10)
        jobs.wait(good.id, 10)
        texts = [
            client.get(f"/api/jobs/{bad.id}").text,
            client.get(f"/api/jobs/{bad.id}/result").text,
            client.get("/api/jobs").text,
            client.get(f"/api/jobs/{good.id}/result").text,
        ]
    finally:
        jobs.shutdown()
    assert "robot.json" in texts[0] and "r.json" in texts[3]
    for text in texts:
        assert str(tmp_path) not in text, text


def test_a_refused_design_gait_writes_no_structure_file(tmp_path, monkeypatch):
    monkeypatch.setenv("ROOMBOTS_STUDIO_DATA", str(tmp_path))
    jobs = JobManager(max_running=1, max_queued=0)  # every job refused: the queue is full
    jobs.register("gait", lambda params, ctx: {})
    client = TestClient(
        create_app(Library(tmp_path / "l.sqlite3"), jobs), base_url="http://127.0.0.1"
    )
    cells = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]
    try:
        recipe = client.post("/api/recipes/generate", json={"cells": cells}).json()["recipe"]
        body = {"robot": "design", "recipe": recipe, "mode": "oscillation", "duration": 3.0}
        r = client.post("/api/jobs/gait", json=body)
    finally:
        jobs.shutdown()
    assert r.status_code == 429, r.text
    assert not (tmp_path / "structures").exists() or not any((tmp_path / "structures").iterdir())


def test_a_half_sent_body_gets_408_and_the_connection_back(tmp_path):
    jobs = JobManager(max_running=1)
    app = create_app(Library(tmp_path / "l.sqlite3"), jobs, body_timeout_s=0.5)
    config = uvicorn.Config(app, host="127.0.0.1", port=0, log_level="error", lifespan="off")
    server = uvicorn.Server(config)
    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    while not server.started:
        time.sleep(0.02)
    api = ApiServer(server, thread)
    try:
        with socket.create_connection(("127.0.0.1", api.port), timeout=5) as s:
            head = "POST /api/designs HTTP/1.1\r\nHost: 127.0.0.1\r\n"
            head += "Content-Type: application/json\r\nContent-Length: 100\r\n\r\n"
            s.sendall(head.encode() + b'{"name": "slow"')
            t0 = time.monotonic()
            answer = s.recv(4096).decode()
            took = time.monotonic() - t0
        assert answer.startswith("HTTP/1.1 408"), answer
        assert took < 3.0
        assert httpx.get(f"http://127.0.0.1:{api.port}/api/designs").json() == []
    finally:
        api.stop()
        jobs.shutdown()


@pytest.mark.parametrize(
    "content_type",
    ["text/plain", "application/x-www-form-urlencoded", "multipart/form-data; boundary=x"],
)
def test_a_cross_site_simple_body_is_refused_by_every_route(app, tmp_path, content_type):
    """What a page on another site can send without a preflight is never taken as JSON."""
    client = TestClient(app, base_url="http://127.0.0.1")
    body = b'{"name": "x", "cells": [], "room": {}}'
    for path, item in app.openapi()["paths"].items():
        for method, op in item.items():
            if "requestBody" in op:
                url = path.replace("{design_id}", "1").replace("{room_id}", "1")
                r = client.request(
                    method, url, content=body, headers={"content-type": content_type}
                )
                assert r.status_code == 422, (method, path, r.status_code)
    db = sqlite3.connect(tmp_path / "lib.sqlite3")
    assert db.execute("SELECT count(*) FROM designs").fetchone()[0] == 0


def test_with_a_token_only_requests_that_carry_it_are_answered(tmp_path):
    jobs = JobManager(max_running=1)
    token = "t0ken-of-the-studio-xyz"
    app = create_app(Library(tmp_path / "l.sqlite3"), jobs, token=token)
    client = TestClient(app, base_url="http://127.0.0.1")
    try:
        assert client.get("/api/health").status_code == 401
        assert (
            client.get("/api/health", headers={"authorization": "Bearer nope"}).status_code == 401
        )
        r = client.post("/api/designs", json={"name": "x", "cells": []})
        assert r.status_code == 401 and "token" in r.json()["detail"]
        for headers in ({"authorization": f"Bearer {token}"}, {"x-roombots-token": token}):
            assert client.get("/api/health", headers=headers).status_code == 200
    finally:
        jobs.shutdown()
    assert (
        sqlite3.connect(tmp_path / "l.sqlite3")
        .execute("SELECT count(*) FROM designs")
        .fetchone()[0]
        == 0
    )


def test_which_hosts_are_loopback():
    assert is_loopback("127.0.0.1") and is_loopback("localhost") and is_loopback("::1")
    assert not is_loopback("0.0.0.0") and not is_loopback("192.168.1.5") and not is_loopback("::")


def _state_changing_routes(app):
    for path, item in app.openapi()["paths"].items():
        for method in item:
            if method.upper() in ("POST", "PUT", "PATCH", "DELETE"):
                yield method, path.replace("{design_id}", "1").replace("{room_id}", "1")


def test_another_sites_page_changes_nothing(tmp_path):
    """A cross-site text/plain POST (what a page elsewhere sends without a preflight) gets
    403 on every state-changing route, a job's cancel included; the studio's pages and
    clients that send no Origin are answered."""
    jobs = JobManager(max_running=1)
    release = threading.Event()
    jobs.register("sleep", lambda params, ctx: {"ok": release.wait(20)})
    app = create_app(Library(tmp_path / "lib.sqlite3"), jobs)
    client = TestClient(app, base_url="http://127.0.0.1")
    try:
        job = jobs.submit("sleep", {})
        evil = {"origin": "http://evil.example", "content-type": "text/plain"}
        routes = [*_state_changing_routes(app), ("post", f"/api/jobs/{job.id}/cancel")]
        for method, url in routes:
            r = client.request(method, url, content=b'{"name": "x", "cells": []}', headers=evil)
            assert r.status_code == 403, (method, url, r.status_code)
        assert jobs.get(job.id).state not in ("cancelling", "cancelled")
        for origin in ("http://127.0.0.1:8080", "http://localhost:8000"):
            r = client.post("/api/shapes/validate", json={"cells": []}, headers={"origin": origin})
            assert r.status_code != 403
        assert client.post(f"/api/jobs/{job.id}/cancel").status_code == 200  # no Origin: a script
        assert (
            client.get("/api/health", headers={"origin": "http://evil.example"}).status_code == 200
        )
    finally:
        release.set()
        jobs.shutdown()
    db = sqlite3.connect(tmp_path / "lib.sqlite3")
    assert db.execute("SELECT count(*) FROM designs").fetchone()[0] == 0


def _read_response(s: socket.socket) -> bytes:
    """One whole HTTP response (head and Content-Length body): the head and the body may come
    in separate segments, and a leftover body would be read as the next response."""
    data = b""
    while b"\r\n\r\n" not in data:
        chunk = s.recv(4096)
        if not chunk:
            return data
        data += chunk
    head, _, body = data.partition(b"\r\n\r\n")
    length = 0
    for line in head.split(b"\r\n")[1:]:
        name, _, value = line.partition(b":")
        if name.strip().lower() == b"content-length":
            length = int(value)
    while len(body) < length:
        chunk = s.recv(4096)
        if not chunk:
            break
        body += chunk
    return head + b"\r\n\r\n" + body


def test_a_half_sent_request_head_is_dropped_within_the_header_timeout(tmp_path, monkeypatch):
    from studio.web.header_timeout import HeaderTimeoutH11

    monkeypatch.setattr(HeaderTimeoutH11, "header_timeout_s", 1.0)
    jobs = JobManager(max_running=1)
    api = start_api(Library(tmp_path / "lib.sqlite3"), jobs, "127.0.0.1", 0)
    try:
        with socket.create_connection(("127.0.0.1", api.port), timeout=10) as s:
            t0 = time.monotonic()
            s.sendall(b"GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\n")
            closed = False
            for _ in range(8):  # a header line trickled in every 0.4 s: each byte is no reprieve
                time.sleep(0.4)
                try:
                    s.sendall(b"X-Slow: 1\r\n")
                except OSError:
                    closed = True
                    break
            if not closed:
                s.settimeout(5)
                closed = s.recv(100) == b""
            took = time.monotonic() - t0
        assert closed and took < 3.5, took
        with socket.create_connection(("127.0.0.1", api.port), timeout=10) as s:
            for _ in range(2):  # keep-alive: each request's head in time is answered
                s.sendall(b"GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")
                assert _read_response(s).startswith(b"HTTP/1.1 200")
                time.sleep(0.6)
    finally:
        api.stop()
        jobs.shutdown()


def test_with_a_token_docs_open_from_the_printed_link(tmp_path):
    jobs = JobManager(max_running=1)
    token = "t0ken-of-the-studio-xyz"
    app = create_app(Library(tmp_path / "l.sqlite3"), jobs, token=token)
    client = TestClient(app, base_url="http://127.0.0.1", follow_redirects=False)
    try:
        assert client.get("/docs").status_code == 401
        assert client.get("/docs?token=wrong").status_code == 401
        r = client.get(f"/docs?token={token}")
        assert r.status_code == 303 and r.headers["location"] == "/docs"
        assert (
            "HttpOnly" in r.headers["set-cookie"] and "SameSite=Strict" in r.headers["set-cookie"]
        )
        page = client.get("/docs")  # the client keeps the cookie, as a browser does
        assert page.status_code == 200 and "swagger" in page.text.lower()
        assert client.get("/openapi.json").status_code == 200
        assert client.get("/api/health").status_code == 200
        # the cookie does not make another site's request the user's
        r = client.post(
            "/api/designs",
            json={"name": "x", "cells": []},
            headers={"origin": "http://evil.example"},
        )
        assert r.status_code == 403
    finally:
        jobs.shutdown()
