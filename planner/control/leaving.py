"""A reshape's leaver: it waits for its turn, then replays its planned way off the structure
move by move (planner.navigation.way_off), and says when it has left (docs/adaptive.md). When
the way stays blocked (a metamodule that stopped for good stands on it), it plans a new way on
what it knows."""

from __future__ import annotations

import numpy as np

from planner.control.cells import cell_tuples
from planner.control.knowledge import Knowledge
from planner.control.messages import Leaving, Left, Message, Move, Wait
from planner.control.transitions import foot_move, step_move
from planner.navigation.moves import MetamoduleState
from planner.navigation.way_off import Box, next_state, turn_to, way_off

REPLAN_AFTER = 3
"""Blocked decisions in a row before a leaver plans a new way off."""


class Leave:
    """Follows ``path`` (from the metamodule's start) once ``turn`` others have left."""

    def __init__(
        self,
        knowledge: Knowledge,
        path: tuple[MetamoduleState, ...],
        turn: int,
        clear_of: tuple[Box, ...] = (),
    ) -> None:
        self.k = knowledge
        self.path = path
        self.turn = turn
        self.clear_of = clear_of
        self.blocked = 0
        """Decisions in a row its way was blocked."""
        self.at = 0
        """Index in ``path`` of where it stands."""
        self.started = False

    @property
    def active(self) -> bool:
        """Still on its way off (or waiting to start)."""
        return self.at < len(self.path) - 1

    def decide(self, now: float, out: list[Message], confirm: bool) -> Move | Wait:
        k = self.k
        gone = len(k.hearing.left)
        if gone < self.turn:
            return Wait(
                3 * k.params.retry_s, f"waiting for its turn to leave ({gone} of {self.turn})", True
            )
        if not self.started:
            # from now on its cells are a mover's, not the structure's
            self.started = True
            own = k.state.cells()
            k.view.remove(own, dockable=True)
            out.append(Leaving(k.id, now, cell_tuples(own)))
        found = next_state(k.state, k.view, self.path[self.at + 1])
        if found is None:
            self.blocked += 1
            if self.blocked < REPLAN_AFTER or not self._replan():
                return Wait(k.params.retry_s, "its way off the structure is blocked")
            found = next_state(k.state, k.view, self.path[self.at + 1])
            assert found is not None  # way_off planned it on this view
        self.blocked = 0
        moves, i = found
        if turn_to(k.state, self.path[self.at + 1]):
            return foot_move(k.state, moves, i, fold=False, confirm=confirm)
        return step_move(moves, i, np.zeros(3), confirm)

    def _replan(self) -> bool:
        """A new way off from where it stands, on its view (the structure, its neighbours and
        the metamodules presumed dead); False when there is none."""
        if not self.clear_of:
            return False
        way = way_off(self.k.state, self.k.view, self.clear_of)
        if way is None or len(way) < 2:
            return False
        self.path, self.at, self.blocked = way, 0, 0
        return True

    def moved(self, move: Move, now: float) -> list[Message]:
        """One move of the way done: a Left when it was the last."""
        if self.active and move.after == self.path[self.at + 1]:
            self.at += 1
            if not self.active:
                self.k.hearing.left.add(self.k.id)
                return [Left(self.k.id, now)]
        return []
