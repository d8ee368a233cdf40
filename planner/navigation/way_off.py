"""A way off a structure: how a metamodule folded into it gets down to the open floor.

Reshaping a piece of furniture takes some metamodules off it (planner.adaptive.reshape). Each
leaves in its turn, when the ones above it have gone, along a way planned here on the structure
as it then stands (nothing else around): first turns with its foot kept (a fold played
backwards), then caterpillar steps, to a pose standing on the floor outside ``clear_of`` (the
boxes of the old and the new piece, grown by a cell). A best-first search over the feasible
moves, preferring poses far from the start; the controller replays it move by move
(planner.control.leaving), so every transition of the way is checked here as it will be there.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Sequence

import numpy as np

from planner.navigation.moves import MetamoduleState, Moves, generate_moves, turned
from planner.navigation.occupancy import OccupancyGrid

Cell = tuple[int, int, int]
Box = tuple[tuple[int, int], tuple[int, int]]
"""((i0, j0), (i1, j1)) inclusive floor box."""

MAX_NODES = 4000
"""States expanded before the search gives up."""
MAX_TURNS = 2
"""Turns (foot kept) before the first step."""


def next_state(
    state: MetamoduleState, grid: OccupancyGrid, nxt: MetamoduleState
) -> tuple[Moves, int] | None:
    """The move from ``state`` to ``nxt``: generate_moves' answer for it (with require_landing
    as that kind of move needs) and its index there; None when it is not free in ``grid``."""
    turn = turn_to(state, nxt)
    moves = generate_moves(state, grid, targets=np.array([nxt.config]), require_landing=not turn)
    for i in range(len(moves)):
        if (turned(state, int(moves.target[i])) if turn else moves.state(i)) == nxt:
            return moves, i
    return None


def turn_to(state: MetamoduleState, nxt: MetamoduleState) -> bool:
    """Whether going from ``state`` to ``nxt`` keeps the fixed end (a turn), not a step."""
    return (state.fixed_end, state.rot, state.cell) == (nxt.fixed_end, nxt.rot, nxt.cell)


def _on_open_floor(s: MetamoduleState, clear_of: Sequence[Box]) -> bool:
    if s.cell[2] != 0 or tuple(s.fixed_face().tolist()) != (0, 0, -1):
        return False
    i, j = s.cell[0], s.cell[1]
    return not any(
        lo[0] - 1 <= i <= hi[0] + 1 and lo[1] - 1 <= j <= hi[1] + 1 for lo, hi in clear_of
    )


def way_off(
    start: MetamoduleState,
    grid: OccupancyGrid,
    clear_of: Sequence[Box],
) -> tuple[MetamoduleState, ...] | None:
    """States from ``start`` (folded into the structure in ``grid``, its own cells not in it)
    to a pose on the floor outside every box of ``clear_of``, each one move from the last;
    None when none is found within MAX_NODES. Whatever else must be kept clear (where the
    metamodules that left before wait) is an obstacle in ``grid``."""
    origin = np.asarray(start.cell)
    tie = itertools.count()
    parent: dict[MetamoduleState, MetamoduleState | None] = {start: None}
    turns = {start: 0}
    heap: list[tuple[float, int, MetamoduleState]] = [(0.0, next(tie), start)]
    nodes = 0
    while heap and nodes < MAX_NODES:
        _, _, s = heapq.heappop(heap)
        nodes += 1
        if s is not start and _on_open_floor(s, clear_of):
            path = [s]
            while (p := parent[path[-1]]) is not None:
                path.append(p)
            return tuple(path[::-1])
        for after, turn in _neighbours(s, grid, turns[s] < MAX_TURNS and turns[s] >= 0):
            if after in parent:
                continue
            parent[after] = s
            turns[after] = turns[s] + 1 if turn else -1
            # far from the start and low first: down and away
            away = float(np.abs(np.asarray(after.cell) - origin)[:2].sum())
            heapq.heappush(
                heap, (2.0 * after.cell[2] - away + len_of(parent, after), next(tie), after)
            )
    return None


def len_of(parent: dict[MetamoduleState, MetamoduleState | None], s: MetamoduleState) -> float:
    """Moves from the start to ``s`` (a cost that keeps the way short)."""
    n = 0
    while (p := parent[s]) is not None:
        n, s = n + 1, p
    return 0.5 * n


def _neighbours(s: MetamoduleState, grid: OccupancyGrid, may_turn: bool):
    """(state after, is a turn) of every free move from ``s``: steps, and turns while
    ``may_turn``."""
    steps = generate_moves(s, grid)
    for i in range(len(steps)):
        yield steps.state(i), False
    if may_turn:
        free = generate_moves(s, grid, require_landing=False)
        landing = set(steps.target.tolist())
        for t in free.target.tolist():
            if t not in landing and t != s.config:
                yield turned(s, int(t)), True


__all__ = ["MAX_NODES", "next_state", "turn_to", "way_off"]
