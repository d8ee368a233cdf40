"""uvicorn's h11 protocol with a time limit on reading a request's head.

uvicorn closes an idle keep-alive connection after ``timeout_keep_alive``, but restarts that
timer on every byte, and has no limit on how long the request line and headers may take: a
client sending a header a byte every few seconds held a connection (and a file descriptor)
for as long as it liked. Here the head of each request must be complete within
HEADER_TIMEOUT_S of the connection opening or of the previous response ending; otherwise the
connection is closed. The body has its own limit (studio.web.body_gate).
"""

from __future__ import annotations

import asyncio

from uvicorn.protocols.http.h11_impl import H11Protocol

HEADER_TIMEOUT_S = 5.0


class HeaderTimeoutH11(H11Protocol):
    """H11Protocol that closes a connection whose request head is not all there in time."""

    header_timeout_s = HEADER_TIMEOUT_S

    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        super().connection_made(transport)
        self._head_timer: asyncio.TimerHandle | None = None
        self._arm()

    def _arm(self) -> None:
        self._disarm()
        self._timed_cycle = self.cycle  # a new cycle is made when the next head is complete
        self._head_timer = self.loop.call_later(self.header_timeout_s, self._head_too_slow)

    def _disarm(self) -> None:
        timer = getattr(self, "_head_timer", None)
        if timer is not None:
            timer.cancel()
            self._head_timer = None

    def _head_too_slow(self) -> None:
        self._head_timer = None
        if not self.transport.is_closing():
            self.transport.close()

    def handle_events(self) -> None:
        super().handle_events()
        if self._head_timer is not None and self.cycle is not self._timed_cycle:
            self._disarm()  # the head came: the request is the app's (and the body gate's) now

    def on_response_complete(self) -> None:
        if not self.transport.is_closing():
            self._arm()  # before super(): it may start a pipelined request at once
        super().on_response_complete()

    def connection_lost(self, exc: Exception | None) -> None:
        self._disarm()
        super().connection_lost(exc)
