"""Adaptive furniture (issue 16): rooms of several pieces, reshaping and moving pieces."""

from __future__ import annotations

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

__all__ = [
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
