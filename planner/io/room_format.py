"""Room files, ``roombots-room`` version 1 (docs/formats.md, "Room"; schema in
planner/io/schemas/room.schema.json).

Like the shape and recipe files: everything is read and checked before a Room is built, sizes
before contents, and a bad file is refused whole, here with a RoomError naming the field (a JSON
path such as "pieces[2].design.recipe.seeds[3].cells"), the piece and the cells to highlight.
The room's geometry is then checked by planner.adaptive.room.check_room.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Callable
from typing import Any

from planner.adaptive.room import (
    YAWS,
    CellBox,
    PlacedPiece,
    Room,
    RoomError,
    check_room,
    place_cells,
    place_recipe,
)
from planner.geometry.metamodule import TYPE_NAMES
from planner.io.fields import MAX_NAME, VERSION, FormatError, read_header
from planner.io.fields import is_int as _is_int
from planner.io.fields import read_int as _int
from planner.io.fields import read_list as _list
from planner.io.fields import read_object as _obj
from planner.io.fields import read_text as _str
from planner.io.fields import short_repr as _short
from planner.io.formats import (
    RECIPE_FORMAT,
    SHAPE_FORMAT,
    load_json_file,
    recipe_from_json,
    shape_from_json,
)
from planner.io.templates import list_templates, load_template
from planner.recipes.errors import MAX_COORD
from planner.recipes.solver import Recipe

ROOM_FORMAT = "roombots-room"
MAX_PIECES = 16
MAX_FLOOR = 200
"""Largest floor side (cells, 22 m)."""
MAX_BOXES = 64
"""Most walls, and most obstacles."""
WALL_MARGIN = 8
"""Walls and obstacles may reach this many cells beyond the floor's edges."""
MAX_HEIGHT = 40
"""Walls and obstacles stay below k = MAX_HEIGHT (4.4 m)."""
MAX_BLOCKED_CELLS = 500_000
"""Cells of all walls and obstacles together."""

ROOM_KEYS = {
    "format",
    "version",
    "name",
    "type",
    "floor",
    "walls",
    "obstacles",
    "storage",
    "pieces",
}
ROOM_REQUIRED = {"format", "version", "name", "type", "floor", "storage", "pieces"}
PIECE_KEYS = {"name", "design", "at", "yaw"}
DESIGN_KINDS = ("template", "library", "shape", "recipe")

Resolve = Callable[[str], dict | None]
"""The studio library: a design's name -> its shape or recipe file object (None, or
LookupError, when there is none)."""


def _room_error(exc: FormatError, prefix: str = "", piece: str | None = None) -> RoomError:
    field = f"{prefix}.{exc.field}" if prefix and exc.field else prefix or exc.field
    return RoomError(field, exc.message, piece)


def _pair(v, field: str) -> tuple[int, int]:
    _list(v, field, 2, 2)
    return (
        _int(v[0], f"{field}[0]", -MAX_COORD, MAX_COORD),
        _int(v[1], f"{field}[1]", -MAX_COORD, MAX_COORD),
    )


def _rect(v, field: str) -> tuple[int, int, int, int]:
    """A half-open floor rectangle {"min": [i0, j0], "max": [i1, j1]}."""
    _obj(v, field, {"min", "max"}, {"min", "max"})
    i0, j0 = _pair(v["min"], f"{field}.min")
    i1, j1 = _pair(v["max"], f"{field}.max")
    for axis, lo, hi in (("i", i0, i1), ("j", j0, j1)):
        if not lo < hi:
            raise FormatError(f"{field}.max", f"must be greater than min in {axis} (max is not in)")
        if hi - lo > MAX_FLOOR:
            raise FormatError(field, f"spans {hi - lo} cells in {axis}, at most {MAX_FLOOR}")
    return (i0, j0, i1, j1)


