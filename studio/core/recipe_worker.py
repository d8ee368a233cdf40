"""Background recipe solving for the live view: the newest edit always wins.

One daemon thread solves the most recent request; a request that arrives while a solve runs
supersedes it (its result is dropped, and only the newest pending request is solved next), so
a burst of edits costs at most one stale solve and the UI thread never waits.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass

from studio.core.editor import Cell
from studio.core.service import RecipeOutcome, generate_recipe


@dataclass(frozen=True)
class RecipeRequest:
    generation: int
    cells: tuple[Cell, ...]
    type_name: str


Solver = Callable[[list[Cell], str], RecipeOutcome]


class RecipeWorker:
    """Solve requests in the background; ``on_result(generation, outcome)`` gets fresh results."""

    def __init__(
        self,
        on_result: Callable[[int, RecipeOutcome], None],
        solver: Solver | None = None,
        time_limit_s: float = 5.0,
    ) -> None:
        self._on_result = on_result
        self._solver = solver or (
            lambda cells, t: generate_recipe(cells, t, time_limit_s=time_limit_s)
        )
        self._cv = threading.Condition()
        self._pending: RecipeRequest | None = None
        self._generation = 0
        self._busy = False
        self._stopped = False
        self.superseded = 0
        """Number of finished solves whose result was dropped because a newer edit came."""
        self._thread = threading.Thread(target=self._loop, name="recipe-worker", daemon=True)
        self._thread.start()

    @property
    def generation(self) -> int:
        return self._generation

    def submit(self, cells: list[Cell] | frozenset[Cell], type_name: str) -> int:
        """Queue a solve of ``cells``; returns its generation number."""
        with self._cv:
            self._generation += 1
            self._pending = RecipeRequest(self._generation, tuple(sorted(cells)), type_name)
            self._cv.notify_all()
            return self._generation

    def idle(self) -> bool:
        with self._cv:
            return self._pending is None and not self._busy

    def wait_idle(self, timeout: float = 30.0) -> bool:
        with self._cv:
            return self._cv.wait_for(lambda: self._pending is None and not self._busy, timeout)

    def stop(self) -> None:
        with self._cv:
            self._stopped = True
            self._cv.notify_all()
        self._thread.join(timeout=10)

    def _loop(self) -> None:
        while True:
            with self._cv:
                self._cv.wait_for(lambda: self._pending is not None or self._stopped)
                if self._stopped:
                    return
                req = self._pending
                self._pending = None
                self._busy = True
            assert req is not None
            try:
                outcome = self._solver(list(req.cells), req.type_name)
            except Exception as exc:  # noqa: BLE001 - reported in the UI, never kills the thread
                outcome = RecipeOutcome(list(req.cells), req.type_name)
                outcome.error = {
                    "code": "internal",
                    "message": f"the recipe solver failed: {type(exc).__name__}: {exc}",
                    "cells": [],
                    "other_types": [],
                }
            with self._cv:
                fresh = req.generation == self._generation
                if not fresh:
                    self.superseded += 1
            if fresh:
                try:
                    self._on_result(req.generation, outcome)
                except Exception:  # noqa: BLE001 - a UI callback error must not stop solving
                    import traceback

                    traceback.print_exc()
            with self._cv:
                self._busy = False
                self._cv.notify_all()
