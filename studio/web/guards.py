"""ASGI guards of the API that are about who may talk to it, not what they send.

HostCheck answers 400 to a request whose ``Host`` header names no allowed host: a page on
another site that rebinds its DNS name to 127.0.0.1 reaches the port, but its requests carry its
own name, so they are refused (DNS rebinding). The allowed hosts are the loopback names unless
the studio is bound elsewhere (studio.web.server.allowed_hosts). without_paths keeps the
server's folders out of what the API answers. OriginCheck refuses state-changing requests that
another site's page sent; TokenCheck asks for the token when the studio is bound beyond
loopback.
"""

from __future__ import annotations

import hmac
import re
from collections.abc import Iterable
from typing import Any
from urllib.parse import parse_qs, urlencode, urlsplit

from fastapi.responses import JSONResponse, RedirectResponse
from starlette.types import ASGIApp, Receive, Scope, Send

LOOPBACK_HOSTS: tuple[str, ...] = ("127.0.0.1", "localhost", "::1")
"""The names a local browser or client uses for this machine."""
ANY_HOST = "*"


def host_name(header: str) -> str:
    """The host of a ``Host`` header, without its port, lower case (``[::1]:8000`` -> ``::1``)."""
    header = header.strip().lower()
    if header.startswith("["):
        end = header.find("]")
        return header[1:end] if end > 0 else header
    if header.count(":") == 1:
        return header.split(":", 1)[0]
    return header


class HostCheck:
    """Refuse (400) HTTP and websocket requests whose Host is not in ``allowed`` (``"*"``:
    any)."""

    def __init__(self, app: ASGIApp, allowed: Iterable[str] = LOOPBACK_HOSTS) -> None:
        self.app = app
        self.allowed = {host_name(h) for h in allowed}

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] not in ("http", "websocket") or ANY_HOST in self.allowed:
            await self.app(scope, receive, send)
            return
        raw = dict(scope.get("headers", [])).get(b"host", b"")
        host = host_name(raw.decode("latin-1"))
        if host in self.allowed:
            await self.app(scope, receive, send)
            return
        if scope["type"] == "websocket":
            await send({"type": "websocket.close", "code": 1008})
            return
        shown = ", ".join(sorted(self.allowed))
        body = {"detail": f"Host {host[:60]!r} is not allowed (allowed: {shown})"}
        await JSONResponse(body, status_code=400)(scope, receive, send)


_DIRECTORIES = re.compile(r"(?<![\w.:/~-])/(?:[^\s/'\"<>]+/)+")
"""The folders of an absolute path (``/home/me/.local/x/``), not a URL's or a unit's slash."""


def without_paths(value: Any) -> Any:
    """``value`` (JSON data) with every absolute path cut to its file name: what the API shows
    of the server's file system (a design robot's structure file, a job's error message)."""
    if isinstance(value, str):
        return _DIRECTORIES.sub("", value) if "/" in value else value
    if isinstance(value, dict):
        return {k: without_paths(v) for k, v in value.items()}
    if isinstance(value, list):
        return [without_paths(v) for v in value]
    return value


TOKEN_HEADER = "x-roombots-token"
TOKEN_COOKIE = "roombots_token"
"""The cookie a browser gets from ``?token=TOKEN`` (it cannot send headers on its own)."""


def _cookie(headers: dict[bytes, bytes], name: str) -> bytes:
    for part in headers.get(b"cookie", b"").split(b";"):
        key, _, value = part.strip().partition(b"=")
        if key == name.encode():
            return value.strip()
    return b""


class TokenCheck:
    """Refuse (401) HTTP and websocket requests that do not carry ``token``, as
    ``Authorization: Bearer TOKEN``, ``X-Roombots-Token: TOKEN`` or the ``roombots_token``
    cookie (compared in constant time): what `roombots studio` asks for whenever it is bound
    beyond loopback. A GET with the right ``?token=TOKEN`` (the link printed at start, for
    /docs in a browser) is redirected to the same URL without it and sets the cookie
    (HttpOnly, SameSite=Strict: another site's requests do not carry it)."""

    def __init__(self, app: ASGIApp, token: str) -> None:
        self.app = app
        self.token = token.encode()

    def _given(self, scope: Scope) -> bytes:
        headers = dict(scope.get("headers", []))
        auth = headers.get(b"authorization", b"")
        if auth[:7].lower() == b"bearer ":
            return auth[7:].strip()
        return headers.get(TOKEN_HEADER.encode(), b"").strip() or _cookie(headers, TOKEN_COOKIE)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] not in ("http", "websocket") or hmac.compare_digest(
            self._given(scope), self.token
        ):
            await self.app(scope, receive, send)
            return
        if scope["type"] == "websocket":
            await send({"type": "websocket.close", "code": 1008})
            return
        query = parse_qs(scope.get("query_string", b"").decode("latin-1"))
        given = query.get("token", [""])[0].encode("latin-1")
        if scope.get("method") == "GET" and hmac.compare_digest(given, self.token):
            rest = urlencode({k: v for k, v in query.items() if k != "token"}, doseq=True)
            target = scope.get("root_path", "") + scope["path"] + ("?" + rest if rest else "")
            cookie = f"{TOKEN_COOKIE}={self.token.decode()}; Path=/; HttpOnly; SameSite=Strict"
            answer = RedirectResponse(target, status_code=303, headers={"Set-Cookie": cookie})
            await answer(scope, receive, send)
            return
        body = {"detail": "a token is needed: Authorization: Bearer TOKEN (printed at start)"}
        await JSONResponse(body, status_code=401)(scope, receive, send)


def origin_allowed(origin: str, allowed: Iterable[str]) -> bool:
    """Whether a request's ``Origin`` is a page of an allowed host: ``http(s)://`` one of
    ``allowed`` (any port: the UI's page and the API's own /docs are both the studio's);
    ``null`` (a sandboxed or file page) and every other site are not."""
    names = {host_name(h) for h in allowed}
    try:
        parts = urlsplit(origin.strip())
        host = parts.hostname or ""
    except ValueError:
        return False
    if parts.scheme not in ("http", "https") or not host:
        return False
    return ANY_HOST in names or host_name(host) in names


UNSAFE_METHODS = frozenset({"POST", "PUT", "PATCH", "DELETE"})


class OriginCheck:
    """Refuse (403) a state-changing request (POST, PUT, PATCH, DELETE) and any websocket whose
    ``Origin`` is another site's: a page elsewhere can still send a form or a ``no-cors``
    ``text/plain`` POST to the API, and its browser names the page in ``Origin``. Requests with
    no ``Origin`` (curl, scripts, the CLI) are not a browser's cross-site request and pass."""

    def __init__(self, app: ASGIApp, allowed: Iterable[str] = LOOPBACK_HOSTS) -> None:
        self.app = app
        self.allowed = tuple(allowed)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        kind = scope["type"]
        if kind == "websocket" or (kind == "http" and scope.get("method") in UNSAFE_METHODS):
            raw = dict(scope.get("headers", [])).get(b"origin")
            if raw is not None and not origin_allowed(raw.decode("latin-1"), self.allowed):
                if kind == "websocket":
                    await send({"type": "websocket.close", "code": 1008})
                    return
                body = {
                    "detail": "cross-site request refused: this page's origin is not the studio's"
                }
                await JSONResponse(body, status_code=403)(scope, receive, send)
                return
        await self.app(scope, receive, send)


def is_loopback(host: str) -> bool:
    """Whether binding to ``host`` keeps the studio on this machine."""
    return host_name(host) in LOOPBACK_HOSTS or host.startswith("127.")
