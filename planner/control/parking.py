"""A metamodule with no seed left for it walks to its storage slot (docs/adaptive.md): the
open-floor step table (planner.navigation.floor_steps) scores each step by the steps left to
the slot, a step back to a pose visited before costs ControllerParams.revisit_cost."""

from __future__ import annotations

import numpy as np

from planner.control.knowledge import Knowledge
from planner.control.messages import Cell, Move, Wait
from planner.control.transitions import step_move
from planner.navigation.floor_steps import floor_steps
from planner.navigation.moves import generate_moves


def park_step(k: Knowledge, slot: Cell, confirm: bool) -> Move | Wait | None:
    """The next step towards ``slot`` (its fixed end's cell); None once it stands there."""
    s = k.state
    if tuple(int(v) for v in s.cell) == tuple(slot):
        return None
    moves = generate_moves(s, k.view)
    if not len(moves):
        return Wait(k.params.retry_s, "no step towards its storage slot")
    target = np.asarray(slot[:2])
    h = np.full(len(moves), np.inf)
    after = [moves.state(i) for i in range(len(moves))]
    for i, a in enumerate(after):
        if a.cell[2] == 0:
            h[i] = floor_steps(k.type_name, a.fixed_end, a.rot, (target - a.cell[:2])[None])[0]
    if np.isfinite(h).any():
        score = np.where(np.isfinite(h), -h, -1e3)
    else:  # off the floor: down first
        score = -np.array([a.cell[2] for a in after], dtype=float)
    revisit = np.array([k.visits.get((a.fixed_end, a.rot, a.cell), 0) for a in after], dtype=float)
    score = score - k.params.revisit_cost * revisit + 1e-3 * k.rng.random(len(moves))
    return step_move(moves, int(np.argmax(score)), np.zeros(3), confirm)
