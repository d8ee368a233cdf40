"""Adaptive furniture (issue 16): rooms of several pieces, reshaping and moving pieces."""

from __future__ import annotations

from planner.adaptive.engine import Engine, WorldJob, WorldRun, lattice_engine
from planner.adaptive.pieces import home_pieces, joined, room_plan, translated
from planner.adaptive.reshape import ReshapeError, ReshapePlan, folded_state, plan_reshape
from planner.adaptive.room import (
    MIN_GAP,
    YAWS,
    Cell,
    CellBox,
    PlacedPiece,
    Room,
    RoomError,
    check_room,
    piece_recipes,
    place_cells,
    place_recipe,
    storage_slots,
    storage_starts,
)
from planner.adaptive.room_runs import piece_index, reshape_in_room, run_room
from planner.adaptive.runs import (
    AdaptiveResult,
    closed_by_dead,
    draw_faults,
    failure_report,
    from_scratch,
    run_pieces,
    run_reshape,
    storage_beside,
)

__all__ = [
    "AdaptiveResult",
    "Engine",
    "ReshapeError",
    "ReshapePlan",
    "WorldJob",
    "WorldRun",
    "draw_faults",
    "closed_by_dead",
    "failure_report",
    "folded_state",
    "from_scratch",
    "home_pieces",
    "joined",
    "lattice_engine",
    "piece_index",
    "plan_reshape",
    "reshape_in_room",
    "room_plan",
    "run_pieces",
    "run_reshape",
    "run_room",
    "storage_beside",
    "translated",
    "MIN_GAP",
    "YAWS",
    "Cell",
    "CellBox",
    "PlacedPiece",
    "Room",
    "RoomError",
    "check_room",
    "piece_recipes",
    "place_cells",
    "place_recipe",
    "storage_slots",
    "storage_starts",
]
