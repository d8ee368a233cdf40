"""Bad input to the REST API: never a 500, never saved, and the error bodies stay bounded."""

from __future__ import annotations

import json
import sqlite3

import pytest
from fastapi.testclient import TestClient

from studio.core import strict_json
from studio.core.jobs import JobManager
from studio.core.library import Library, LibraryError
from studio.web.api import MAX_BODY_BYTES, create_app

DEEP = "[" * 600 + "]" * 600


@pytest.fixture()
def api(tmp_path):
    lib = Library(tmp_path / "lib.sqlite3")
    jobs = JobManager(max_running=1)
    app = create_app(lib, jobs)
    with TestClient(app, base_url="http://127.0.0.1", raise_server_exceptions=False) as c:
        c.db = tmp_path / "lib.sqlite3"  # type: ignore[attr-defined]
        yield c
    jobs.shutdown()


def _post(client, path, raw: str, method: str = "POST"):
    return client.request(method, path, content=raw, headers={"content-type": "application/json"})


def _rows(client) -> int:
    return sqlite3.connect(client.db).execute("SELECT count(*) FROM designs").fetchone()[0]


@pytest.mark.parametrize(
    ("path", "raw"),
    [
        ("/api/shapes/validate", '{"cells": [[NaN, 0, 0]]}'),
        ("/api/shapes/validate", '{"cells": [[-Infinity, 0, 0]]}'),
        ("/api/shapes/validate", '{"cells": [[1e999, 0, 0]]}'),
        ("/api/jobs/gait", '{"duration": Infinity}'),
        ("/api/recipes/generate", '{"cells": [[0, 0, 0]], "time_limit_s": NaN}'),
        ("/api/shapes/validate", '{"name": "\\ud800", "cells": []}'),
        ("/api/shapes/import", '{"format": "roombots-shape", "version": 1, "name": "\\ud800"}'),
        ("/api/recipes/import", '{"name": "\\udfff"}'),
        ("/api/designs", '{"name": "\\ud800", "cells": []}'),
        ("/api/designs", '{"name": "g", "cells": [], "gaits": [{"a": "\\ud800"}]}'),
        ("/api/designs", '{"name": "k", "cells": [], "gaits": [{"\\ud800": 1}]}'),
        ("/api/designs", '{"name": "p", "cells": [], "places": [{"a": ' + DEEP + "}]}"),
        ("/api/shapes/validate", "[" * 950 + "]" * 950),
        ("/api/shapes/validate", "[" * 100_000),
        ("/api/rooms", '{"room": {"name": "\\ud800"}}'),
        ("/api/designs", b'{"name": "\xff\xfe", "cells": []}'),
    ],
)
def test_bad_json_is_refused_before_anything_runs(api, path, raw):
    r = _post(api, path, raw)
    assert r.status_code == 422, r.text
    assert isinstance(r.json()["detail"], str) and len(r.text) < 500
    assert _rows(api) == 0


@pytest.mark.parametrize("bad", ["true", '"2"', "1.0", "1001", "-1001"])
def test_coordinates_are_strict_integers_within_the_files_limit(api, bad):
    for path in ("/api/shapes/validate", "/api/shapes/export", "/api/designs"):
        r = _post(api, path, f'{{"name": "x", "cells": [[{bad}, 0, 0]]}}')
        assert r.status_code == 422, (path, bad, r.text)
    assert _rows(api) == 0
    ok = api.post("/api/shapes/validate", json={"cells": [[1000, 0, 0]]})
    assert ok.status_code == 200


def test_an_exported_shape_imports_again(api):
    doc = api.post("/api/shapes/export", json={"name": "far", "cells": [[-1000, 0, 1000]]}).json()
    r = api.post("/api/shapes/import", json=doc)
    assert r.status_code == 200 and r.json()["cells"] == [[-1000, 0, 1000]]


@pytest.mark.parametrize("name", ["a\u202eb", "bell\u0007", "esc\x1b[31m", "tab\there", "\u200f"])
def test_names_are_printable_text(api, name):
    assert api.post("/api/designs", json={"name": name, "cells": []}).status_code == 422
    assert api.post("/api/shapes/export", json={"name": name, "cells": []}).status_code == 422
    assert _rows(api) == 0
    d = api.post("/api/designs", json={"name": "ok", "cells": []}).json()
    assert api.patch(f"/api/designs/{d['id']}", json={"name": name}).status_code == 422
    assert api.get(f"/api/designs/{d['id']}").json()["name"] == "ok"
    assert (
        api.post("/api/designs", json={"name": "chaise longue é", "cells": []}).status_code == 201
    )


def test_a_design_with_a_bad_recipe_is_not_saved(api):
    r = api.post("/api/designs", json={"name": "r", "cells": [], "recipe": {"seeds": 3}})
    assert r.status_code in (422, 503) and _rows(api) == 0


def test_validation_errors_do_not_echo_their_input(api):
    huge = "x" * 50_000
    r = api.post("/api/shapes/validate", json={"cells": [[huge, 0, 0]] * 30, huge: 1})
    assert r.status_code == 422
    assert len(r.text) < 20_000 and huge not in r.text
    errors = r.json()["detail"]
    assert all(set(e) == {"type", "loc", "msg"} for e in errors)


def test_a_chunked_body_over_the_limit_gets_413(api):
    def chunks():
        for _ in range(MAX_BODY_BYTES // 100_000 + 2):
            yield b" " * 100_000

    r = api.post("/api/designs", content=chunks(), headers={"content-type": "application/json"})
    assert r.status_code == 413, r.text
    assert _rows(api) == 0


def test_a_chunked_body_under_the_limit_is_read(api):
    body = json.dumps({"name": "chunked", "cells": [[0, 0, 0]]}).encode()

    def chunks():
        yield body[:10]
        yield body[10:]

    r = api.post("/api/designs", content=chunks(), headers={"content-type": "application/json"})
    assert r.status_code == 201, r.text


def test_the_library_refuses_what_it_could_not_answer_again(tmp_path):
    lib = Library(tmp_path / "l.sqlite3")
    with pytest.raises(LibraryError, match="surrogate"):
        lib.save("d", [], gaits=[{"a": "\ud800"}])
    with pytest.raises(LibraryError, match="deeper"):
        lib.save("d", [], places=[json.loads("[" * 100 + "]" * 100)])
    with pytest.raises(LibraryError, match="NaN"):
        lib.save("d", [], recipe={"x": float("nan")})
    with pytest.raises(LibraryError, match="too far out"):
        lib.save("d", [[1001, 0, 0]])
    with pytest.raises(LibraryError, match="printable"):
        lib.save("a\u202eb", [])
    assert lib.list() == []


def test_strict_json_names_the_place():
    with pytest.raises(strict_json.StrictJSONError, match=r"body\.a\[1\]"):
        strict_json.loads('{"a": [0, "\\ud800"]}')
    assert strict_json.loads('{"a": [1.5, "é"]}') == {"a": [1.5, "é"]}
