"""A reshape's leaver: it waits for its turn, then replays its planned way off the structure
move by move (planner.navigation.way_off), and says when it has left (docs/adaptive.md)."""

from __future__ import annotations

import numpy as np

from planner.control.cells import cell_tuples
from planner.control.knowledge import Knowledge
from planner.control.messages import Leaving, Left, Message, Move, Wait
from planner.control.transitions import foot_move, step_move
from planner.navigation.moves import MetamoduleState, generate_moves
from planner.navigation.way_off import next_state, turn_to


class Leave:
    """Follows ``path`` (from the metamodule's start) once ``turn`` others have left."""

    def __init__(self, knowledge: Knowledge, path: tuple[MetamoduleState, ...], turn: int) -> None:
        self.k = knowledge
        self.path = path
        self.turn = turn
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
        nxt = self.path[self.at + 1]
        i = next_state(k.state, k.view, nxt)
        if i is None:
            return Wait(k.params.retry_s, "its way off the structure is blocked")
        turn = turn_to(k.state, nxt)
        moves = generate_moves(
            k.state, k.view, targets=np.array([nxt.config]), require_landing=not turn
        )
        if turn:
            return foot_move(k.state, moves, i, fold=False, confirm=confirm)
        return step_move(moves, i, np.zeros(3), confirm)

    def moved(self, move: Move, now: float) -> list[Message]:
        """One move of the way done: a Left when it was the last."""
        if self.active and move.after == self.path[self.at + 1]:
            self.at += 1
            if not self.active:
                self.k.hearing.left.add(self.k.id)
                return [Left(self.k.id, now)]
        return []
