"""Ours: the ``reserve`` strategy (docs/assembly.md, "Our strategy: reserve"): cloud
reservations, a memory of memory_s, listening first, priority by approach steps handed over,
stand-offs, MakeWay requests, open-floor steps and the unjam step, all with broadcasts only."""

from __future__ import annotations

import numpy as np

from planner.control.candidates import Candidates
from planner.control.cells import pose_config
from planner.control.folding import Folding
from planner.control.force import StrategyName
from planner.control.knowledge import Knowledge
from planner.control.local_plan import LocalPlanner
from planner.control.messages import Cell, Confirmed, Message, Move, Release, Status, Wait
from planner.control.ours.makeway import MakeWayRequests
from planner.control.ours.open_floor import OpenFloor
from planner.control.ours.priority import Priority
from planner.control.ours.reservations import Reservations
from planner.control.ours.standoff import StandOff
from planner.control.strategy import NoPlan, Strategy


class ReserveStrategy(Strategy):
    """Our strategy, for one metamodule: its parts, each with its own state."""

    name: StrategyName = "reserve"
    alpha: StrategyName = "slope"
    confirms = True
    looks_ahead_evacuating = True
    backs_off = True

    def __init__(self, knowledge: Knowledge, folding: Folding, local: LocalPlanner) -> None:
        self.k = knowledge
        self._folding = folding
        self.listened = False
        """The first decision (listening for the neighbours) is made."""
        self.priority = Priority(knowledge)
        self.reservations = Reservations(knowledge)
        self.open_floor = OpenFloor(knowledge)
        self.standoff = StandOff(knowledge, self.open_floor)
        self.makeway = MakeWayRequests(knowledge, self.priority, local)

    # ------------------------------------------------------------ hearing
    def memory_start(self, now: float, last_decide: float) -> float:
        # a neighbour standing still sends a status only when it retries, and forgetting it
        # in between caused collisions
        return now - self.k.params.memory_s

    def greets(self, unheard_s: float, moved_unheard_s: float) -> bool:
        # so that a new neighbour knows us before its next move even while we stand still and
        # look only every standoff_wait_s; one that moved while out of range (unheard for a
        # while) missed what we said then, though it may have heard us less than memory_s ago
        p = self.k.params
        return unheard_s > p.memory_s or moved_unheard_s > p.greet_gap_s

    def status_key(self) -> float:
        return self.priority.key()

    def reserved_cells(self, now: float) -> list[Cell]:
        return self.reservations.heard_cells(now)

    # ------------------------------------------------------------ deciding
    def first_look(self) -> Wait | None:
        if self.listened:
            return None
        # the first decision only broadcasts and listens, so that the first move knows the
        # neighbours standing next to it (everyone starts at once)
        self.listened = True
        return Wait(self.k.params.listen_s, "listening for neighbours")

    def asked_to_clear(self, target: int | None, now: float) -> set[Cell]:
        return self.makeway.honoured(target, now)

    def may_take(self, target: int, targets: tuple) -> bool:
        if self._folding.can_fold(targets):
            return True
        # landed on the connector in a configuration from which the structure itself blocks
        # every fold of at most two transitions: taken, it would wait there for ever; not
        # taken, it walks on like any other, and does not land in this configuration here again
        self.k.dead.add((target, *pose_config(self.k.state)))
        return False

    def pause(self, neighbours: list[Status]) -> Wait | None:
        return None

    def stand_off(self, target: int, neighbours: list[Status], now: float) -> StandOff | None:
        """Only the metamodule with priority (the lowest key heard) goes in; the others keep
        out of the goal and of the seed's fold, at a stand-off."""
        self.priority.track_lead(self.priority.rank(neighbours) == 0, now)
        if self.priority.rank(neighbours) > 0:
            return self.standoff
        self.standoff.forget()
        return None

    def score_off_map(self, c: Candidates, target: int, now: float) -> np.ndarray:
        return self.open_floor.score(c, target, now)

    def no_local_plan(
        self,
        target: int,
        steps: dict,
        poses: dict,
        chain_here: tuple,
        now: float,
        out: list[Message],
    ) -> NoPlan:
        return self.makeway.no_local_plan(target, steps, poses, chain_here, now, out)

    def when_stuck(
        self, target: int, steps: dict, here_d: int, poses: dict, now: float, out: list[Message]
    ) -> Wait | None:
        return self.makeway.when_stuck(target, steps, here_d, poses, now, out)

    def unjams(self, now: float) -> bool:
        return now - self.k.last_step > self.k.params.unjam_s

    # ------------------------------------------------------------ after deciding
    def announce(self, decision: Move | Wait, now: float) -> list[Message]:
        if isinstance(decision, Move) and decision.confirm:
            return [self.reservations.reserve(decision, now)]
        return []

    def confirm(self, move: Move, now: float) -> Confirmed:
        return self.reservations.confirm(move, now)

    def moved(self, move: Move, now: float) -> list[Message]:
        return [Release(self.k.id, now)] if move.confirm else []

    def bumped(self, now: float) -> list[Message]:
        return [Release(self.k.id, now)]
