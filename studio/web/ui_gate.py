"""The viser UI behind a gate of ours: Host, Origin and token checked before viser sees a byte.

viser serves its page and its websocket on one port and offers no hook into the handshake, so
the studio binds viser to an ephemeral loopback port and serves the public port itself
(websockets, as viser does): each HTTP request and websocket upgrade is checked first, then a
page request is passed to viser and its answer back, and an accepted websocket is joined to one
of its own on viser's port, messages passed both ways as they are. Checks, in order:

- ``Host`` names an allowed host (DNS rebinding: studio.web.guards.HostCheck's rule);
- ``Origin``, when sent (browsers always send it on a websocket), is ``http(s)://`` an allowed
  host: a page on another site cannot open the design session;
- with a token (the studio bound beyond loopback): ``Authorization: Bearer``,
  ``X-Roombots-Token``, or the ``roombots_token`` cookie that ``/?token=TOKEN`` sets (a
  browser cannot put headers on a websocket); a page request with the right ``?token=`` is
  redirected to the same page without it, the cookie set (HttpOnly, SameSite=Strict).

Refusals are 403 (host, origin) and 401 (token), plain text, before any websocket is accepted.
Pages are sent with ``X-Frame-Options: DENY`` so that no other site can frame the UI.
"""

from __future__ import annotations

import asyncio
import contextlib
import hmac
import http
import threading
from collections.abc import Iterable
from urllib.parse import parse_qs, urlencode, urlsplit

import websockets.asyncio.client
import websockets.asyncio.server
import websockets.exceptions
from websockets.asyncio.server import ServerConnection
from websockets.datastructures import Headers
from websockets.http11 import Request, Response

from studio.web.guards import ANY_HOST, LOOPBACK_HOSTS, TOKEN_COOKIE, host_name, origin_allowed

MAX_MESSAGE = 50 * 1024 * 1024
"""Largest websocket message passed on (viser's own limit)."""
INNER_TIMEOUT_S = 10.0


def _text(status: http.HTTPStatus, text: str) -> Response:
    body = text.encode()
    headers = Headers(
        [
            ("Content-Type", "text/plain; charset=utf-8"),
            ("Content-Length", str(len(body))),
            ("Connection", "close"),
        ]
    )
    return Response(status.value, status.phrase, headers, body)


def _one(headers: Headers, name: str) -> str | None:
    """The value of a header sent once; "" when it is sent more than once (refused then)."""
    values = headers.get_all(name)
    if not values:
        return None
    return values[0] if len(values) == 1 else ""


