"""The event loop every assembly world shares: broadcasts, decisions, wake-ups and dead-locks.

A world keeps a heap of events (time, sequence number, kind, metamodule, payload): a message
reaching a metamodule ("deliver"), a metamodule deciding ("decide") or confirming a reserved
move ("confirm"), and the world's own events (the lattice world's "done"). ``EventWorld`` owns
that queue, delivers every broadcast within its reach (planner.worlds.reach) after the latency,
runs the controllers' decisions, wakes sleepers (planner.worlds.sleepers), draws the pauses,
records the transitions and says why a run is stuck. A world subclasses it and implements how
time passes (``now``) and how a move is executed (``start_move``); when a move ends it calls
``_moved`` (or ``_bumped`` when the move was stopped) and records it with ``_emit``.

Random numbers come from the world's one generator in the order the events need them: a
refactor must keep that order, or the traces change.
"""

from __future__ import annotations

import heapq
import itertools
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING, Any, Generic, Literal, NamedTuple, Protocol, TypeVar

import numpy as np

from planner.control.controller import Controller
from planner.control.force import StrategyName
from planner.control.messages import Leaving, Left, Message, Move, Parked, SeedTaken, Wait
from planner.control.params import DEFAULT_PARAMS, ControllerParams
from planner.control.roles import Plan
from planner.navigation.moves import MetamoduleState
from planner.navigation.occupancy import OccupancyGrid
from planner.worlds.reach import hearers, reach_cells, squared_distances
from planner.worlds.results import TransitionRecord, state_json
from planner.worlds.sleepers import Sleepers

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe

EventKind = Literal["deliver", "decide", "confirm", "done"]
"""deliver: a message (payload) reaches the metamodule; decide: it decides (payload: a sleep
token or None); confirm: its reserved move (payload) is confirmed or withdrawn; done: the move
under way (payload) ends (the lattice world's; the MuJoCo world's physics ends moves)."""


class Event(NamedTuple):
    time: float
    """When it happens (s of world time)."""
    seq: int
    """Order of scheduling: events at one time happen in this order."""
    kind: EventKind
    metamodule: int
    payload: Any
    """A Message (deliver), a sleep token or None (decide), a Move (confirm, done)."""


class WorldTiming(Protocol):
    """The timing every world's configuration gives (s)."""

    @property
    def latency_s(self) -> float:
        """Broadcast delivery delay (s)."""
        ...

    @property
    def latch_s(self) -> tuple[float, float]:
        """Range of the random pause after a transition (s)."""
        ...

    @property
    def deadlock_s(self) -> float:
        """No progress for this long is a dead-lock (s)."""
        ...

    @property
    def max_time_s(self) -> float:
        """Time limit of a run (s)."""
        ...


Timing = TypeVar("Timing", bound=WorldTiming)