def _box(v, field: str, floor: tuple[int, int, int, int]) -> CellBox:
    """An inclusive box {"min": [i, j, k], "max": [i, j, k]} near the floor."""
    _obj(v, field, {"min", "max"}, {"min", "max"})
    f0, g0, f1, g1 = floor
    lo_ok = (f0 - WALL_MARGIN, g0 - WALL_MARGIN, 0)
    hi_ok = (f1 - 1 + WALL_MARGIN, g1 - 1 + WALL_MARGIN, MAX_HEIGHT - 1)
    corners = []
    for key in ("min", "max"):
        _list(v[key], f"{field}.{key}", 3, 3)
        corners.append(
            tuple(_int(x, f"{field}.{key}[{a}]", lo_ok[a], hi_ok[a]) for a, x in enumerate(v[key]))
        )
    lo, hi = corners
    for a in range(3):
        if lo[a] > hi[a]:
            raise FormatError(f"{field}.max[{a}]", f"must be at least min[{a}] ({lo[a]})")
    return CellBox(lo=(lo[0], lo[1], lo[2]), hi=(hi[0], hi[1], hi[2]))


def _boxes(obj: dict[str, Any], key: str, floor: tuple[int, int, int, int]) -> tuple[CellBox, ...]:
    raw = _list(obj.get(key, []), key, 0, MAX_BOXES)
    return tuple(_box(v, f"{key}[{n}]", floor) for n, v in enumerate(raw))


def _design_cells(
    design: dict[str, Any], field: str, resolve: Resolve | None
) -> tuple[str, list | Recipe]:
    """(source, shape cells or recipe) of a piece's design object."""
    kind = next(iter(design))
    value = design[kind]
    where = f"{field}.{kind}"
    if kind == "template":
        name = _str(value, where)
        if name not in list_templates():
            raise FormatError(
                where, f"no template {name!r}; templates: {', '.join(list_templates())}"
            )
        return f"template:{name}", load_template(name).cells
    if kind == "library":
        name = _str(value, where)
        if resolve is None:
            raise FormatError(where, "library designs need the studio library")
        try:
            found = resolve(name)
        except LookupError:
            found = None
        if found is None:
            raise FormatError(where, f"the studio library has no design {name!r}")
        try:
            return f"library:{name}", _file_design(found)
        except FormatError as exc:
            raise FormatError(where, f"library design {name!r}: {exc}") from None
    try:
        if kind == "shape":
            return "inline shape", shape_from_json(value).cells
        return "inline recipe", recipe_from_json(value)
    except FormatError as exc:
        raise FormatError(f"{where}.{exc.field}" if exc.field else where, exc.message) from None


def _file_design(obj) -> list | Recipe:
    fmt = obj.get("format") if isinstance(obj, dict) else None
    if fmt == SHAPE_FORMAT:
        return shape_from_json(obj).cells
    if fmt == RECIPE_FORMAT:
        return recipe_from_json(obj)
    raise FormatError("format", f"must be {SHAPE_FORMAT!r} or {RECIPE_FORMAT!r}")


def _piece(v, n: int, type_name: str, resolve: Resolve | None) -> PlacedPiece:
    field = f"pieces[{n}]"
    # the name, where there is a good one, is named by every error about the piece
    name = v.get("name") if isinstance(v, dict) else None
    name = name if isinstance(name, str) and 0 < len(name) <= MAX_NAME else None
    try:
        _obj(v, field, PIECE_KEYS, {"name", "design", "at"})
        name = _str(v["name"], f"{field}.name")
        design = _obj(v["design"], f"{field}.design", set(DESIGN_KINDS), set())
        if len(design) != 1:
            raise FormatError(
                f"{field}.design", f"must have exactly one of {', '.join(DESIGN_KINDS)}"
            )
        at = _pair(v["at"], f"{field}.at")
        yaw = v.get("yaw", 0)
        if not _is_int(yaw) or yaw not in YAWS:
            raise FormatError(
                f"{field}.yaw",
                f"must be 0, 90, 180 or 270 (degrees counter-clockwise about +z), got {_short(yaw)}",
            )
        source, found = _design_cells(design, f"{field}.design", resolve)
    except FormatError as exc:
        raise _room_error(exc, piece=name) from None
    if isinstance(found, Recipe):
        if found.type_name != type_name:
            raise RoomError(
                f"{field}.design",
                f"the recipe is for {found.type_name}, the room is built of {type_name}",
                name,
            )
        placed = place_recipe(found, at, yaw)
        return PlacedPiece(
            name, source, copy.deepcopy(design), at, yaw, tuple(placed.cells), placed
        )
    return PlacedPiece(name, source, copy.deepcopy(design), at, yaw, place_cells(found, at, yaw))


