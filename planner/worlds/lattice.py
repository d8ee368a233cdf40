"""The fast lattice world: event-driven, asynchronous execution of the controllers.

Each transition takes its hardware duration times a random factor plus a random latch pause,
drawn from the seeded generator, so steps interleave as on the real robots. The world is the
ground truth: it delivers broadcasts (planner.worlds.base), records a collision whenever a
starting transition's cloud overlaps a cell another metamodule occupies or is sweeping (and
stops that transition, so no two metamodules ever share a cell), detects dead-locks (no seed
filled for a while) and writes the trace. docs/assembly.md describes the controllers it runs.
"""

from __future__ import annotations

import heapq
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from planner.control.controller import Controller
from planner.control.force import StrategyName
from planner.control.messages import Move
from planner.control.params import DEFAULT_PARAMS, ControllerParams
from planner.control.roles import Plan
from planner.navigation.moves import MetamoduleState
from planner.navigation.occupancy import OccupancyGrid
from planner.worlds.base import EventWorld
from planner.worlds.results import AssemblyResult, TransitionRecord

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe

Cells = set[tuple[int, ...]]

NEAR_CELLS = 10
"""Only metamodules within this many cells (each axis) of a mover's fixed end are tested for
collision: a transition's cloud stays within reach of the fixed end."""


@dataclass(frozen=True)
class WorldConfig:
    """Timing and limits of a lattice world (seconds of simulated time)."""

    latency_s: float = 0.05
    """Broadcast delivery delay."""
    duration_jitter: tuple[float, float] = (0.9, 1.4)
    """A transition takes its hardware duration times a factor drawn uniformly from this."""
    latch_s: tuple[float, float] = (0.3, 1.2)
    """Random pause after each transition (latching, sensing, computing)."""
    deadlock_s: float = 300.0
    """No seed filled for this long is a dead-lock."""
    max_time_s: float = 20000.0


class LatticeWorld(EventWorld[WorldConfig]):
    """Runs one assembly of ``recipe`` by metamodules starting at ``starts``; time jumps from
    event to event, and a move ends with a "done" event after its drawn duration."""

    def __init__(
        self,
        recipe: Recipe,
        starts: list[MetamoduleState],
        strategy: StrategyName,
        grid: OccupancyGrid,
        rng: np.random.Generator,
        config: WorldConfig | None = None,
        check: bool = False,
        params: ControllerParams = DEFAULT_PARAMS,
        plan: Plan | None = None,
        controller: type[Controller] = Controller,
    ) -> None:
        timing = WorldConfig() if config is None else config
        super().__init__(recipe, starts, strategy, grid, rng, timing, params, plan, controller)
        self.check = check
        """Check the invariants (no shared cell, everyone attached, seeds in order) after
        every transition."""
        self.cells: list[Cells] = [set(map(tuple, s.cells().tolist())) for s in starts]
        """The cells each metamodule occupies."""
        self.motion: dict[int, tuple[float, Cells, Move]] = {}
        """Moves under way: start time (s), the cloud's cells, the move."""
        self.clock = 0.0

    @property
    def now(self) -> float:
        return self.clock

    # ------------------------------------------------------------------ moves
    def start_move(self, i: int, move: Move) -> None:
        """The move starts unless its cloud meets a cell another metamodule holds or sweeps:
        then it is a collision, and the mover is bumped."""
        cloud = set(map(tuple, move.cloud.tolist()))
        near = np.abs(self._feet() - np.asarray(self.ctl[i].state.cell)).max(axis=1)
        near = near <= NEAR_CELLS
        near[i] = False
        for j in np.flatnonzero(near).tolist():
            busy = self.motion[j][1] if j in self.motion else self.cells[j]
            if cloud & busy:
                self.collisions += 1
                self.collision_log.append(
                    {"time": self.now, "metamodules": [i, j], "cells": sorted(cloud & busy)}
                )
                self._emit(self._record(i, move, self.now, self.now, collided=True))
                self._bumped(i, sorted(cloud & busy))
                return
        dur = move.duration_s * float(self.rng.uniform(*self.cfg.duration_jitter))
        self.motion[i] = (self.now, cloud, move)
        self._push(self.now + dur, "done", i, move)

    def _done(self, i: int, move: Move) -> None:
        t_start = self.motion.pop(i)[0]
        self._emit(self._record(i, move, t_start, self.now, collided=False))
        msgs = self._moved(i, move)
        self.cells[i] = set(map(tuple, self.ctl[i].state.cells().tolist()))
        self._broadcast(i, msgs)
        if self.check:
            self._check_invariants()
        if not self.ctl[i].idle and not (self.faults and self._stopped(i)):
            self._push(self.now + self._pause(), "decide", i)

    def _check_invariants(self) -> None:
        owner: dict = {}
        for i, cells in enumerate(self.cells):
            for cell in cells:
                if cell in owner:
                    raise AssertionError(f"metamodules {owner[cell]} and {i} share cell {cell}")
                owner[cell] = i
        for i, c in enumerate(self.ctl):
            if c.idle or (c.leave is not None and not c.leave.started):
                continue
            s = c.state
            if not self.grid.is_connector(np.array([s.cell]), s.fixed_face()[None])[0]:
                raise AssertionError(f"metamodule {i} is not attached at {s.cell}")
        groups = self.recipe.groups or (0,) * len(self.recipe.seeds)
        for g in set(groups):
            mine = [o for o in self.filled if groups[o] == g]
            every = [s.order for s in self.recipe.seeds if groups[s.order] == g]
            if mine != every[: len(mine)]:
                raise AssertionError(f"seeds filled out of order: {self.filled}")

    # ------------------------------------------------------------------ running
    def run(
        self,
        progress: Callable[[int, int, float], None] | None = None,
        on_transition: Callable[[TransitionRecord], None] | None = None,
    ) -> AssemblyResult:
        """Runs to the end; ``progress(filled, n_seeds, now)`` after each transition,
        ``on_transition(record)`` with each TransitionRecord as soon as it is known (for
        streaming)."""
        self.on_transition = on_transition
        t_wall = time.perf_counter()
        self._first_decisions()
        stop: str | None = None
        while self.queue:
            ev = heapq.heappop(self.queue)
            stop = self._stop_reason(ev.time)
            if stop is not None:
                if self._deadlocked(ev.time):
                    self.clock = self.last_progress + self.cfg.deadlock_s
                break
            self.clock = ev.time
            if ev.kind == "done":
                self._done(ev.metamodule, ev.payload)
                if progress is not None:
                    progress(len(self.filled), len(self.recipe.seeds), self.now)
            else:
                self._handle(ev)
            if self.finished:
                break
        success = self.finished
        return AssemblyResult(
            success=success,
            moves_total=sum(self.moves),
            moves_per_metamodule=list(self.moves),
            collisions=self.collisions,
            deadlock=False if success else (stop or "no events left"),
            sim_time_s=self.now,
            wall_time_s=time.perf_counter() - t_wall,
            seeds_filled=len(self.filled),
            trace=self.trace,
            final_cells=self._final_cells(),
            starts=self.starts,
        )


__all__ = ["NEAR_CELLS", "LatticeWorld", "WorldConfig"]
