"""The reconfiguration controller of one metamodule, written once for every world
(docs/architecture.md; docs/assembly.md, "The world interface").

It knows the static environment, the recipe, what it hears (status messages within range;
seed messages from everyone) and itself. The world calls ``decide`` when the metamodule is
idle and ``moved`` when a transition has finished; a decision is a Move or a Wait, plus the
messages to broadcast before acting. Nothing here knows how a world executes a move: the
lattice world schedules an event, the MuJoCo world drives joints and welds.

One decision procedure serves every strategy (``Controller._decide``); where the paper's
strategies (planner/control/paper.py) and ours (planner/control/ours/) differ it asks its
``Strategy`` (planner/control/strategy.py).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

import numpy as np

from planner.control.backing_off import FoldWatch
from planner.control.candidates import Candidates, candidates, score_on_map, step_back_cost
from planner.control.cells import as_cell, cell_tuples, pose_config, pose_of
from planner.control.evacuation import evacuate, out_of_the_way
from planner.control.folding import Folding
from planner.control.force import OUR_STRATEGY, STRATEGIES, StrategyName
from planner.control.hearing import Hearing
from planner.control.knowledge import Knowledge, SeedMaps
from planner.control.leaving import Leave
from planner.control.local_plan import LocalPlanner
from planner.control.messages import (
    Cell,
    Confirmed,
    Decided,
    Freed,
    Message,
    Move,
    Parked,
    SeedFilled,
    SeedTaken,
    Status,
    Wait,
)
from planner.control.ours.reserve import ReserveStrategy
from planner.control.ours.standoff import StandOff
from planner.control.paper import PaperStrategy
from planner.control.params import DEFAULT_PARAMS, ControllerParams
from planner.control.parking import park_step
from planner.control.roles import Plan
from planner.control.strategy import Strategy
from planner.control.transitions import step_move
from planner.navigation.moves import MetamoduleState
from planner.navigation.occupancy import OccupancyGrid

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe


def make_strategy(
    name: StrategyName, knowledge: Knowledge, folding: Folding, local: LocalPlanner
) -> Strategy:
    """The rules of strategy ``name`` for the metamodule that ``knowledge`` is about."""
    if name == OUR_STRATEGY:
        return ReserveStrategy(knowledge, folding, local)
    return PaperStrategy(name, knowledge)


class Controller:
    """One metamodule's distributed controller."""

    def __init__(
        self,
        mm_id: int,
        state: MetamoduleState,
        recipe: Recipe,
        strategy: StrategyName,
        static: OccupancyGrid,
        rng: np.random.Generator,
        params: ControllerParams = DEFAULT_PARAMS,
        plan: Plan | None = None,
    ) -> None:
        if strategy not in STRATEGIES:
            raise ValueError(f"unknown strategy {strategy!r}; valid: {', '.join(STRATEGIES)}")
        self.params = params
        self.knowledge = Knowledge(mm_id, state, recipe, static, rng, params, plan)
        self.folding = Folding(self.knowledge)
        self.local = LocalPlanner(self.knowledge)
        self.strategy = make_strategy(strategy, self.knowledge, self.folding, self.local)
        self.seed: int | None = None
        """The seed this metamodule has taken and is folding into."""
        self.done = False
        self.last_reason = "starting"
        """What it did last, moving or waiting (for a dead-lock report)."""
        self.last_decide = -np.inf
        """When it last decided (s)."""
        role = self.hearing.role
        if role.built is not None:  # a reshape keeps it where it is: furniture from the start
            self.seed, self.done, self.last_reason = role.built, True, "built"
        clear_of = () if plan is None else plan.clear_of
        self.leave = Leave(self.knowledge, role.leave, role.turn, clear_of) if role.leave else None
        """A reshape's way off the structure for it (None: it is not leaving)."""
        self.park = role.park
        """Its storage slot when no seed is left for it (None: it stays where it is)."""
        self.parked = False
        self.wait = role.wait
        """Where it waits, off the structure, until a seed is ready for it (None: there)."""
        self.fold_clear: frozenset = frozenset()
        """The cells its fold into its taken seed sweeps (as its SeedTaken said)."""
        self.fold_watch = FoldWatch(self.params, self.strategy)
        self._went = False
        """A room: it has left its place in storage's queue (it does not queue again)."""

    @property
    def idle(self) -> bool:
        """Nothing left to do: folded into the furniture, or parked in storage."""
        return self.done or self.parked

    @property
    def id(self) -> int:
        return self.knowledge.id

    @property
    def state(self) -> MetamoduleState:
        return self.knowledge.state

    @state.setter
    def state(self, state: MetamoduleState) -> None:
        self.knowledge.state = state

    @property
    def view(self) -> OccupancyGrid:
        return self.knowledge.view

    @property
    def hearing(self) -> Hearing:
        return self.knowledge.hearing

    @property
    def seeds(self) -> SeedMaps:
        return self.knowledge.seeds

    @property
    def taken(self) -> dict[int, int]:
        """Seed order -> the metamodule folding into it, as heard."""
        return self.knowledge.hearing.taken

    # ---------------------------------------------------------------- hearing
    def receive(self, msg: Message, now: float) -> list[Message]:
        """Take in a broadcast; what to broadcast in reply (Strategy.greets: our status)."""
        gap = self.hearing.unheard_moved(msg, now)
        last = self.hearing.take_in(msg, now)
        if isinstance(msg, Freed) and msg.seed == self.seed and not self.done:
            # presumed dead but folding into it: say so again, the seed is not free
            self.hearing.take(msg.seed, self.id)
            return [SeedTaken(self.id, now, msg.seed, self.fold_clear)]
        if last is not None and self.strategy.greets(now - last, gap) and not self.done:
            return [self.status(now)]
        return []

    def neighbours(self, now: float) -> list[Status]:
        """The status messages of the neighbours within range that are still known at ``now``
        (the paper: heard since the previous decision; ours: within memory_s)."""
        oldest = self.strategy.memory_start(now, self.last_decide)
        return self.hearing.neighbours(now, oldest, self.state.cell)

    def status(self, now: float) -> Status:
        k = self.knowledge
        return Status(
            k.id,
            now,
            as_cell(int(v) for v in k.state.cell),
            cell_tuples(k.state.cells()),
            float("inf") if self.done or self._waiting_elsewhere() else self.strategy.status_key(),
            self.done,
            None if self.hearing.plain or self.done else self.hearing.active_seed(),
        )

    def _queued(self) -> bool:
        """A room's metamodule still waiting in storage for its turn at its home piece:
        fewer than ``queue - queue_ahead`` of the piece's seeds are taken."""
        h = self.hearing
        role = h.role
        wait_for = role.queue - self.params.queue_ahead
        if role.home is None or wait_for <= 0 or self._went:
            return False
        self._went = h.taken_in(role.home) >= wait_for
        return not self._went

    def _waiting_elsewhere(self) -> bool:
        """A room's or a reshape's metamodule whose seed is not ready yet, or still queued in
        storage: it claims no priority (priority keys compare metamodules going for the same
        seed; one waiting for another piece's or a later claimed seed stood in the way of the
        one going in)."""
        h = self.hearing
        if h.plain:
            return False
        if self._queued():
            return True
        target = h.active_seed()
        return target is None or not h.seed_ready(target)

    # ---------------------------------------------------------------- deciding
    def decide(self, now: float) -> Decided:
        """What to do now, and what to broadcast before doing it."""
        if self.idle:
            return Decided(Wait(np.inf, "done"), [])
        k = self.knowledge
        freed: list[int] = []
        if self.params.fault_watch:
            p = self.params
            freed = self.hearing.watch(
                now, as_cell(k.state.cell), p.silence_s, p.seed_timeout_s, k.own_cells()
            )
        neighbours = self.neighbours(now)
        self.last_decide = now
        out: list[Message] = [self.status(now), *(Freed(k.id, now, s) for s in freed)]
        decision = self._decided_around(
            self._blocking(neighbours, now), lambda: self._decide(now, neighbours, out)
        )
        out.extend(self.strategy.announce(decision, now))
        return Decided(decision, out)

    def _decided_around(
        self, blocking: np.ndarray, decide: Callable[[], Move | Wait]
    ) -> Move | Wait:
        """``decide()`` with the neighbours' ``blocking`` cells in view as obstacles for the
        decision only, and ``last_reason`` set from what it decided."""
        k = self.knowledge
        k.blocking = blocking
        k.view.add(blocking, dockable=False)
        try:
            decision = decide()
        finally:
            k.view.remove(blocking, dockable=False)
        if isinstance(decision, Wait):
            self.last_reason = decision.reason
        else:
            target = self.hearing.active_seed()
            self.last_reason = f"moving ({decision.kind}s) without reaching seed {target}"
        return decision

    def _blocking(self, neighbours: list[Status], now: float) -> np.ndarray:
        """Cells of the neighbours and of the reservations heard, its own aside, in view."""
        cells: list[Cell] = [c for n in neighbours for c in n.cells]
        cells.extend(self.strategy.reserved_cells(now))
        heard = np.array(cells, dtype=np.int64).reshape(-1, 3)
        own = self.knowledge.own_cells()
        blockers = np.array([c for c in cell_tuples(heard) if c not in own], dtype=np.int64)
        blockers = blockers.reshape(-1, 3)
        return blockers[self.view.inside(blockers)]

    def _decide(self, now: float, neighbours: list[Status], out: list[Message]) -> Move | Wait:
        """The decision procedure, in the order its rules apply."""
        k, p, rules = self.knowledge, self.params, self.strategy
        if self.seed is not None:
            if p.fault_watch:
                if self.folding.blocked_for_good(self.seed):
                    return self._give_up(now, out)
                # still at it: the others must not take the seed from it
                out.append(SeedTaken(k.id, now, self.seed, self.fold_clear))
            return self._fold(now, out)
        if self.leave is not None and self.leave.active:
            return self.leave.decide(now, out, rules.confirms)
        if self.wait is not None:
            waiting = self._to_waiting_place()
            if waiting is not None:
                return waiting
        first = rules.first_look()
        if first is not None:
            return first
        if self._queued():
            role = self.hearing.role
            return Wait(p.standoff_wait_s, f"in storage, queued for piece {role.home}", wake=True)
        target = self.hearing.active_seed()
        if target is None:
            spare = out_of_the_way(self.knowledge, self.hearing, self.strategy, now)
            return spare or self._no_seed(now, out)
        # waiting for a seed not ready yet (a room's, a reshape's claim) it has no way in of
        # its own to keep: it makes way for anyone's (a claimant of an earlier seed asked
        # those waiting for later ones, and they heard only requests for their own seed)
        ready = self.hearing.seed_ready(target)
        idle = not self.hearing.plain and not ready
        foot = as_cell(int(v) for v in k.state.cell)
        clear = self.hearing.clear_cells(foot) | rules.asked_to_clear(None if idle else target, now)
        if k.own_cells() & clear:
            return evacuate(k, clear, target, rules.looks_ahead_evacuating, rules.confirms)
        if not ready:
            # the force field has no sink until the seed being folded into is filled
            return Wait(p.standoff_wait_s, f"seed {target} not active yet", wake=True)
        poses = self.seeds.poses(target)
        on_seed = self._on_connector(target, poses, now, out)
        if on_seed is not None:
            return on_seed
        paused = rules.pause(neighbours)
        if paused is not None:
            return paused
        standoff = rules.stand_off(target, neighbours, now)
        if standoff is not None:
            step_out = standoff.step_out(target)
            if step_out is not None:
                return step_out
        keepout = self._keepout(standoff, clear)
        if standoff is not None:
            again = standoff.seen_before(target, keepout, neighbours, now)
            if again is not None:
                return again
        c = candidates(k, target, keepout, neighbours, rules.alpha)
        if c is None:
            return Wait(p.retry_s, "no feasible move")
        if not c.mapped:
            c.score = rules.score_off_map(c, target, now)
        step_back_cost(k, c)
        if c.mapped:
            on_map = self._on_the_map(target, c, poses, standoff is not None, now, out)
            if on_map is not None:
                return on_map
        if standoff is not None:
            wait = standoff.choose(c, target)
            if wait is not None:
                return wait
        return self._pick(c, now)

    def _fold(self, now: float, out: list[Message]) -> Move | Wait:
        """Fold into the taken seed, or give it up when neighbours have blocked the fold too
        long (planner.control.backing_off)."""
        assert self.seed is not None
        move = self.folding.fold(self.seed, self.strategy.confirms)
        return self._give_up(now, out) if self.fold_watch.too_long(move, now) else move

    def _give_up(self, now: float, out: list[Message]) -> Wait:
        """A taker whose fold is blocked for good (a fault watch's: by a dead one, no neighbour
        in it, nobody will make way) or for too long frees the seed and comes at it again in
        another arrival pose (it does not take the seed from this one again)."""
        k, order = self.knowledge, self.seed
        assert order is not None
        k.dead.add((order, *pose_config(k.state)))
        self.fold_watch.gave_up.add((order, *pose_config(k.state)))
        self.seed, self.fold_clear = None, frozenset()
        self.hearing.untake(order)
        out.append(Freed(k.id, now, order))
        return Wait(self.params.retry_s, f"fold into seed {order} blocked for good: freed it")

    def _to_waiting_place(self) -> Move | Wait | None:
        """A leaver off the structure walks to where it waits while no seed is ready for it;
        None once there, or once its seed is ready (it goes to build)."""
        target = self.hearing.active_seed()
        if target is not None and self.hearing.seed_ready(target):
            self.wait = None
            return None
        assert self.wait is not None
        step = park_step(self.knowledge, self.wait, self.strategy.confirms, stand=False)
        if step is None:
            self.wait = None
        return step

    def _no_seed(self, now: float, out: list[Message]) -> Move | Wait:
        """No seed left for it: to its storage slot, if it has one."""
        if self.park is None:
            return Wait(self.params.retry_s, "no seed left")
        step = park_step(self.knowledge, self.park, self.strategy.confirms)
        if step is not None:
            return step
        self.parked = True
        out.append(Parked(self.id, now, cell_tuples(self.state.cells())))
        return Wait(np.inf, "parked in storage")

    def _on_connector(
        self, target: int, poses: dict, now: float, out: list[Message]
    ) -> Move | Wait | None:
        """Standing on seed ``target``'s connector in an arrival pose: take the seed and fold
        in (broadcasting SeedTaken with the cells of the fold), or wait for it to activate."""
        k = self.knowledge
        here = (k.state.fixed_end, k.state.rot)
        if tuple(k.state.cell) != tuple(self.seeds.seed(target).foot) or here not in poses:
            return None
        if (target, *pose_config(k.state)) in self.fold_watch.gave_up:
            return None
        if not self.strategy.may_take(target, poses[here]):
            return None
        if self.hearing.seed_ready(target) and target == self.hearing.active_seed():
            self.seed = target
            self.hearing.take(target, k.id)
            self.fold_clear = frozenset(self.folding.fold_cells(target))
            out.append(SeedTaken(k.id, now, target, self.fold_clear))
            return self._fold(now, out)
        return Wait(
            self.params.retry_s, f"on seed {target}'s connector, waiting for it to activate"
        )

    def _keepout(self, standoff: StandOff | None, clear: set[Cell]) -> np.ndarray | None:
        """Cells its steps keep out of besides what is blocked: a stand-off's, and the cells
        asked to be kept clear."""
        keepout = None if standoff is None else standoff.keepout()
        if clear:
            extra = np.array(sorted(clear), dtype=np.int64).reshape(-1, 3)
            extra = extra[self.view.inside(extra)]
            keepout = extra if keepout is None else np.concatenate([keepout, extra])
        return keepout

    def _on_the_map(
        self,
        target: int,
        c: Candidates,
        poses: dict,
        later: bool,
        now: float,
        out: list[Message],
    ) -> Move | Wait | None:
        """Here or some landing is on the approach map: the map scores the steps; the one with
        priority (``later``: another has it) close in plans its last steps exactly, turns onto
        the map's chain, or turns towards a step closer; None to pick among the steps."""
        k, p, rules = self.knowledge, self.params, self.strategy
        cache = self.folding.cache(self.seeds.seed(target).foot)
        best_d = score_on_map(k, c, target, poses, cache)
        here_d = c.here_d
        chain_here = c.held.get(pose_of(k.state), ())
        if not later and here_d is not None and 0 < here_d <= p.local_steps:
            # close in, plan the last steps exactly on what this metamodule knows (its own
            # configuration, the structure, its neighbours): the map counts poses only
            plan = self.local.plan(c.steps, poses, cache, chain_here, rules.confirms)
            if plan is not None:
                return plan
            no_plan = rules.no_local_plan(target, c.steps, poses, chain_here, now, out)
            if no_plan.decision is not None:
                return no_plan.decision
            # the map counts poses, not configurations: landed here in one from which no way
            # in exists, it would swing between map distances for ever
            if no_plan.dead:
                k.no_way_in(target)
        closer = c.dist >= 0
        if here_d is not None:
            closer &= c.dist < here_d
        if (
            not later
            and here_d is not None
            and here_d > 0
            and chain_here
            and k.state.config not in chain_here
            and not (closer & c.chained).any()
            and k.turns < p.max_turns
        ):
            # off the map's chain: turn (foot kept) into a configuration it holds here
            turn = self.local.chain_turn(chain_here, rules.confirms)
            if turn is not None:
                return turn
        stuck = here_d is not None and (best_d is None or best_d >= here_d)
        if later or not stuck or here_d is None:
            return None
        if k.turns < p.max_turns:
            turn = self.local.turn_towards(target, c.steps, here_d, poses, cache, rules.confirms)
            if turn is not None:
                return turn
        return rules.when_stuck(target, c.steps, here_d, poses, now, out)

    def _pick(self, c: Candidates, now: float) -> Move:
        """The best-scoring step, ties broken by the seeded generator (or, when the strategy
        unjams, a random one)."""
        k = self.knowledge
        score = c.score + 1e-3 * k.rng.random(len(c.score))
        if self.strategy.unjams(now):
            pick = int(k.rng.integers(len(c.moves)))
        else:
            pick = int(np.argmax(score))
        return step_move(c.moves, pick, k.force.copy(), self.strategy.confirms)

    def confirm(self, move: Move, now: float) -> Confirmed:
        """Ours: go ahead unless an earlier reservation (or a tie with a lower id) overlaps."""
        return self.strategy.confirm(move, now)

    # ---------------------------------------------------------------- after moving
    def moved(self, move: Move, now: float) -> list[Message]:
        """The transition finished: the new end latched (or the fold is complete)."""
        k = self.knowledge
        out: list[Message] = []
        if move.kind == "step":
            k.previous_cell = as_cell(k.state.cell)
            k.turns = 0
            a = move.after
            key = (a.fixed_end, a.rot, a.cell)
            k.visits[key] = k.visits.get(key, 0) + 1
        k.state = move.after
        k.last_step = now
        if self.leave is not None:
            out.extend(self.leave.moved(move, now))
        if move.fold and self.seed is not None:
            self.done = True
            out.append(SeedFilled(k.id, now, self.seed, cell_tuples(k.state.cells())))
            self.hearing.fill(self.seed)
        out.extend(self.strategy.moved(move, now))
        out.append(self.status(now))
        return out

    def bumped(self, now: float, cells: Sequence[Sequence[int]] = ()) -> list[Message]:
        """The world stopped the transition (a collision with ``cells``): the metamodule stays
        where it was. With the fault watch it remembers what it touched for a while: one that
        stopped for good and was never heard is found so."""
        if self.params.fault_watch and len(cells):
            self.hearing.touched(now, cells)
        return [self.status(now), *self.strategy.bumped(now)]
