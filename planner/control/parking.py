"""A metamodule with no seed left for it walks to its storage slot (docs/adaptive.md): the
open-floor step table (planner.navigation.floor_steps) scores each step by the steps left to
the slot, a step back to a pose visited before costs ControllerParams.revisit_cost. On its
slot it stands up (a turn, foot kept, into a pose whose cells are all over the slot) where
that turn is free: slots are START_SPACING (3) cells apart, and a metamodule lying on the floor
reaches 3 cells from its fixed end, across the next slot, where the next parker then swings
short of its slot for good."""

from __future__ import annotations

import numpy as np

from planner.control.knowledge import Knowledge
from planner.control.messages import Cell, Move, Wait
from planner.control.transitions import foot_move, step_move
from planner.navigation.floor_steps import floor_steps
from planner.navigation.moves import MetamoduleState, generate_moves, turned


def park_step(k: Knowledge, slot: Cell, confirm: bool, stand: bool = True) -> Move | Wait | None:
    """The next step towards ``slot`` (its fixed end's cell), or with ``stand`` the turn that
    stands it up there; None once it stands there (up, or as it is where no turn up is free;
    a leaver only waiting there for its seed stays as it arrives: ``stand`` False)."""
    s = k.state
    if tuple(int(v) for v in s.cell) == tuple(slot):
        return None if not stand or _over_slot(s) else _stand_up(k, s, confirm)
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


def _over_slot(s: MetamoduleState) -> bool:
    return bool((s.cells()[:, :2] == np.asarray(s.cell[:2])).all())


def _stand_up(k: Knowledge, s: MetamoduleState, confirm: bool) -> Move | None:
    """The free turn (foot kept) from ``s`` into a pose over its fixed end's cell, if any."""
    moves = generate_moves(s, k.view, require_landing=False)
    for i in range(len(moves)):
        t = int(moves.target[i])
        if t != s.config and _over_slot(turned(s, t)):
            return foot_move(s, moves, i, False, confirm)
    return None