class UiGate:
    """Serve ``host:port`` (0: a free port) in front of viser on ``127.0.0.1:inner_port``."""

    def __init__(
        self,
        inner_port: int,
        host: str = "127.0.0.1",
        port: int = 8080,
        allowed_hosts: Iterable[str] = LOOPBACK_HOSTS,
        token: str | None = None,
    ) -> None:
        self.inner_port = inner_port
        self.host, self._port = host, port
        self.allowed = {host_name(h) for h in allowed_hosts}
        self.token = token.encode() if token is not None else None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._stop: asyncio.Event | None = None
        self._thread: threading.Thread | None = None
        self._ready = threading.Event()
        self._error: BaseException | None = None

    @property
    def port(self) -> int:
        return self._port

    # -- the checks ------------------------------------------------------------------------

    def _token_given(self, request: Request) -> bytes:
        headers = request.headers
        auth = _one(headers, "Authorization") or ""
        if auth[:7].lower() == "bearer ":
            return auth[7:].strip().encode()
        given = _one(headers, "X-Roombots-Token")
        if given is not None:
            return given.strip().encode()
        for cookie in headers.get_all("Cookie"):
            for part in cookie.split(";"):
                key, _, value = part.strip().partition("=")
                if key == TOKEN_COOKIE:
                    return value.strip().encode()
        return b""

    def _query_token(self, request: Request) -> bytes | None:
        query = parse_qs(urlsplit(request.path).query)
        values = query.get("token")
        return values[0].encode() if values else None

    def check(self, request: Request) -> Response | None:
        """The refusal of ``request``, a redirect that sets the token cookie, or None: pass."""
        headers = request.headers
        if ANY_HOST not in self.allowed:
            host = host_name(_one(headers, "Host") or "")
            if host not in self.allowed:
                return _text(http.HTTPStatus.FORBIDDEN, f"Host {host[:60]!r} is not allowed")
        origin = _one(headers, "Origin")
        if origin is not None and not origin_allowed(origin, self.allowed):
            return _text(http.HTTPStatus.FORBIDDEN, "this page's origin may not use the studio")
        if self.token is None:
            return None
        if hmac.compare_digest(self._token_given(request), self.token):
            return None
        given = self._query_token(request)
        upgrade = (_one(headers, "Upgrade") or "").lower() == "websocket"
        if given is not None and not upgrade and hmac.compare_digest(given, self.token):
            return self._set_cookie(request)
        return _text(
            http.HTTPStatus.UNAUTHORIZED, "a token is needed: open /?token=TOKEN (printed at start)"
        )

    def _set_cookie(self, request: Request) -> Response:
        parts = urlsplit(request.path)
        rest = {k: v for k, v in parse_qs(parts.query).items() if k != "token"}
        target = parts.path + ("?" + urlencode(rest, doseq=True) if rest else "")
        assert self.token is not None
        cookie = f"{TOKEN_COOKIE}={self.token.decode()}; Path=/; HttpOnly; SameSite=Strict"
        headers = Headers([("Location", target), ("Set-Cookie", cookie), ("Content-Length", "0")])
        return Response(http.HTTPStatus.SEE_OTHER.value, "See Other", headers, b"")

    # -- passing on ------------------------------------------------------------------------

    async def _process_request(
        self, connection: ServerConnection, request: Request
    ) -> Response | None:
        refused = self.check(request)
        if refused is not None:
            return refused
        if (_one(request.headers, "Upgrade") or "").lower() == "websocket":
            return None
        return await self._page(request)

    async def _page(self, request: Request) -> Response:
        """viser's answer to a page request (HTTP/1.0, so it ends with the connection)."""
        try:
            reader, writer = await asyncio.wait_for(
                asyncio.open_connection("127.0.0.1", self.inner_port), INNER_TIMEOUT_S
            )
        except (OSError, TimeoutError):
            return _text(http.HTTPStatus.BAD_GATEWAY, "the UI is not running")
        try:
            encoding = _one(request.headers, "Accept-Encoding") or "identity"
            head = (
                f"GET {urlsplit(request.path).path or '/'} HTTP/1.1\r\n"
                f"Host: 127.0.0.1:{self.inner_port}\r\nAccept-Encoding: {encoding}\r\n"
                "Connection: close\r\n\r\n"
            )
            writer.write(head.encode("latin-1"))
            await writer.drain()
            raw = await asyncio.wait_for(reader.read(), INNER_TIMEOUT_S)
        except (OSError, TimeoutError):
            return _text(http.HTTPStatus.BAD_GATEWAY, "the UI did not answer")
        finally:
            writer.close()
            with contextlib.suppress(OSError):
                await writer.wait_closed()
        top, _, body = raw.partition(b"\r\n\r\n")
        lines = top.decode("latin-1").split("\r\n")
        try:
            status = int(lines[0].split()[1])
        except (IndexError, ValueError):
            return _text(http.HTTPStatus.BAD_GATEWAY, "the UI gave no answer")
        keep = ("content-type", "content-encoding")
        pairs = [tuple(x.strip() for x in line.split(":", 1)) for line in lines[1:] if ":" in line]
        headers = Headers([(k, v) for k, v in pairs if k.lower() in keep])
        headers["Content-Length"] = str(len(body))
        headers["X-Frame-Options"] = "DENY"
        headers["Content-Security-Policy"] = "frame-ancestors 'none'"
        return Response(status, http.HTTPStatus(status).phrase, headers, body)

    async def _join(self, front: ServerConnection) -> None:
        """One browser's websocket joined to one of its own on viser's port."""
        protocols = [front.subprotocol] if front.subprotocol else None
        try:
            inner = await websockets.asyncio.client.connect(
                f"ws://127.0.0.1:{self.inner_port}/",
                subprotocols=protocols,
                max_size=MAX_MESSAGE,
                compression=None,
                open_timeout=INNER_TIMEOUT_S,
                ping_interval=None,
            )
        except (OSError, TimeoutError, websockets.exceptions.WebSocketException):
            await front.close(1011, "the UI is not running")
            return
        async with inner:

            async def pass_on(src, dst) -> None:
                try:
                    async for message in src:
                        await dst.send(message)
                except websockets.exceptions.ConnectionClosed:
                    pass
                code = src.close_code or 1000
                await dst.close(1000 if code in (1005, 1006) else code, src.close_reason or "")

            tasks = [
                asyncio.create_task(pass_on(front, inner)),
                asyncio.create_task(pass_on(inner, front)),
            ]
            _, pending = await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
            for task in pending:
                task.cancel()
            await asyncio.gather(*tasks, return_exceptions=True)

    # -- running ---------------------------------------------------------------------------

    def start(self) -> None:
        """Listen; returns once the port accepts connections (OSError: it could not bind)."""
        self._thread = threading.Thread(target=self._run, name="ui-gate", daemon=True)
        self._thread.start()
        self._ready.wait(timeout=20)
        if self._error is not None:
            raise OSError(f"the UI could not listen on {self.host}:{self._port}: {self._error}")
        if not self._ready.is_set():
            raise TimeoutError("the UI gate did not start within 20 s")

    def _run(self) -> None:
        loop = asyncio.new_event_loop()
        self._loop = loop
        try:
            loop.run_until_complete(self._serve())
        except BaseException as exc:  # noqa: BLE001 - reported to start(), which raises it
            self._error = exc
            self._ready.set()
        finally:
            loop.close()

    async def _serve(self) -> None:
        self._stop = asyncio.Event()
        async with websockets.asyncio.server.serve(
            self._join,
            self.host,
            self._port,
            process_request=self._process_request,
            max_size=MAX_MESSAGE,
            compression=None,
            # the browser's offer is passed on to viser, which checks its version
            select_subprotocol=lambda _conn, offered: offered[0] if offered else None,
            ping_interval=None,
        ) as server:
            self._port = int(next(iter(server.sockets)).getsockname()[1])
            self._ready.set()
            await self._stop.wait()

    def stop(self) -> None:
        loop, stop = self._loop, self._stop
        if loop is not None and stop is not None and not loop.is_closed():
            with contextlib.suppress(RuntimeError):
                loop.call_soon_threadsafe(stop.set)
        if self._thread is not None:
            self._thread.join(timeout=10)
