"""Stepping out of cells another metamodule needs: a seed taker's fold (every strategy) and,
ours, the active seed's fold-in cloud and a MakeWay's way in (docs/assembly.md)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from planner.control.cells import as_cell, cell_tuples
from planner.control.hearing import Hearing
from planner.control.knowledge import Knowledge
from planner.control.messages import Cell, Move, Wait
from planner.control.transitions import step_move
from planner.navigation.moves import Moves, generate_moves

if TYPE_CHECKING:
    from planner.control.strategy import Strategy


def evacuate(
    k: Knowledge, clear: set[Cell], target: int, look_ahead: bool, confirm: bool
) -> Move | Wait:
    """Step out of ``clear``: fewest body cells left inside, then farthest from seed
    ``target``. ``look_ahead`` (ours): when no step gets all of it out, the step from which the
    next step leaves fewest cells inside, not back where it came from (one step at a time can
    swing between two poses, each leaving one cell inside; docs/assembly.md, "Our strategy:
    reserve"). ``confirm``: the move waits for the reservation round."""
    moves = generate_moves(k.state, k.view)
    if len(moves) == 0:
        return Wait(k.params.retry_s, "in the way of a fold, with no step out")
    inside = np.array([len(set(cell_tuples(c)) & clear) for c in moves.cells])
    away = np.linalg.norm(moves.landing_cell - np.asarray(k.seeds.seed(target).foot), axis=1)
    score = away - 10.0 * inside + 1e-3 * k.rng.random(len(moves))
    if inside.min() > 0 and look_ahead:
        score = score - 100.0 * inside_after(k, moves, clear, inside)
        if k.previous_cell is not None:
            score = score - 5.0 * (moves.landing_cell == k.previous_cell).all(axis=1)
    pick = int(np.argmax(score))
    return step_move(moves, pick, np.zeros(3), confirm)


def inside_after(k: Knowledge, moves: Moves, clear: set[Cell], inside: np.ndarray) -> np.ndarray:
    """For each of ``moves`` (``inside``: its body cells in ``clear``), the fewest body cells
    in ``clear`` after one more step (``inside`` where it has none)."""
    best = inside.astype(float)
    for i in range(len(moves)):
        after = generate_moves(moves.state(i), k.view)
        best[i] = min((len(set(cell_tuples(c)) & clear) for c in after.cells), default=best[i])
    return best


def out_of_the_way(k: Knowledge, h: Hearing, rules: Strategy, now: float) -> Move | Wait | None:
    """With no seed left for it, a spare still steps out of a taker's fold and a way in
    asked for: standing idle there it closed the last seed for good."""
    own = k.own_cells()
    clear = h.clear_cells(as_cell(int(v) for v in k.state.cell)) | rules.asked_to_clear(None, now)
    if not own & clear:
        return None
    asked = [*h.clear.items(), *((m.seed, m.cells) for m in h.make_way.values())]
    away = next((order for order, cells in asked if own & cells), 0)
    return evacuate(k, clear, away, rules.looks_ahead_evacuating, rules.confirms)
