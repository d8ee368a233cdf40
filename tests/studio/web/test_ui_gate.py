"""The viser UI behind studio.web.ui_gate: another Host, another site's Origin and a missing
token are refused before viser sees the websocket; the studio's own page gets the session."""

from __future__ import annotations

import http.client

import pytest
import viser
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from studio.web.ui_gate import UiGate

TOKEN = "t" * 24


@pytest.fixture()
def gated(request):
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    gate = UiGate(server.get_port(), "127.0.0.1", 0, token=getattr(request, "param", None))
    gate.start()
    yield gate
    gate.stop()
    server.stop()


def _get(port: int, path: str = "/", **headers: str) -> http.client.HTTPResponse:
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    conn.request("GET", path, headers=headers)
    return conn.getresponse()


def _ws(port: int, **headers: str):
    return connect(
        f"ws://127.0.0.1:{port}/",
        subprotocols=[f"viser-v{viser.__version__}"],  # type: ignore[list-item]
        additional_headers=headers,
        open_timeout=10,
        max_size=None,
    )


def test_the_page_is_passed_on_and_cannot_be_framed(gated):
    r = _get(gated.port)
    body = r.read()
    assert r.status == 200 and b"<html" in body.lower()
    assert r.getheader("X-Frame-Options") == "DENY"


def test_another_host_gets_403(gated):
    r = _get(gated.port, Host="evil.example")
    assert r.status == 403 and b"<html" not in r.read()
    with pytest.raises(InvalidStatus) as e:
        _ws(gated.port, Host="evil.example:80")
    assert e.value.response.status_code == 403


@pytest.mark.parametrize("origin", ["http://evil.example", "null", "http://127.0.0.1.evil.example"])
def test_another_sites_page_cannot_open_the_session(gated, origin):
    with pytest.raises(InvalidStatus) as e:
        _ws(gated.port, Origin=origin)
    assert e.value.response.status_code == 403


def test_the_studios_own_page_gets_the_session(gated):
    with (
        _ws(gated.port, Origin=f"http://127.0.0.1:{gated.port}") as ws,
        _ws(gated.inner_port) as direct,
    ):
        # viser's first message, passed through as it is (compressed, and with each client's
        # own id in it: equal up to a few bytes)
        assert ws.subprotocol == f"viser-v{viser.__version__}"
        through, own = ws.recv(timeout=10), direct.recv(timeout=10)
        assert isinstance(through, bytes) and through[:2] == own[:2]
        assert abs(len(through) - len(own)) <= 16


@pytest.mark.parametrize("gated", [TOKEN], indirect=True)
def test_with_a_token_the_ui_needs_it_and_the_link_sets_a_cookie(gated):
    assert _get(gated.port).status == 401
    assert _get(gated.port, "/?token=wrong").status == 401
    with pytest.raises(InvalidStatus) as e:
        _ws(gated.port, Origin=f"http://127.0.0.1:{gated.port}")
    assert e.value.response.status_code == 401
    r = _get(gated.port, f"/?token={TOKEN}")
    assert r.status == 303 and r.getheader("Location") == "/"
    cookie = r.getheader("Set-Cookie") or ""
    assert "HttpOnly" in cookie and "SameSite=Strict" in cookie
    jar = cookie.split(";")[0]
    assert _get(gated.port, Cookie=jar).status == 200
    with _ws(gated.port, Cookie=jar) as ws:
        assert ws.recv(timeout=10)
    with _ws(gated.port, Authorization=f"Bearer {TOKEN}") as ws:
        assert ws.recv(timeout=10)
