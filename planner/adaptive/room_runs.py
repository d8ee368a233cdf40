"""Adaptive runs in a room: every piece built at once from storage, and one piece reshaped or
moved while the others stay (docs/adaptive.md). The room gives the floor, the walls and
obstacles, and the storage area the metamodules come from and park in."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from planner.adaptive.engine import Engine, OnTransition, Progress, lattice_engine, stacked
from planner.adaptive.room import (
    Room,
    RoomError,
    check_room,
    piece_recipes,
    place_cells,
    storage_slots,
    storage_starts,
)
from planner.adaptive.runs import AdaptiveResult, run_pieces, run_reshape
from planner.control.force import StrategyName
from planner.control.params import DEFAULT_PARAMS, ControllerParams
from planner.recipes.solver import Cell, Recipe


def run_room(
    room: Room,
    strategy: StrategyName = "reserve",
    seed: int = 0,
    fail: int = 0,
    engine: Engine = lattice_engine,
    params: ControllerParams = DEFAULT_PARAMS,
    progress: Progress | None = None,
    on_transition: OnTransition | None = None,
    recipes: Sequence[Recipe] | None = None,
) -> AdaptiveResult:
    """Assemble every piece of ``room`` at once from its storage area (``recipes``: the
    pieces' recipes, else piece_recipes(room))."""
    if not room.pieces:
        raise RoomError("pieces", "the room has no piece to assemble")
    recipes = piece_recipes(room) if recipes is None else tuple(recipes)
    need = sum(len(r.seeds) for r in recipes) + fail
    pool = storage_starts(room, need)
    obstacles = room.blocked_cells()
    return run_pieces(
        recipes,
        [p.name for p in room.pieces],
        pool,
        strategy,
        seed,
        fail,
        params,
        engine,
        obstacles if len(obstacles) else None,
        room.floor,
        progress,
        on_transition,
    )


def piece_index(room: Room, name: str) -> int:
    """The index of the piece called ``name``; RoomError naming the pieces there are."""
    for n, p in enumerate(room.pieces):
        if p.name == name:
            return n
    names = ", ".join(p.name for p in room.pieces) or "none"
    raise RoomError("piece", f"no piece {name!r} in the room; pieces: {names}")


def reshape_in_room(
    room: Room,
    piece: str,
    new_cells: Sequence[Cell] | None = None,
    at: tuple[int, int] | None = None,
    yaw: int = 0,
    strategy: StrategyName = "reserve",
    seed: int = 0,
    fail: int = 0,
    engine: Engine = lattice_engine,
    params: ControllerParams = DEFAULT_PARAMS,
    baseline: bool = True,
    progress: Progress | None = None,
    on_transition: OnTransition | None = None,
) -> AdaptiveResult:
    """Reshape the built piece ``piece`` into ``new_cells`` (a design's cells, placed at
    ``at`` (i, j) and ``yaw``, else at the piece's place), or move it there (``new_cells``
    None: its own shape), while the other pieces stay (obstacles, as the walls are). Storage
    lends the missing metamodules and takes the extra ones."""
    n = piece_index(room, piece)
    recipes = piece_recipes(room)
    old = recipes[n]
    here = room.pieces[n]
    cells = here.cells if new_cells is None else new_cells
    place = here.at if at is None else at
    placed = place_cells(cells, place, yaw)
    others = [room.pieces[k].cells for k in range(len(room.pieces)) if k != n]
    obstacles = stacked([room.blocked_cells()] + [np.array(c) for c in others])
    moved = dataclasses.replace(
        room,
        pieces=tuple(
            dataclasses.replace(p, cells=placed, at=place, yaw=yaw) if k == n else p
            for k, p in enumerate(room.pieces)
        ),
    )
    check_room(moved)  # the new piece must fit the room as a placed one does
    slots = storage_slots(room)
    pool = storage_starts(room, len(slots))
    return run_reshape(
        old,
        list(placed),
        pool,
        strategy,
        seed,
        fail,
        params,
        engine,
        baseline,
        obstacles,
        room.floor,
        progress,
        on_transition,
    )


__all__ = ["piece_index", "reshape_in_room", "run_room"]
