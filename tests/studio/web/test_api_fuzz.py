"""The standing fuzz of the REST API (tests/api_fuzz.py): a few hundred bad requests across
every route of the OpenAPI schema, deterministic, in-process (loopback only): no 5xx, no row
written by a request that was refused, every design and room readable afterwards.
bench/bench_fuzz.py runs the same with thousands."""

from __future__ import annotations

import pytest
from fastapi.testclient import TestClient
from hypothesis import given, settings

from tests import api_fuzz

EXAMPLES = 300


@pytest.mark.slow
def test_bad_requests_never_get_a_5xx_nor_write(tmp_path):
    app, jobs, docs = api_fuzz.fuzz_app(tmp_path / "fuzz.sqlite3")
    client = TestClient(app, base_url="http://127.0.0.1", raise_server_exceptions=False)
    fuzz = api_fuzz.Fuzzer(client, tmp_path / "fuzz.sqlite3")
    openapi = client.get("/openapi.json").json()

    @settings(
        max_examples=EXAMPLES,
        deadline=None,
        derandomize=True,
        database=None,
        suppress_health_check=api_fuzz.SLOW_IS_FINE,
    )
    @given(api_fuzz.requests(openapi, docs))
    def one(req):
        fuzz.send(req, docs)
        assert not fuzz.failures, fuzz.failures[-1]

    try:
        one()
        fuzz.check_readable()
    finally:
        jobs.shutdown()
    assert not fuzz.failures, fuzz.failures[:5]
    report = fuzz.report()
    assert report["requests"] >= EXAMPLES and report["server_errors"] == 0
    # the poison reached the routes: most requests were refused, by the gate or the models
    assert sum(n for s, n in report["statuses"].items() if s in (400, 404, 413, 422)) > EXAMPLES / 2