class EventWorld(ABC, Generic[Timing]):
    """One assembly of ``recipe`` by controllers of metamodules starting at ``starts``."""

    def __init__(
        self,
        recipe: Recipe,
        starts: list[MetamoduleState],
        strategy: StrategyName,
        grid: OccupancyGrid,
        rng: np.random.Generator,
        timing: Timing,
        params: ControllerParams = DEFAULT_PARAMS,
        plan: Plan | None = None,
        controller: type[Controller] = Controller,
    ) -> None:
        self.recipe = recipe
        self.plan = plan
        """A room's or a reshape's roles (planner.control.roles); None for a plain assembly."""
        self.grid = grid
        """The ground truth: obstacles, the connector floor and the placed metamodules."""
        self.rng = rng
        self.cfg = timing
        self.params = params
        """Every controller's parameters."""
        self.retry_s = params.retry_s
        """After a stopped or withdrawn move, a metamodule decides again this much later (s)."""
        child = rng.spawn(len(starts))
        self.ctl = [
            controller(i, s, recipe, strategy, grid, child[i], params=params, plan=plan)
            for i, s in enumerate(starts)
        ]
        self.queue: list[Event] = []
        self.seq = itertools.count()
        self.asleep = Sleepers(self.seq)
        """Metamodules in a Wait(wake=True)."""
        self.collisions = 0
        self.collision_log: list[dict] = []
        self.moves = [0] * len(starts)
        self._feet_now: np.ndarray | None = None
        self.trace: list[TransitionRecord] = []
        self.on_transition: Callable[[TransitionRecord], None] | None = None
        """Called with each TransitionRecord as soon as it is known (for streaming)."""
        self.filled: list[int] = []
        """Seeds filled, in order."""
        self.last_progress = 0.0
        """When a seed was last filled (or, in the MuJoCo world, taken: MujocoWorld._sent)."""
        self.starts = [state_json(s) for s in starts]
        self.faults: dict[int, float] = {}
        """Metamodule -> when it stops for good (s): no more messages or moves (set_faults)."""
        self.takers: dict[int, set[int]] = {}
        """Seed order -> every metamodule that said it had taken it."""
        self.dead: dict[int, float] = {}
        """The metamodules that have stopped, and when (s)."""
        self._in_place: set[int] = set()
        """Metamodules that start as part of the structure (a reshape's kept and leaving)."""
        if plan is not None:
            self._place_structure(plan)
        self._check_start()

    # ------------------------------------------------------------------ the world's part
    @property
    @abstractmethod
    def now(self) -> float:
        """World time (s)."""

    @abstractmethod
    def start_move(self, i: int, move: Move) -> None:
        """Metamodule ``i`` starts ``move`` (decided, and confirmed if it asked to be)."""

    def _sent(self, sender: int, msg: Message) -> None:
        """``sender`` broadcasts ``msg`` (before it is delivered): a world may note it."""

    # ------------------------------------------------------------------ set-up
    def _place_structure(self, plan: Plan) -> None:
        """A reshape's furniture stands at the start: the kept metamodules fill their seeds,
        the leaving ones are part of it until they start to leave."""
        for order, i in sorted(plan.built.items()):
            self.grid.add(self.ctl[i].state.cells(), dockable=True)
            self.filled.append(order)
            self._in_place.add(i)
        for i, role in enumerate(plan.roles):
            if role.leave:
                self.grid.add(self.ctl[i].state.cells(), dockable=True)
                self._in_place.add(i)

    def _check_start(self) -> None:
        seen: dict[tuple[int, ...], int] = {}
        for i, c in enumerate(self.ctl):
            for cell in map(tuple, c.state.cells().tolist()):
                if cell in seen:
                    raise ValueError(
                        f"metamodules {seen[cell]} and {i} both start in cell {list(cell)}"
                    )
                if i not in self._in_place and self.grid.blocked(np.array([cell]))[0]:
                    raise ValueError(f"metamodule {i} starts in blocked cell {list(cell)}")
                seen[cell] = i
        for i, c in enumerate(self.ctl):
            s = c.state
            if i in self._in_place:
                continue
            if not self.grid.is_connector(np.array([s.cell]), s.fixed_face()[None])[0]:
                raise ValueError(f"metamodule {i} does not start on a connector at {list(s.cell)}")

    def set_faults(self, faults: dict[int, float]) -> None:
        """Metamodule -> the time (s) it stops for good (issue: faults, ``--fail N``)."""
        self.faults = dict(faults)

    def _stopped(self, i: int) -> bool:
        """Whether ``i`` has stopped (a fault): from its fault time on it neither hears, nor
        decides, nor says anything more; a move under way ends, and what the move's end
        says (a seed filled) still goes out (the world's part)."""
        if i in self.dead:
            return True
        t = self.faults.get(i)
        if t is None or self.now < t:
            return False
        self.dead[i] = self.now
        return True

    def _first_decisions(self) -> None:
        """Everyone decides first within the first second."""
        for i in range(len(self.ctl)):
            self._push(float(self.rng.uniform(0.0, 1.0)), "decide", i)

    # ------------------------------------------------------------------ events
    def _push(self, t: float, kind: EventKind, mm: int, payload: Any = None) -> None:
        heapq.heappush(self.queue, Event(t, next(self.seq), kind, mm, payload))

    def _handle(self, ev: Event) -> None:
        """Deliver a message, or run a decision or a confirmation (the world's own kinds are
        the world's to handle)."""
        i, payload = ev.metamodule, ev.payload
        if self.faults and self._stopped(i):
            return
        if ev.kind == "deliver":
            self._broadcast(i, self.ctl[i].receive(payload, self.now))
            self._wake(i, payload)
        elif ev.kind == "decide":
            if self.asleep.current(i, payload):
                self._decide(i)
        elif ev.kind == "confirm":
            self._confirm(i, payload)
        else:
            raise ValueError(f"{type(self).__name__} cannot handle a {ev.kind!r} event")

    def _feet(self) -> np.ndarray:
        """(N, 3) fixed-end cells of every metamodule, as they stand now: built once, then
        kept by ``_moved`` (a metamodule's state changes only when a move of it ends), since
        every broadcast asks for it."""
        if self._feet_now is None:
            self._feet_now = np.array([c.state.cell for c in self.ctl], dtype=np.int64)
        return self._feet_now

    def _broadcast(self, sender: int, msgs: list[Message]) -> None:
        """Each message reaches the others within its reach after the latency."""
        if not msgs:
            return
        d2 = squared_distances(self._feet(), sender)
        t = self.now + self.cfg.latency_s
        for msg in msgs:
            self._sent(sender, msg)
            self._structure_news(sender, msg)
            for j in hearers(d2, reach_cells(msg)):
                self._push(t, "deliver", j, msg)

    def _structure_news(self, sender: int, msg: Message) -> None:
        """A leaver's cells leave the structure; leaving and parking are progress; who took
        which seed is kept (a seed taken again after its taker stopped)."""
        if isinstance(msg, SeedTaken):
            self.takers.setdefault(msg.seed, set()).add(sender)
        elif isinstance(msg, Leaving):
            self.grid.remove(np.array(msg.cells, dtype=np.int64), dockable=True)
        elif isinstance(msg, (Left, Parked)):
            self.last_progress = self.now

    def _wake(self, j: int, msg: Message) -> None:
        """A seed was taken or filled: a sleeping metamodule decides again soon."""
        token = self.asleep.wake(j, msg)
        if token is not None:
            self._push(self.now + float(self.rng.uniform(0.0, 0.5)), "decide", j, token)

    def _pause(self) -> float:
        """A random latch pause (s)."""
        return float(self.rng.uniform(*self.cfg.latch_s))

    def _decide(self, i: int) -> None:
        c = self.ctl[i]
        if c.idle:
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
            self.start_move(i, decision)

    def _confirm(self, i: int, move: Move) -> None:
        go, msgs = self.ctl[i].confirm(move, self.now)
        self._broadcast(i, msgs)
        if go:
            self.start_move(i, move)
        else:
            self._push(self.now + self.retry_s * float(self.rng.uniform(0.3, 1.0)), "decide", i)

    # ------------------------------------------------------------------ moves ending
    def _record(
        self, i: int, move: Move, t_start: float, t_end: float, collided: bool
    ) -> TransitionRecord:
        """The trace record of ``move`` by ``i`` (before its controller is told it ended)."""
        c = self.ctl[i]
        return TransitionRecord(
            t_start=t_start,
            t_end=t_end,
            metamodule=i,
            kind=move.kind,
            start=state_json(c.state),
            target=move.target,
            cells_before=sorted(c.state.cells().tolist()),
            cells_after=move.after.cells().tolist(),
            force=[round(float(v), 4) for v in move.force],
            collided=collided,
        )

    def _emit(self, record: TransitionRecord) -> None:
        self.trace.append(record)
        if self.on_transition is not None:
            self.on_transition(record)

    def _moved(self, i: int, move: Move) -> list[Message]:
        """``move`` by ``i`` is complete: its controller is told, a fold fills its seed.
        Returns what the controller broadcasts."""
        c = self.ctl[i]
        msgs = c.moved(move, self.now)
        if self._feet_now is not None:
            self._feet_now[i] = c.state.cell
        self.moves[i] += 1
        if move.fold:
            assert c.seed is not None  # a metamodule folds into the seed it has taken
            self.filled.append(c.seed)
            self.grid.add(c.state.cells(), dockable=True)
            self.last_progress = self.now
        return msgs

    def _bumped(self, i: int, cells: Sequence[Sequence[int]] = ()) -> None:
        """The world stopped ``i``'s move (it met ``cells``): it stays where it was and
        decides again after retry_s and a pause."""
        self._broadcast(i, self.ctl[i].bumped(self.now, cells))
        self._push(self.now + self.retry_s + self._pause(), "decide", i)

    # ------------------------------------------------------------------ ending
    def _deadlocked(self, t: float) -> bool:
        return t - self.last_progress > self.cfg.deadlock_s

    def _stop_reason(self, t: float) -> str | None:
        """Why the run stops at time ``t``: a dead-lock or the time limit; None to go on."""
        if self._deadlocked(t):
            return self._deadlock_reason()
        if t > self.cfg.max_time_s:
            return f"time limit of {self.cfg.max_time_s:.0f} s reached"
        return None

    def _deadlock_reason(self) -> str:
        """Who waits for what, by the controllers' last reasons."""
        waiting: dict[str, list[int]] = {}
        for i, c in enumerate(self.ctl):
            if i in self.dead:
                waiting.setdefault("stopped (a fault)", []).append(i)
            elif not c.idle:
                waiting.setdefault(c.last_reason, []).append(i)
        parts = [f"{', '.join(map(str, ids))}: {why}" for why, ids in waiting.items()]
        return (
            f"no progress for {self.cfg.deadlock_s:.0f} s at seed {len(self.filled)} "
            f"({'; '.join(parts)})"
        )

    def _final_cells(self) -> list[list[int]]:
        """The cells of the placed metamodules, sorted."""
        done = [c for c in self.ctl if c.done]
        return [
            list(cell) for cell in sorted(tuple(v) for c in done for v in c.state.cells().tolist())
        ]

    @property
    def all_filled(self) -> bool:
        return len(self.filled) == len(self.recipe.seeds)

    @property
    def finished(self) -> bool:
        """Every seed filled and, in a reshape, every leaver off and every extra parked."""
        if not self.all_filled:
            return False
        if self.plan is None:
            return True
        return all(
            c.idle or (c.park is None and (c.leave is None or not c.leave.active)) for c in self.ctl
        )


__all__ = ["Event", "EventKind", "EventWorld", "WorldTiming"]
