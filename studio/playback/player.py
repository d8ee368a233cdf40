"""A player: a thread that calls a tick at a steady rate until it is paused, stopped or done.

One loop at a time: each start bumps a generation counter and a loop whose generation is stale
exits at its next tick, so a Stop (or Pause) quickly followed by Play never leaves two loops
drawing in turn, even when the old loop is still asleep or finishing its frame.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable

Tick = Callable[[float], bool]
"""Called with the seconds since the loop's previous tick (about 0 at its first); returns False to
end the loop (the end of a finished run)."""


class Player:
    """Runs ``new_loop()``'s tick ``fps`` times a second on average, in a daemon thread.

    ``new_loop`` is called once per started loop (in the caller's thread) and returns that
    loop's tick, so state a loop keeps between its ticks starts afresh with each Play."""

    def __init__(self, new_loop: Callable[[], Tick], fps: float, name: str = "player") -> None:
        self.period_s = 1.0 / fps
        """Seconds between ticks."""
        self.name = name
        self.generation = 0
        """Bumped by every start; only the loop of the current generation may run."""
        self._new_loop = new_loop
        self._playing = threading.Event()
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self._live = 0

    @property
    def playing(self) -> bool:
        """True from a start until a pause, a stop or the loop's end."""
        return self._playing.is_set()

    @property
    def live_loops(self) -> int:
        """Loops whose thread has not exited yet (a stale one lives until its next tick)."""
        with self._lock:
            return self._live

    def start(self) -> bool:
        """Play; False (and nothing changes) when a loop is playing already."""
        with self._lock:
            if self._playing.is_set() and self._thread is not None and self._thread.is_alive():
                return False
            tick = self._new_loop()
            self._playing.set()
            self.generation += 1  # an older loop still finishing its frame exits at its next one
            self._live += 1
            self._thread = threading.Thread(
                target=self._run, args=(self.generation, tick), name=self.name, daemon=True
            )
            self._thread.start()
        return True

    def pause(self) -> None:
        """Stop ticking after the current tick (without waiting for it)."""
        self._playing.clear()

    def stop(self, timeout_s: float = 2.0) -> None:
        """Pause and wait (up to ``timeout_s``) until the loop has exited."""
        with self._lock:
            self._playing.clear()
            thread, self._thread = self._thread, None
        if thread is not None and thread is not threading.current_thread():
            thread.join(timeout=timeout_s)

    def _current(self, generation: int) -> bool:
        return self._playing.is_set() and generation == self.generation

    def _run(self, generation: int, tick: Tick) -> None:
        last = time.monotonic()
        due = last  # when the next tick is due
        try:
            while self._current(generation):
                now = time.monotonic()
                dt, last = now - last, now
                if not tick(dt):
                    break
                # a tick every period on average: a late wake-up shortens the next sleep
                # (catching up one period at most)
                due = max(due + self.period_s, now)
                time.sleep(max(0.0, due - time.monotonic()))
        finally:
            with self._lock:
                self._live -= 1
                if generation == self.generation:
                    self._playing.clear()
