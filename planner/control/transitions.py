"""The Move decisions a controller makes out of a set of feasible moves."""

from __future__ import annotations

import numpy as np

from planner.control.messages import Move
from planner.navigation.moves import MetamoduleState, Moves, turned


def step_move(moves: Moves, i: int, force: np.ndarray, confirm: bool) -> Move:
    """Move ``i`` of ``moves``: a step (the free end latches, the ends swap)."""
    return Move(
        int(moves.target[i]),
        "step",
        moves.cloud(i),
        float(moves.duration_s[i]),
        moves.state(i),
        force,
        confirm,
    )


def foot_move(state: MetamoduleState, moves: Moves, i: int, fold: bool, confirm: bool) -> Move:
    """Move ``i`` of ``moves`` from ``state`` with the fixed end kept (no latch): the fold or a
    turn before it."""
    after = turned(state, int(moves.target[i]))
    kind = "fold" if fold else "turn"
    return Move(
        int(moves.target[i]),
        kind,
        moves.cloud(i),
        float(moves.duration_s[i]),
        after,
        np.zeros(3),
        confirm,
    )
