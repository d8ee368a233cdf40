"""Property-based fuzzing of the studio's REST API from its OpenAPI schema.

Every operation of ``/openapi.json`` gets requests built from its schema (path, query and body),
one value of which is then poisoned: NaN, Infinity, a number past the float range, an integer of
5,000 digits, lone surrogates, control characters and right-to-left overrides, nesting 65 to
5,000 deep, arrays of 4,001 to a million entries, wrong types, an unknown key, a missing one; or
the whole body is: empty, cut short, not UTF-8, not JSON, not an object. Free-form documents
(a shape, recipe or room file) start from real ones, so the poison lands deep inside them.

The properties (Fuzzer.send): no answer is a 5xx; an answer that is not 2xx changed no row of
the library; every answer is JSON. Fuzzer.check_readable: afterwards every design and room reads
back. Used by tests/studio/web/test_api_fuzz.py (a few hundred requests) and
bench/bench_fuzz.py (thousands). Loopback only: the app is called in-process.
"""

from __future__ import annotations

import collections
import json
import math
import sqlite3
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from urllib.parse import quote

from hypothesis import HealthCheck
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[1]


SLOW_IS_FINE = [
    HealthCheck.too_slow,
    HealthCheck.data_too_large,
    HealthCheck.large_base_example,
    HealthCheck.filter_too_much,
]
"""The health checks a fuzz of big documents trips without being wrong."""


class Raw(str):
    """JSON text put into a document as it is (what json.dumps cannot write)."""


DEEP = [65, 400, 950, 5000]
HUGE = [4001, 50_000, 1_100_000]


def _deep(d: int, kind: str) -> Raw:
    if kind == "list":
        return Raw("[" * d + "]" * d)
    return Raw('{"a":' * d + "1" + "}" * d)


POISONS: dict[str, st.SearchStrategy[Any]] = {
    "nan": st.sampled_from([math.nan, math.inf, -math.inf]),
    "overflow": st.sampled_from([Raw("1e999"), Raw("-1e400"), Raw("1" * 5000)]),
    "big_int": st.sampled_from([2**63, -(2**63) - 1, 10**30, 2**62 + 1]),
    "surrogate": st.sampled_from(["\ud800", "a\udfffb", "\udbff\udc00\ud800"]),
    "control": st.sampled_from(["a\u202eb", "\x00", "\x1b[2J", "bell\x07", "\u200f", "\n"]),
    "deep": st.builds(_deep, st.sampled_from(DEEP), st.sampled_from(["list", "object"])),
    "huge_array": st.sampled_from(HUGE).map(lambda n: Raw("[" + ",".join(["0"] * n) + "]")),
    "long_string": st.sampled_from(["x" * 121, "x" * 100_000]),
    "wrong_type": st.sampled_from(
        [True, False, None, "2", 1.0, 0.5, -1, 0, "", [], {}, [[0, 0, 0]], {"a": None}]
    ),
}
"""Each kind of bad value, by name (the counts are reported per kind)."""

BODY_POISONS: dict[str, bytes] = {
    "empty": b"",
    "cut_short": b'{"name": "x", "cells": [[0, 0',
    "not_utf8": b'{"name": "\xff\xfe\xc0"}',
    "not_json": b"name=x&cells=1",
    "array": b"[1, 2, 3]",
    "string": b'"design"',
    "bom": b'\xef\xbb\xbf{"name": "x"}',
    "nul": b'{"name": "x"}\x00',
}
"""Whole bodies that are bad as a whole."""


def corpus() -> dict[str, Any]:
    """Real documents to start free-form fields from: a shape, a recipe, a room."""
    golden = ROOT / "tests" / "golden"
    return {
        "shape": json.loads((golden / "shape_v1.json").read_text()),
        "recipe": json.loads((golden / "recipe_v1.json").read_text()),
        "room": json.loads((ROOT / "web_assets" / "rooms" / "two_stools.json").read_text()),
    }


