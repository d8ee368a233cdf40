"""The gate every request body of the API passes before any route sees it (BodyLimit)."""

from __future__ import annotations

import asyncio

from fastapi.responses import JSONResponse
from starlette.types import ASGIApp, Message, Receive, Scope, Send

from studio.core import strict_json

BODY_TIMEOUT_S = 10.0
"""Longest a request body may take to arrive whole."""


class BodyLimit:
    """ASGI middleware, the gate every request body passes: larger than ``limit`` bytes answers
    413 (on ``Content-Length`` and while a chunked body streams in); a JSON body that is not
    strict JSON (studio.core.strict_json: NaN, Infinity, lone surrogates, nesting deeper than
    MAX_DEPTH) answers 422 naming the problem. The body is read whole here (it is at most
    ``limit`` bytes) and handed on unchanged; one not all there within ``timeout_s`` answers
    408, so a half-sent body does not hold the connection."""

    def __init__(self, app: ASGIApp, limit: int, timeout_s: float = BODY_TIMEOUT_S) -> None:
        self.app = app
        self.limit = limit
        self.timeout_s = timeout_s

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        headers = dict(scope.get("headers", []))
        length = headers.get(b"content-length", b"")
        if length.isdigit() and int(length) > self.limit:
            await self._too_large(scope, receive, send)
            return
        chunks: list[bytes] = []
        seen = 0
        deadline = asyncio.get_running_loop().time() + self.timeout_s
        while True:
            try:
                left = deadline - asyncio.get_running_loop().time()
                msg = await asyncio.wait_for(receive(), timeout=max(left, 0.0))
            except TimeoutError:
                body = {"detail": f"request body not received within {self.timeout_s:g} s"}
                await JSONResponse(body, status_code=408)(scope, receive, send)
                return
            if msg["type"] != "http.request":
                return  # the client went away before sending its body
            chunk = msg.get("body", b"")
            seen += len(chunk)
            if seen > self.limit:
                await self._too_large(scope, receive, send)
                return
            chunks.append(chunk)
            if not msg.get("more_body", False):
                break
        body = b"".join(chunks)
        if body and _json_content(headers.get(b"content-type")):
            try:
                strict_json.loads(body)
            except strict_json.StrictJSONError as exc:
                await JSONResponse({"detail": strict_json.safe_text(str(exc))}, 422)(
                    scope, receive, send
                )
                return
        handed = False

        async def replay() -> Message:
            nonlocal handed
            if not handed:
                handed = True
                return {"type": "http.request", "body": body, "more_body": False}
            return await receive()

        await self.app(scope, replay, send)

    async def _too_large(self, scope: Scope, receive: Receive, send: Send) -> None:
        await JSONResponse(
            {"detail": f"request body larger than {self.limit} bytes"}, status_code=413
        )(scope, receive, send)


def _json_content(content_type: bytes | None) -> bool:
    """Whether FastAPI parses a body of this Content-Type as JSON (none given, or */json,
    */*+json)."""
    if not content_type:
        return True
    mime = content_type.split(b";")[0].strip().lower()
    return mime.endswith(b"/json") or mime.endswith(b"+json")
