"""The paper's force-field controller (paper §IV; docs/assembly.md, "What the controller does"):
greedy, slope, step and slope-as-printed. A status is kept for one step; each metamodule
follows the force of eq. 1, greedy pausing for a close neighbour with a lower id; nothing is
reserved, asked for or handed over."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from planner.control.force import PAUSE_CELLS, StrategyName
from planner.control.knowledge import Knowledge
from planner.control.messages import Cell, Confirmed, Message, Move, Status, Wait
from planner.control.strategy import NoPlan, Strategy
from planner.navigation.moves import landing_cells

if TYPE_CHECKING:
    from planner.control.candidates import Candidates
    from planner.control.ours.standoff import StandOff

NEAR_SEED_CELLS = 5
"""No neighbour this close to the seed (Chebyshev, cells) when the exact plan fails: the
structure alone is in the way, and the configuration is a dead end."""


class PaperStrategy(Strategy):
    """One of the paper's strategies (its name picks the alpha of eq. 2; greedy pauses)."""

    confirms = False
    looks_ahead_evacuating = False
    backs_off = False

    def __init__(self, name: StrategyName, knowledge: Knowledge) -> None:
        self.name = name
        self.alpha = name
        self.k = knowledge
        self.paused_on: dict[int, float] = {}
        """Greedy: the status message (its time) of each neighbour we last paused for."""

    def memory_start(self, now: float, last_decide: float) -> float:
        return last_decide  # one-step memory: only what was heard since the previous decision

    def greets(self, unheard_s: float, moved_unheard_s: float) -> bool:
        return False  # the paper's strategies only listen

    def status_key(self) -> float:
        return self.k.seed_distance(self.k.hearing.active_seed())

    def reserved_cells(self, now: float) -> list[Cell]:
        return []

    def first_look(self) -> Wait | None:
        return None

    def asked_to_clear(self, target: int | None, now: float) -> set[Cell]:
        return set()

    def may_take(self, target: int, targets: tuple) -> bool:
        return True

    def pause(self, neighbours: list[Status]) -> Wait | None:
        """Greedy: pause for a close higher-priority (lower id) neighbour; its next status
        message releases us."""
        if self.name != "greedy":
            return None
        k = self.k
        foot = np.asarray(k.state.cell)
        for n in neighbours:
            close = np.linalg.norm(np.subtract(n.foot, foot)) <= PAUSE_CELLS
            fresh = self.paused_on.get(n.sender, -1.0) < n.time
            if close and fresh and not n.done and n.sender < k.id:
                self.paused_on[n.sender] = n.time
                return Wait(k.params.retry_s, f"paused by metamodule {n.sender} (higher priority)")
        return None

    def stand_off(self, target: int, neighbours: list[Status], now: float) -> StandOff | None:
        return None

    def score_off_map(self, c: Candidates, target: int, now: float) -> np.ndarray:
        """The force plus one step of look-ahead (end poses only): a step that leads nowhere
        along the force loses to one that opens a second good step, which keeps metamodules
        such as PAR from swinging between two cells."""
        score = c.score
        for i in range(len(c.moves)):
            nxt = landing_cells(c.after[i], self.k.view)
            if len(nxt):
                score[i] += 0.5 * max(0.0, float(((nxt - c.landing[i]) @ c.direction).max()))
        return score

    def no_local_plan(
        self,
        target: int,
        steps: dict,
        poses: dict,
        chain_here: tuple,
        now: float,
        out: list[Message],
    ) -> NoPlan:
        """A dead end when no neighbour's cells (or reservations) are near the seed."""
        k = self.k
        foot = np.asarray(k.seeds.seed(target).foot)
        near = np.abs(k.blocking - foot).max(axis=1) <= NEAR_SEED_CELLS
        return NoPlan(None, not near.any())

    def when_stuck(
        self, target: int, steps: dict, here_d: int, poses: dict, now: float, out: list[Message]
    ) -> Wait | None:
        return None

    def unjams(self, now: float) -> bool:
        return False

    def announce(self, decision: Move | Wait, now: float) -> list[Message]:
        return []

    def confirm(self, move: Move, now: float) -> Confirmed:
        return Confirmed(True, [])  # its moves never ask (Move.confirm is False)

    def moved(self, move: Move, now: float) -> list[Message]:
        return []

    def bumped(self, now: float) -> list[Message]:
        return []