def _resolve(schema: dict[str, Any], components: dict[str, Any]) -> dict[str, Any]:
    while "$ref" in schema:
        schema = components[schema["$ref"].rsplit("/", 1)[-1]]
    return schema


def _free_doc(name: str, path: str, docs: dict[str, Any]) -> st.SearchStrategy[Any]:
    """A free-form object field: the real document it stands for, where one is known."""
    if name == "room":
        return st.just(docs["room"])
    if name == "recipe" or (name == "body" and "/api/recipes/" in path):
        return st.just(docs["recipe"])
    if name == "to":
        return st.sampled_from([{"template": "stool"}, {"recipe": docs["recipe"]}])
    if name == "body" and path == "/api/shapes/import":
        return st.just(docs["shape"])
    small = st.integers(-3, 3) | st.text(max_size=5)
    return st.dictionaries(st.text(max_size=5), small, max_size=3)


def value_for(
    schema: dict[str, Any], components: dict[str, Any], name: str, path: str, docs: dict[str, Any]
) -> st.SearchStrategy[Any]:
    """A value the schema admits (small: lists of up to 5), from which a poison starts."""
    schema = _resolve(schema, components)
    if name == "time_limit_s":
        return st.floats(0.01, 0.3)
    if "const" in schema:
        return st.just(schema["const"])
    if "enum" in schema:
        return st.sampled_from(schema["enum"])
    for key in ("anyOf", "oneOf"):
        if key in schema:
            return st.one_of([value_for(s, components, name, path, docs) for s in schema[key]])
    kind = schema.get("type")
    if kind == "integer":
        lo = int(schema.get("minimum", -5))
        hi = int(schema.get("maximum", 5))
        return st.integers(lo, min(hi, lo + 10))
    if kind == "number":
        return st.floats(schema.get("minimum", -5.0), schema.get("maximum", 5.0))
    if kind == "string":
        hi = min(int(schema.get("maxLength", 12)), 12)
        return st.text(st.characters(codec="ascii", categories=["L", "N"]), min_size=1, max_size=hi)
    if kind == "boolean":
        return st.booleans()
    if kind == "null":
        return st.none()
    if kind == "array":
        lo = int(schema.get("minItems", 0))
        hi = min(int(schema.get("maxItems", 5)), max(lo, 5))
        items = value_for(schema.get("items", {}), components, name, path, docs)
        return st.lists(items, min_size=lo, max_size=hi)
    if kind == "object" and "properties" in schema:
        props = schema["properties"]
        required = set(schema.get("required", []))
        strat = {k: value_for(v, components, k, path, docs) for k, v in props.items()}
        return st.fixed_dictionaries(
            {k: s for k, s in strat.items() if k in required},
            optional={k: s for k, s in strat.items() if k not in required},
        )
    return _free_doc(name, path, docs)


