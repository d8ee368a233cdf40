"""CPU-heavy requests (recipe solves) in forked children, a bounded number at once.

Solved in the API's own threads, a burst of solves shares the server's interpreter with every
other request (``/api/health`` waited 16 to 32 s behind 40 of them), runs over its time limit
under the load it makes, and leaves the solver's memory in the server. Here each solve runs in
a child forked for it (warm planner caches, studio.core.forked's hygiene): at most ``workers``
at once, ``queued`` more waiting, Busy beyond that (the API's 429); a child still running at
its time limit plus GRACE_S is killed (TimedOut); its memory goes back when it ends.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
import threading
import time
from collections.abc import Callable
from typing import Any

from studio.core import forked

SOLVE_NICE = int(os.environ.get("ROOMBOTS_STUDIO_CHILD_NICE", "10"))
"""How much nicer a solve runs than the server (the job children's ROOMBOTS_STUDIO_CHILD_NICE)."""
GRACE_S = 5.0
"""How long past its own time limit a solve may run before it is killed (it stops itself first)."""


class Busy(RuntimeError):
    """Every worker is solving and the queue is full: try again later."""


class TimedOut(RuntimeError):
    """The solve ran past its time limit and was killed."""


def _child(fn: Callable[..., Any], args: tuple[Any, ...], conn: Any, parent: int) -> None:
    forked.die_with(parent)
    forked.drop_sockets(conn.fileno())
    with contextlib.suppress(OSError):  # nicer than the server, whose requests come first
        os.nice(SOLVE_NICE)
    try:
        conn.send(("done", fn(*args)))
    except BaseException as exc:  # noqa: BLE001 - reported to the parent, which raises it
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
    conn.close()


class SolvePool:
    """Run ``fn(*args)`` (its result picklable) in forked children, ``workers`` at once."""

    def __init__(self, workers: int = 2, queued: int = 8) -> None:
        self.workers = workers
        self.queued = queued
        self._slots = threading.BoundedSemaphore(workers)
        self._lock = threading.Lock()
        self._waiting = 0
        self.running = 0

    def run(self, fn: Callable[..., Any], args: tuple[Any, ...], limit_s: float) -> Any:
        """``fn(*args)``'s result; Busy at once when ``workers + queued`` solves are in; TimedOut
        when it ran past ``limit_s + GRACE_S`` (waiting for a worker counts too, up to the
        same again)."""
        with self._lock:
            if self._waiting >= self.workers + self.queued:
                raise Busy(f"{self._waiting} solves running or waiting; try again later")
            self._waiting += 1
        try:
            if not self._slots.acquire(timeout=limit_s + GRACE_S):
                raise Busy("no solver became free in time; try again later")
            try:
                with self._lock:
                    self.running += 1
                return self._in_child(fn, args, limit_s + GRACE_S)
            finally:
                with self._lock:
                    self.running -= 1
                self._slots.release()
        finally:
            with self._lock:
                self._waiting -= 1

    @staticmethod
    def _in_child(fn: Callable[..., Any], args: tuple[Any, ...], deadline_s: float) -> Any:
        mp = multiprocessing.get_context("fork")
        here, there = mp.Pipe()
        child = mp.Process(target=_child, args=(fn, args, there, os.getpid()), daemon=True)
        child.start()
        there.close()
        try:
            end = time.monotonic() + deadline_s
            while not here.poll(0.05):
                if not child.is_alive() and not here.poll():
                    raise RuntimeError(f"the solver process ended ({child.exitcode})")
                if time.monotonic() > end:
                    raise TimedOut(f"the solve ran past {deadline_s:g} s and was stopped")
            kind, value = here.recv()
            if kind == "error":
                raise RuntimeError(value)
            return value
        finally:
            if child.is_alive():
                child.kill()
            child.join(timeout=5)
            here.close()
