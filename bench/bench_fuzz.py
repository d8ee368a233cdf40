"""The REST API fuzzed from its OpenAPI schema (tests/api_fuzz.py) at scale: thousands of bad
requests (NaN, Infinity, surrogates, deep nesting, huge arrays, wrong types, broken bodies)
across every route, sent over HTTP to a real server on 127.0.0.1 (or in-process with
--in-process). Prints the counts: requests, answers by status and by kind of poison, 5xx
answers, rows written by refused requests, designs and rooms unreadable afterwards. Then
(over HTTP) cross-site requests: every state-changing route sent a text/plain body with
another site's Origin, counted by status (all must be 403); and slow request heads: N
connections that trickle a header line every 0.5 s, each timed until the server drops it (all
must be dropped within the header limit + 1 s).

Run: .venv/bin/python bench/bench_fuzz.py [--requests 5000] [--seed 0] [--in-process]
Exits 1 when any property failed.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import httpx  # noqa: E402
from hypothesis import given, settings  # noqa: E402
from hypothesis import seed as hseed  # noqa: E402

from studio.web.header_timeout import HEADER_TIMEOUT_S as HEADER_LIMIT_S  # noqa: E402
from tests import api_fuzz  # noqa: E402


def main() -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n")[0])
    ap.add_argument("--requests", type=int, default=5000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--in-process", action="store_true", help="ASGI in-process, no socket")
    args = ap.parse_args()
    db = Path(tempfile.mkdtemp(prefix="roombots-fuzz-")) / "fuzz.sqlite3"
    app, jobs, docs = api_fuzz.fuzz_app(db)
    server = None
    if args.in_process:
        from fastapi.testclient import TestClient

        client = TestClient(app, base_url="http://127.0.0.1", raise_server_exceptions=False)
    else:
        import uvicorn

        from studio.web.header_timeout import HeaderTimeoutH11
        from studio.web.server import ApiServer

        config = uvicorn.Config(
            app, host="127.0.0.1", port=0, log_level="error", lifespan="off", http=HeaderTimeoutH11
        )
        server = _serve(ApiServer, uvicorn.Server(config))
        client = httpx.Client(base_url=f"http://127.0.0.1:{server.port}", timeout=60)
    fuzz = api_fuzz.Fuzzer(client, db)
    openapi = client.get("/openapi.json").json()

    @hseed(args.seed)
    @settings(
        max_examples=args.requests,
        deadline=None,
        database=None,
        suppress_health_check=api_fuzz.SLOW_IS_FINE,
    )
    @given(api_fuzz.requests(openapi, docs))
    def one(req: api_fuzz.Request) -> None:
        fuzz.send(req, docs)

    t0 = time.perf_counter()
    one()
    wall = time.perf_counter() - t0
    fuzz.check_readable()
    cross = _cross_site(client, openapi, args.seed)
    slow = _slow_heads(server.port, 20) if server is not None else []
    designs = len(client.get("/api/designs").json())
    rooms = len(client.get("/api/rooms").json())
    jobs.shutdown()
    if server is not None:
        server.stop()
    report = fuzz.report()
    refused = sum(n for s, n in report["statuses"].items() if not 200 <= s < 300)
    print(f"requests: {report['requests']} in {wall:.1f} s ({report['requests'] / wall:.0f}/s)")
    print(f"  over {'ASGI in-process' if args.in_process else 'HTTP to 127.0.0.1'}")
    print(f"  answers by status: {json.dumps(report['statuses'])}")
    print(f"  refused (not 2xx): {refused}")
    print(f"  by kind of poison: {json.dumps(report['kinds'])}")
    print(f"  5xx answers: {report['server_errors']}")
    print(
        f"  property failures (5xx, a row written by a refused request, not JSON, unreadable"
        f" design or room): {report['failures']}"
    )
    print(f"  afterwards: {designs} designs and {rooms} rooms in the library, each read back")
    print(f"cross-site (text/plain, another Origin) by status: {json.dumps(cross)}")
    bad_cross = sum(n for st, n in cross.items() if st != 403)
    limit = HEADER_LIMIT_S + 1.0
    if slow:
        print(
            f"slow request heads: {len(slow)} connections, held {min(slow):.1f}-{max(slow):.1f} s"
            f" before the server dropped them (limit {HEADER_LIMIT_S:g} s)"
        )
    for line in fuzz.failures[:10]:
        print(f"  FAIL {line}")
    return 1 if fuzz.failures or bad_cross or any(t > limit for t in slow) else 0


ORIGINS = ("http://evil.example", "null", "http://127.0.0.1.evil.example", "https://x.test:8080")


def _cross_site(client, openapi: dict, seed: int) -> dict[int, int]:
    """Every state-changing route, once per foreign Origin, with a text/plain JSON-ish body."""
    import random

    rng = random.Random(seed)
    counts: dict[int, int] = {}
    for path, item in openapi["paths"].items():
        for method in item:
            if method.upper() not in ("POST", "PUT", "PATCH", "DELETE"):
                continue
            for origin in ORIGINS:
                url = path.replace("{design_id}", str(rng.randint(1, 5)))
                url = url.replace("{room_id}", str(rng.randint(1, 5)))
                url = url.replace("{job_id}", "assembly-" + "x" * 22)
                r = client.request(
                    method,
                    url,
                    content=b'{"name": "x", "cells": [[0, 0, 0]]}',
                    headers={"origin": origin, "content-type": "text/plain"},
                )
                counts[r.status_code] = counts.get(r.status_code, 0) + 1
    return dict(sorted(counts.items()))


def _slow_heads(port: int, n: int) -> list[float]:
    """Seconds each of ``n`` concurrent slow-header connections was held open by the server."""
    import select
    import socket
    import threading

    held: list[float] = []

    def one() -> None:
        # a header line every 0.5 s; the close is seen when the socket reads end of file
        # (polled every 0.05 s: a send after the close still succeeds once, so waiting for a
        # send to fail would count up to a second too much)
        with socket.create_connection(("127.0.0.1", port), timeout=30) as s:
            t0 = time.monotonic()
            s.sendall(b"GET /api/health HTTP/1.1\r\nHost: 127.0.0.1\r\n")
            next_line = t0 + 0.5
            try:
                while time.monotonic() - t0 < 60.0:
                    readable, _, _ = select.select([s], [], [], 0.05)
                    if readable and s.recv(4096) == b"":
                        break
                    if time.monotonic() >= next_line:
                        s.sendall(b"X-Slow: 1\r\n")
                        next_line += 0.5
            except OSError:
                pass
            held.append(time.monotonic() - t0)

    threads = [threading.Thread(target=one) for _ in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    return held


def _serve(api_server_cls, server):
    import threading

    thread = threading.Thread(target=server.run, daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while not server.started:
        if time.monotonic() > deadline:
            raise TimeoutError("the API server did not start")
        time.sleep(0.02)
    return api_server_cls(server, thread)


if __name__ == "__main__":
    sys.exit(main())
