"""The fast lattice world: event-driven, asynchronous execution of the controllers (DESIGN §7).

Each transition takes its hardware duration times a random factor plus a random latch pause,
drawn from the seeded generator, so steps interleave as on the real robots. The world is the
ground truth: it delivers broadcasts (status within range, after a latency), records a
collision whenever a starting transition's cloud overlaps a cell another metamodule occupies or
is sweeping (and stops that transition, so no two metamodules ever share a cell), detects
dead-locks (no seed taken or filled for a while) and writes the trace.
"""

from __future__ import annotations

import heapq
import itertools
import time
from dataclasses import dataclass, field

import numpy as np

from planner.control.controller import RETRY_S, Controller
from planner.control.force import RANGE_CELLS
from planner.control.messages import (
    MakeWay,
    Message,
    Move,
    Release,
    Reserve,
    SeedFilled,
    SeedTaken,
    Status,
    Wait,
)
from planner.navigation.moves import MetamoduleState
from planner.navigation.occupancy import OccupancyGrid
from planner.worlds.sleepers import Sleepers

RESERVE_RANGE_CELLS = 9.0
"""Reservation messages reach this far: two clouds can share a cell up to ~8.7 cells apart."""
RELEASE_RANGE_CELLS = RESERVE_RANGE_CELLS + 4.0
"""A Release goes out after the move, from the new fixed end (at most ~3 cells on): it must
reach everyone who heard the Reserve."""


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
    """No seed taken or filled for this long is a dead-lock."""
    max_time_s: float = 20000.0


@dataclass
class TransitionRecord:
    """One transition in the trace."""

    t_start: float
    t_end: float
    metamodule: int
    kind: str
    start: dict
    target: int
    cells_before: list
    cells_after: list
    force: list
    collided: bool = False

    def as_json(self) -> dict:
        return dict(self.__dict__)


@dataclass
class AssemblyResult:
    success: bool
    moves_total: int
    moves_per_metamodule: list[int]
    collisions: int
    deadlock: bool | str
    sim_time_s: float
    wall_time_s: float
    seeds_filled: int
    trace: list[TransitionRecord] = field(default_factory=list, repr=False)
    final_cells: list = field(default_factory=list, repr=False)
    starts: list = field(default_factory=list, repr=False)

    def as_json(self, with_trace: bool = False) -> dict:
        out = result_fields(self)
        if with_trace:
            out.update(trace_fields(self))
        return out


def result_fields(r) -> dict:
    """The result fields every world reports (the lattice world's and the MuJoCo world's)."""
    return {
        "success": r.success,
        "moves_total": r.moves_total,
        "moves_per_metamodule": r.moves_per_metamodule,
        "collisions": r.collisions,
        "deadlock": r.deadlock,
        "sim_time_s": round(r.sim_time_s, 3),
        "wall_time_s": round(r.wall_time_s, 3),
        "seeds_filled": r.seeds_filled,
    }


def trace_fields(r) -> dict:
    """The start states and the trace, for ``with_trace``."""
    return {"starts": r.starts, "trace": [t.as_json() for t in r.trace]}


def state_json(s: MetamoduleState) -> dict:
    return {
        "type": s.type_name,
        "config": s.config,
        "fixed_end": s.fixed_end,
        "rot": s.rot,
        "cell": [int(v) for v in s.cell],
    }


