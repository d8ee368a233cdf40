"""One job at a time per panel: the buttons that start it are disabled while it runs.

Viser runs each click's callback in a thread pool, and a double click reaches the server before
the browser hears that the button was disabled: both callbacks would start a job. ``claim`` is
the atomic check, the disabled buttons what the user sees."""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable

import viser


class JobGate:
    """Held while a panel's job runs: ``starts`` disabled, ``cancel`` (if any) enabled."""

    def __init__(
        self,
        starts: Iterable[viser.GuiButtonHandle],
        cancel: viser.GuiButtonHandle | None = None,
    ) -> None:
        self.starts = tuple(starts)
        self.cancel = cancel
        self._lock = threading.Lock()
        self._held = False

    @property
    def held(self) -> bool:
        return self._held

    def claim(self) -> bool:
        """True for the one caller that may start a job now; False while one is running."""
        with self._lock:
            if self._held:
                return False
            self._held = True
            self._show(True)
        return True

    def start(self, submit: Callable[[], bool]) -> bool:
        """Claim the gate and ``submit`` the job (True when it started); the gate is released
        at once when it did not start (refused, or raised). False also for a double click."""
        if not self.claim():
            return False
        started = False
        try:
            started = submit()
        finally:
            if not started:
                self.release()
        return started

    def release(self) -> None:
        with self._lock:
            self._held = False
            self._show(False)

    def _show(self, running: bool) -> None:
        for b in self.starts:
            b.disabled = running
        if self.cancel is not None:
            self.cancel.disabled = not running