def room_from_json(obj, resolve: Resolve | None = None) -> Room:
    """The Room of a room file object, checked (check_room); RoomError otherwise.

    ``resolve(name)`` gives the shape or recipe file object of a library design (the studio
    library); without it, pieces with ``{"library": name}`` designs are refused."""
    try:
        obj = read_header(obj, ROOM_FORMAT, ROOM_KEYS, ROOM_REQUIRED)
        name = _str(obj["name"], "name")
        type_name = obj["type"]
        if type_name not in TYPE_NAMES:
            raise FormatError(
                "type", f"must be one of {', '.join(TYPE_NAMES)}, got {_short(type_name)}"
            )
        floor = _rect(obj["floor"], "floor")
        walls = _boxes(obj, "walls", floor)
        obstacles = _boxes(obj, "obstacles", floor)
        storage = _rect(obj["storage"], "storage")
        raw = _list(obj["pieces"], "pieces", 0, MAX_PIECES)
    except FormatError as exc:
        raise _room_error(exc) from None
    volume = sum(b.volume() for b in (*walls, *obstacles))
    if volume > MAX_BLOCKED_CELLS:
        raise RoomError(
            "walls", f"walls and obstacles fill {volume} cells, at most {MAX_BLOCKED_CELLS}"
        )
    pieces = tuple(_piece(v, n, type_name, resolve) for n, v in enumerate(raw))
    room = Room(name, type_name, floor, walls, obstacles, storage, pieces)
    check_room(room)
    return room


def _rect_json(r: tuple[int, int, int, int]) -> dict[str, list[int]]:
    return {"min": [r[0], r[1]], "max": [r[2], r[3]]}


def room_to_json(room: Room) -> dict[str, Any]:
    """The room file object of ``room`` (room_from_json gives an equal Room back)."""
    return {
        "format": ROOM_FORMAT,
        "version": VERSION,
        "name": room.name,
        "type": room.type_name,
        "floor": _rect_json(room.floor),
        "walls": [{"min": list(b.lo), "max": list(b.hi)} for b in room.walls],
        "obstacles": [{"min": list(b.lo), "max": list(b.hi)} for b in room.obstacles],
        "storage": _rect_json(room.storage),
        "pieces": [
            {"name": p.name, "design": copy.deepcopy(p.design), "at": list(p.at), "yaw": p.yaw}
            for p in room.pieces
        ],
    }


def load_room(path, resolve: Resolve | None = None) -> Room:
    """The Room of a room file (room_from_json); RoomError for a file that cannot be read."""
    try:
        obj = load_json_file(path)
    except FormatError as exc:
        raise _room_error(exc) from None
    return room_from_json(obj, resolve)


def dump_room(obj: dict[str, Any]) -> str:
    """File text of a room file object: indented, with short things (a cell, a box, a seed)
    on one line each."""
    return _dump(obj, 0) + "\n"


def _dump(v, depth: int) -> str:
    flat = json.dumps(v)
    nested = isinstance(v, dict) and any(isinstance(x, dict) for x in v.values())
    if len(flat) <= 100 or (isinstance(v, dict) and not nested and len(flat) <= 240):
        return flat
    pad = "  " * (depth + 1)
    if isinstance(v, dict):
        items = [f"{pad}{json.dumps(k)}: {_dump(x, depth + 1)}" for k, x in v.items()]
        return "{\n" + ",\n".join(items) + "\n" + "  " * depth + "}"
    if isinstance(v, list) and any(isinstance(x, dict | list) for x in v):
        items = [pad + _dump(x, depth + 1) for x in v]
        return "[\n" + ",\n".join(items) + "\n" + "  " * depth + "]"
    return flat


def save_room(path, room: Room) -> None:
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(dump_room(room_to_json(room)))


__all__ = [
    "MAX_PIECES",
    "ROOM_FORMAT",
    "dump_room",
    "load_room",
    "room_from_json",
    "room_to_json",
    "save_room",
]