class LatticeWorld:
    """Runs one assembly of ``recipe`` by metamodules starting at ``starts``."""

    def __init__(
        self,
        recipe,
        starts: list[MetamoduleState],
        strategy: str,
        grid: OccupancyGrid,
        rng: np.random.Generator,
        config: WorldConfig | None = None,
        check: bool = False,
    ) -> None:
        self.recipe = recipe
        self.grid = grid
        self.rng = rng
        self.cfg = WorldConfig() if config is None else config
        self.check = check
        child = rng.spawn(len(starts))
        self.ctl = [
            Controller(i, s, recipe, strategy, grid, child[i]) for i, s in enumerate(starts)
        ]
        self.cells = [set(map(tuple, s.cells().tolist())) for s in starts]
        self.motion: dict[int, tuple[float, set, Move]] = {}
        self.queue: list = []
        self.seq = itertools.count()
        self.now = 0.0
        self.collisions = 0
        self.collision_log: list[dict] = []
        self.moves = [0] * len(starts)
        self.trace: list[TransitionRecord] = []
        self.last_progress = 0.0
        self.filled: list[int] = []
        self.starts = [state_json(s) for s in starts]
        self.on_transition = None
        self.asleep = Sleepers(self.seq)
        """Metamodules in a Wait(wake=True)."""
        self._check_start()

    def _check_start(self) -> None:
        seen: dict = {}
        for i, cells in enumerate(self.cells):
            for c in cells:
                if c in seen:
                    raise ValueError(f"metamodules {seen[c]} and {i} both start in cell {list(c)}")
                if self.grid.blocked(np.array([c]))[0]:
                    raise ValueError(f"metamodule {i} starts in blocked cell {list(c)}")
                seen[c] = i
        for i, c in enumerate(self.ctl):
            s = c.state
            if not self.grid.is_connector(np.array([s.cell]), s.fixed_face()[None])[0]:
                raise ValueError(f"metamodule {i} does not start on a connector at {list(s.cell)}")

    # ------------------------------------------------------------------ events
    def _push(self, t: float, kind: str, mm: int, payload=None) -> None:
        heapq.heappush(self.queue, (t, next(self.seq), kind, mm, payload))

    def _feet(self) -> np.ndarray:
        """(N, 3) fixed-end cells of every metamodule, as they stand now."""
        return np.array([c.state.cell for c in self.ctl], dtype=np.int64)

    def _broadcast(self, sender: int, msgs: list[Message]) -> None:
        if not msgs:
            return
        # squared distances between integer cells are exact, so comparing them with the
        # squared range decides exactly as comparing Euclidean norms did
        d2 = ((self._feet() - np.asarray(self.ctl[sender].state.cell)) ** 2).sum(axis=1)
        d2 = d2.astype(np.float64)
        d2[sender] = np.inf
        everyone = [j for j in range(len(self.ctl)) if j != sender]
        t = self.now + self.cfg.latency_s
        for msg in msgs:
            if isinstance(msg, (SeedTaken, SeedFilled)):
                hear = everyone
            else:
                if isinstance(msg, (Reserve, MakeWay)):
                    reach = RESERVE_RANGE_CELLS
                elif isinstance(msg, Release):
                    reach = RELEASE_RANGE_CELLS
                else:
                    reach = RANGE_CELLS
                hear = np.flatnonzero(d2 <= reach * reach).tolist()
            for j in hear:
                self._push(t, "deliver", j, msg)

    def _wake(self, j: int, msg) -> None:
        """A seed was taken or filled: a sleeping metamodule decides again soon."""
        token = self.asleep.wake(j, msg)
        if token is not None:
            self._push(self.now + float(self.rng.uniform(0.0, 0.5)), "decide", j, token)

    def _pause(self) -> float:
        return float(self.rng.uniform(*self.cfg.latch_s))

    def _decide(self, i: int) -> None:
        c = self.ctl[i]
        if c.done:
            return
        decision, msgs = c.decide(self.now)
        self._broadcast(i, msgs)
        if isinstance(decision, Wait):
            token = self.asleep.sleep(i) if decision.wake else None
            t = self.now + decision.seconds * float(self.rng.uniform(0.8, 1.2))
            self._push(t, "decide", i, token)
        elif decision.confirm:
            self._push(self.now + 2 * self.cfg.latency_s + 1e-6, "confirm", i, decision)
        else:
            self._start(i, decision)

    def _confirm(self, i: int, move: Move) -> None:
        go, msgs = self.ctl[i].confirm(move, self.now)
        self._broadcast(i, msgs)
        if go:
            self._start(i, move)
        else:
            self._push(self.now + RETRY_S * float(self.rng.uniform(0.3, 1.0)), "decide", i)

    def _start(self, i: int, move: Move) -> None:
        cloud = set(map(tuple, move.cloud.tolist()))
        near = np.abs(self._feet() - np.asarray(self.ctl[i].state.cell)).max(axis=1) <= 10
        near[i] = False
        for j in np.flatnonzero(near).tolist():
            busy = self.motion[j][1] if j in self.motion else self.cells[j]
            if cloud & busy:
                self.collisions += 1
                self.collision_log.append(
                    {"time": self.now, "metamodules": [i, j], "cells": sorted(cloud & busy)}
                )
                self._emit(self._record(i, move, self.now, collided=True))
                self._broadcast(i, self.ctl[i].bumped(self.now))
                self._push(self.now + RETRY_S + self._pause(), "decide", i)
                return
        dur = move.duration_s * float(self.rng.uniform(*self.cfg.duration_jitter))
        self.motion[i] = (self.now, cloud, move)
        self._push(self.now + dur, "done", i, move)

    def _record(self, i: int, move: Move, t_end: float, collided: bool = False) -> TransitionRecord:
        c = self.ctl[i]
        return TransitionRecord(
            self.motion[i][0] if i in self.motion else self.now,
            t_end,
            i,
            move.kind,
            state_json(c.state),
            move.target,
            sorted(map(list, self.cells[i])),
            move.after.cells().tolist(),
            [round(float(v), 4) for v in move.force],
            collided,
        )

    def _emit(self, record: TransitionRecord) -> None:
        self.trace.append(record)
        if self.on_transition is not None:
            self.on_transition(record)

    def _done(self, i: int, move: Move) -> None:
        self._emit(self._record(i, move, self.now))
        del self.motion[i]
        c = self.ctl[i]
        was_taken = len(c.taken)
        msgs = c.moved(move, self.now)
        self.cells[i] = set(map(tuple, c.state.cells().tolist()))
        self.moves[i] += 1
        if move.fold:
            self.filled.append(c.seed)
            self.grid.add(np.array(sorted(self.cells[i])), dockable=True)
            self.last_progress = self.now
        if len(c.taken) != was_taken:
            self.last_progress = self.now
        self._broadcast(i, msgs)
        if self.check:
            self._check_invariants()
        if not c.done:
            self._push(self.now + self._pause(), "decide", i)

    def _check_invariants(self) -> None:
        owner: dict = {}
        for i, cells in enumerate(self.cells):
            for cell in cells:
                if cell in owner:
                    raise AssertionError(f"metamodules {owner[cell]} and {i} share cell {cell}")
                owner[cell] = i
        for i, c in enumerate(self.ctl):
            if c.done:
                continue
            s = c.state
            if not self.grid.is_connector(np.array([s.cell]), s.fixed_face()[None])[0]:
                raise AssertionError(f"metamodule {i} is not attached at {s.cell}")
        if self.filled != sorted(self.filled) or self.filled != list(range(len(self.filled))):
            raise AssertionError(f"seeds filled out of order: {self.filled}")

    # ------------------------------------------------------------------ running
    def run(self, progress=None, on_transition=None) -> AssemblyResult:
        """Runs to the end; ``progress(filled, n_seeds, now)`` after each transition,
        ``on_transition(record)`` with each TransitionRecord as soon as it is known (for streaming)."""
        self.on_transition = on_transition
        t_wall = time.perf_counter()
        for i in range(len(self.ctl)):
            self._push(float(self.rng.uniform(0.0, 1.0)), "decide", i)
        n_seeds = len(self.recipe.seeds)
        deadlock: bool | str = False
        while self.queue:
            t, _, kind, i, payload = heapq.heappop(self.queue)
            if t - self.last_progress > self.cfg.deadlock_s:
                deadlock = self._deadlock_reason()
                self.now = self.last_progress + self.cfg.deadlock_s
                break
            if t > self.cfg.max_time_s:
                deadlock = f"time limit of {self.cfg.max_time_s:.0f} s reached"
                break
            self.now = t
            if kind == "deliver":
                self._broadcast(i, self.ctl[i].receive(payload, t))
                self._wake(i, payload)
            elif kind == "decide":
                if self.asleep.current(i, payload):
                    self._decide(i)
            elif kind == "confirm":
                self._confirm(i, payload)
            elif kind == "done":
                self._done(i, payload)
                if progress is not None:
                    progress(len(self.filled), n_seeds, self.now)
            if len(self.filled) == n_seeds:
                break
        success = len(self.filled) == n_seeds
        final = sorted(
            tuple(c) for i in range(len(self.ctl)) if self.ctl[i].done for c in self.cells[i]
        )
        return AssemblyResult(
            success,
            sum(self.moves),
            list(self.moves),
            self.collisions,
            False if success else (deadlock or "no events left"),
            self.now,
            time.perf_counter() - t_wall,
            len(self.filled),
            self.trace,
            [list(c) for c in final],
            self.starts,
        )

    def _deadlock_reason(self) -> str:
        waiting = {}
        for i, c in enumerate(self.ctl):
            if not c.done:
                waiting.setdefault(c.last_reason, []).append(i)
        parts = [f"{', '.join(map(str, ids))}: {why}" for why, ids in waiting.items()]
        nxt = len(self.filled)
        return f"no progress for {self.cfg.deadlock_s:.0f} s at seed {nxt} ({'; '.join(parts)})"


__all__ = [
    "AssemblyResult",
    "LatticeWorld",
    "Status",
    "TransitionRecord",
    "WorldConfig",
    "result_fields",
    "trace_fields",
]