def _places(value: Any, where: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every path into ``value`` (the root included), to a bounded number per document."""
    out = [where]
    if len(where) > 6:
        return out
    if isinstance(value, dict):
        for k, v in list(value.items())[:30]:
            out += _places(v, (*where, k))
    elif isinstance(value, list):
        for n, v in list(enumerate(value))[:30]:
            out += _places(v, (*where, n))
    return out


def _set(value: Any, where: tuple[Any, ...], new: Any) -> Any:
    if not where:
        return new
    head, *rest = where
    copy = dict(value) if isinstance(value, dict) else list(value)
    copy[head] = _set(value[head], tuple(rest), new)
    return copy


@st.composite
def poisoned(draw: st.DrawFn, value: Any) -> tuple[str, Any]:
    """(kind, ``value`` with one place poisoned, or a key added or removed)."""
    where = draw(st.sampled_from(_places(value)))
    node: Any = value
    for k in where:
        node = node[k]
    edits = list(POISONS)
    if isinstance(node, dict):
        edits += ["unknown_key", "bad_key"] + (["missing_key"] if node else [])
    kind = draw(st.sampled_from(edits))
    if kind == "unknown_key":
        return kind, _set(value, where, {**node, "zz_unknown": 1})
    if kind == "bad_key":
        key = draw(st.sampled_from(["\ud800", "k" * 5000, "\x00"]))
        return kind, _set(value, where, {**node, key: 1})
    if kind == "missing_key":
        gone = draw(st.sampled_from(sorted(node)))
        return kind, _set(value, where, {k: v for k, v in node.items() if k != gone})
    return kind, _set(value, where, draw(POISONS[kind]))


def to_json(value: Any) -> bytes:
    """``value`` as JSON text, Raw pieces as they are, NaN and Infinity as Python writes them,
    lone surrogates as \\u escapes."""
    raws: list[str] = []

    def mark(v: Any) -> Any:
        if isinstance(v, Raw):
            raws.append(str(v))
            return f"@@raw{len(raws) - 1}@@"
        if isinstance(v, dict):
            return {k: mark(x) for k, x in v.items()}
        if isinstance(v, list):
            return [mark(x) for x in v]
        return v

    text = json.dumps(mark(value), allow_nan=True, ensure_ascii=True)
    for n, raw in enumerate(raws):
        text = text.replace(f'"@@raw{n}@@"', raw, 1)
    return text.encode("utf-8", "surrogatepass")


@dataclass(frozen=True)
class Request:
    method: str
    path: str
    body: bytes | None
    content_type: str | None
    kind: str
    """What is bad about it (a POISONS or BODY_POISONS name, or "path"/"query")."""


MAX_ID = 40
"""Ids of designs and rooms asked for: those seed_library stored, every SEED_EVERY requests."""
SEED_EVERY = 25
BAD_IDS = ["0", "-1", str(2**63), str(10**30), "abc", "1.5", "true", "%ED%A0%80", "%00", "a" * 100]


@st.composite
def requests(draw: st.DrawFn, openapi: dict[str, Any], docs: dict[str, Any]) -> Request:
    """One bad request to one operation of ``openapi``."""
    components = openapi.get("components", {}).get("schemas", {})
    ops = [(m.upper(), p, op) for p, item in openapi["paths"].items() for m, op in item.items()]
    method, template, op = draw(st.sampled_from(ops))
    params = op.get("parameters", [])
    body_schema = op.get("requestBody", {}).get("content", {}).get("application/json", {})
    targets = ["param"] * bool(params) + ["body", "body", "body", "whole_body"] * bool(body_schema)
    target = draw(st.sampled_from(targets or ["none"]))
    path, query, kind = template, {}, "valid"
    for prm in params:
        good = str(draw(value_for(prm["schema"], components, prm["name"], template, docs)))
        if prm["schema"].get("type") == "integer":
            good = str(draw(st.integers(1, MAX_ID)))
        bad = target == "param" and draw(st.booleans())
        text = draw(st.sampled_from(BAD_IDS)) if bad else quote(good, safe="")
        if bad:
            kind = "path" if prm["in"] == "path" else "query"
        if prm["in"] == "path":
            path = path.replace("{" + prm["name"] + "}", text)
        else:
            query[prm["name"]] = text
    if query:
        path += "?" + "&".join(f"{k}={v}" for k, v in query.items())
    if not body_schema:
        return Request(method, path, None, None, kind)
    base = draw(value_for(body_schema["schema"], components, "body", template, docs))
    content_type = draw(st.sampled_from(["application/json"] * 8 + ["text/plain", None]))
    if target == "whole_body":
        kind = draw(st.sampled_from(sorted(BODY_POISONS)))
        return Request(method, path, BODY_POISONS[kind], content_type, kind)
    if target == "body":
        kind, base = draw(poisoned(base))
    return Request(method, path, to_json(base), content_type, kind)


@dataclass
class Fuzzer:
    """Sends requests through ``client`` and checks the properties against the library file."""

    client: Any
    db: Path
    sent: int = 0
    statuses: collections.Counter = field(default_factory=collections.Counter)
    kinds: collections.Counter = field(default_factory=collections.Counter)
    accepted: collections.Counter = field(default_factory=collections.Counter)
    failures: list[str] = field(default_factory=list)

    def snapshot(self) -> tuple[list[Any], list[Any]]:
        with sqlite3.connect(self.db) as con:
            designs = con.execute("SELECT * FROM designs ORDER BY id").fetchall()
            rooms = con.execute("SELECT * FROM rooms ORDER BY id").fetchall()
        return designs, rooms

    def send(self, req: Request, docs: dict[str, Any] | None = None) -> int:
        """Send ``req`` and check it; with ``docs``, store one more design and room every
        SEED_EVERY requests first (seed_library)."""
        if docs is not None and self.sent % SEED_EVERY == 0:
            seed_library(self.client, docs, self.sent)
        before = self.snapshot()
        headers = {} if req.content_type is None else {"content-type": req.content_type}
        r = self.client.request(req.method, req.path, content=req.body, headers=headers)
        self.sent += 1
        self.statuses[r.status_code] += 1
        self.kinds[req.kind] += 1
        what = f"{req.method} {req.path[:80]} ({req.kind}) -> {r.status_code}: {r.text[:200]}"
        if r.status_code >= 500:
            self.failures.append(what)
        elif r.status_code >= 300 and self.snapshot() != before:
            self.failures.append(f"wrote a row but answered {what}")
        elif r.status_code == 200 and r.headers.get("content-type") == "image/png":
            if not r.content.startswith(b"\x89PNG\r\n\x1a\n"):
                self.failures.append(f"not a PNG: {what}")  # a design's thumbnail
        elif r.status_code != 204:
            try:
                r.json()
            except ValueError:
                self.failures.append(f"not JSON: {what}")
        if 200 <= r.status_code < 300:
            self.accepted[f"{req.method} {req.path.split('?')[0]} ({req.kind})"] += 1
        return r.status_code

    def check_readable(self) -> None:
        """Every design and room reads back (list and one by one)."""
        for kind in ("designs", "rooms"):
            r = self.client.get(f"/api/{kind}")
            if r.status_code != 200:
                self.failures.append(f"GET /api/{kind} -> {r.status_code}")
                continue
            for item in r.json():
                one = self.client.get(f"/api/{kind}/{item['id']}")
                if one.status_code != 200:
                    self.failures.append(f"GET /api/{kind}/{item['id']} -> {one.status_code}")

    def report(self) -> dict[str, Any]:
        return {
            "requests": self.sent,
            "statuses": dict(sorted(self.statuses.items())),
            "kinds": dict(sorted(self.kinds.items())),
            "server_errors": sum(n for s, n in self.statuses.items() if s >= 500),
            "failures": len(self.failures),
        }


def noop_job(params: dict[str, Any], ctx: Any) -> dict[str, Any]:
    """Stands in for the job kinds: the fuzz is of the API's checks, not of the solvers."""
    return {"ok": True}


def fuzz_app(db: Path) -> tuple[Any, Any, dict[str, Any]]:
    """(the real API over the library file ``db`` with its job kinds replaced by noop_job,
    since the checks before a job is queued are what is fuzzed; its JobManager; corpus())."""
    from studio.core.job_kinds import register_default_kinds
    from studio.core.jobs import JobManager
    from studio.core.library import Library
    from studio.web.api import create_app

    jobs = register_default_kinds(JobManager(max_running=1, max_queued=8))
    for kind in ("assembly", "gait", "room", "reshape"):
        jobs.register(kind, noop_job)
    return create_app(Library(db), jobs), jobs, corpus()


def seed_library(client: Any, docs: dict[str, Any], tag: int = 0) -> None:
    """One more design and room in the library, for the routes of one to reach (the fuzz
    deletes some) and for the check that all of them read back afterwards."""
    cells = [[i, 0, 0] for i in range(4)]
    r = client.post("/api/designs", json={"name": f"seeded {tag}", "cells": cells})
    assert r.status_code == 201, r.text
    r = client.post("/api/rooms", json={"room": docs["room"], "name": f"seeded {tag}"})
    assert r.status_code == 201, r.text
