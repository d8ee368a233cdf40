"""Rooms in the design library: a room file (planner.io.room_format) per row of its ``rooms`` table,
and the adapter that turns a room document into the planner's ``Room``.

A room is stored as the JSON document the user gave (``{"format": "roombots-room", ...}``),
after it was checked: its pieces' designs may name library designs (``{"library": name}``),
which stay references in the stored room and are resolved each time it is read (a design saved
again changes the rooms that use it). A job gets the room with every reference replaced by the
design itself (``inline_designs``), so what it built is in its parameters. Same file, same
connection rules as the designs (studio.core.library: a fresh connection per call, every write
in its own ``BEGIN IMMEDIATE`` transaction).
"""

from __future__ import annotations

import copy
import json
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from studio.core import service
from studio.core.library import Design, Library, LibraryError, NotFound, check_name, dump_json

ROOM_FORMAT = "planner.io.room_format"
"""Where the room file format lives (room_from_json, room_to_json)."""
ROOM_MODULE = "planner.adaptive.room"
"""Where the room model lives (Room, RoomError, check_room)."""
EXAMPLE_DIR = service.ROOT / "web_assets" / "rooms"
"""The example rooms shipped with the project (living_room.json, two_stools.json)."""


class RoomRefused(service.BadInput):
    """A room (or an edit of it) refused: the message names the field, the piece, the cells."""

    def __init__(
        self,
        message: str,
        field: str | None = None,
        piece: str | None = None,
        cells: Sequence[Sequence[int]] = (),
    ) -> None:
        super().__init__(message)
        self.field = field
        """The room file's field at fault ("pieces[1].at", "walls[0]"), when known."""
        self.piece = piece
        """The name of the piece at fault, when one is."""
        self.cells = [[int(v) for v in c] for c in cells]
        """The cells at fault (overlaps, cells outside the floor), world cells [i, j, k]."""


@dataclass(frozen=True)
class StoredRoom:
    """A row of the rooms table."""

    id: int
    name: str
    room: dict[str, Any]
    """The room document as saved (its "name" is the row's name)."""
    created: float = 0.0
    updated: float = 0.0

    def as_json(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "name": self.name,
            "room": self.room,
            "created": self.created,
            "updated": self.updated,
        }

    def summary(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "name": self.name,
            "type": self.room.get("type"),
            "pieces": len(self.room.get("pieces") or []),
            "updated": self.updated,
        }


_COLS = "id, name, room, created, updated"


def _row(row: tuple) -> StoredRoom:
    return StoredRoom(
        id=int(row[0]), name=row[1], room=json.loads(row[2]), created=row[3], updated=row[4]
    )


def _named(doc: Any, name: str) -> str:
    """The room document as JSON text with its "name" set to ``name``."""
    if not isinstance(doc, dict):
        raise LibraryError("room must be a JSON object (a roombots-room document)")
    return dump_json({**doc, "name": name}, "room")


class RoomStore:
    """CRUD on the rooms of ``library``'s SQLite file. Rooms are checked by the caller
    (``parse_room``) before they are saved: the store only needs them to be JSON objects."""

    def __init__(self, library: Library) -> None:
        self.library = library

    def save(
        self, doc: dict[str, Any], name: str | None = None, overwrite: bool = False
    ) -> StoredRoom:
        """Store ``doc`` as ``name`` (default its "name"); ``overwrite`` replaces a room of that
        name, otherwise a duplicate name is refused."""
        name = check_name(doc.get("name") if name is None else name, "room")
        text = _named(doc, name)
        now = time.time()
        with self.library.writing() as con:
            old = con.execute("SELECT id FROM rooms WHERE name = ?", (name,)).fetchone()
            if old is not None and not overwrite:
                raise LibraryError(f"a room named {name!r} already exists")
            if old is None:
                cur = con.execute(
                    "INSERT INTO rooms (name, room, created, updated) VALUES (?, ?, ?, ?)",
                    (name, text, now, now),
                )
                room_id = int(cur.lastrowid or 0)
            else:
                room_id = int(old[0])
                con.execute("UPDATE rooms SET room=?, updated=? WHERE id=?", (text, now, room_id))
            row = con.execute(f"SELECT {_COLS} FROM rooms WHERE id = ?", (room_id,)).fetchone()
        return _row(row)

    def get(self, room_id: int) -> StoredRoom:
        with self.library.reading() as con:
            row = con.execute(f"SELECT {_COLS} FROM rooms WHERE id = ?", (int(room_id),)).fetchone()
        if row is None:
            raise NotFound(f"no room with id {room_id}")
        return _row(row)

    def find(self, name: str) -> StoredRoom | None:
        with self.library.reading() as con:
            row = con.execute(
                f"SELECT {_COLS} FROM rooms WHERE name = ?", (name.strip(),)
            ).fetchone()
        return None if row is None else _row(row)

    def list(self) -> list[StoredRoom]:
        with self.library.reading() as con:
            rows = con.execute(f"SELECT {_COLS} FROM rooms ORDER BY name").fetchall()
        return [_row(r) for r in rows]

    def update(
        self, room_id: int, name: str | None = None, doc: dict[str, Any] | None = None
    ) -> StoredRoom:
        """A new name and/or a new document for a room, in one transaction."""
        with self.library.writing() as con:
            row = con.execute("SELECT name, room FROM rooms WHERE id=?", (int(room_id),)).fetchone()
            if row is None:
                raise NotFound(f"no room with id {room_id}")
            new_name = row[0] if name is None else check_name(name, "room")
            clash = con.execute(
                "SELECT id FROM rooms WHERE name=? AND id<>?", (new_name, int(room_id))
            ).fetchone()
            if clash is not None:
                raise LibraryError(f"a room named {new_name!r} already exists")
            text = _named(json.loads(row[1]) if doc is None else doc, new_name)
            con.execute(
                "UPDATE rooms SET name=?, room=?, updated=? WHERE id=?",
                (new_name, text, time.time(), int(room_id)),
            )
            row = con.execute(f"SELECT {_COLS} FROM rooms WHERE id = ?", (int(room_id),)).fetchone()
        return _row(row)

    def delete(self, room_id: int) -> None:
        with self.library.writing() as con:
            cur = con.execute("DELETE FROM rooms WHERE id=?", (int(room_id),))
            if cur.rowcount == 0:
                raise NotFound(f"no room with id {room_id}")


# --- designs of pieces ------------------------------------------------------------------------
def design_file(design: Design) -> dict[str, Any]:
    """A library design as a file object: its recipe file when it has one (so a room builds what
    the library holds), else its shape file. What room_from_json's ``resolve`` returns."""
    if design.recipe is not None:
        return design.recipe
    return service.shape_to_json(design.name, service.parse_cells(design.cells))


def design_form(design: Design) -> dict[str, Any]:
    """A library design as a room file's inline piece design: ``{"recipe": file}`` or
    ``{"shape": file}``."""
    return {"recipe" if design.recipe is not None else "shape": design_file(design)}


def design_resolver(library: Library | None) -> Callable[[str], dict[str, Any] | None]:
    """``resolve(name)`` for room_from_json: the file object of the library design of that name
    (``design_file``), None when there is none (or no library)."""

    def resolve(name: str) -> dict[str, Any] | None:
        design = library.find(name) if library is not None else None
        return None if design is None else design_file(design)

    return resolve


def inline_design(
    design: Any, library: Library | None, field: str = "design", piece: str | None = None
) -> Any:
    """``design`` itself, or the library design it names (``{"library": name}``, as
    ``design_form``); RoomRefused naming ``field`` and ``piece`` when the library has none."""
    if not (isinstance(design, dict) and "library" in design):
        return copy.deepcopy(design)
    name = str(design["library"])
    found = library.find(name) if library is not None else None
    if found is None:
        which = f"piece {piece!r}: " if piece is not None else ""
        raise RoomRefused(
            f"{which}{field}: no design named {name!r} in the library", field=field, piece=piece
        )
    return design_form(found)


def inline_designs(doc: dict[str, Any], library: Library | None) -> dict[str, Any]:
    """A copy of the room document ``doc`` with every ``{"library": name}`` design replaced by the
    design itself (``design_form``); RoomRefused naming the piece when one is not in the
    library."""
    out = copy.deepcopy(doc)
    for n, piece in enumerate(out.get("pieces") or []):
        if isinstance(piece, dict) and "design" in piece:
            piece["design"] = inline_design(
                piece["design"], library, f"pieces[{n}].design", piece.get("name")
            )
    return out


# --- room documents to planner rooms ----------------------------------------------------------
def refused(exc: Exception) -> RoomRefused:
    """A planner RoomError (or a format error) as RoomRefused, keeping its field, piece, cells."""
    if isinstance(exc, RoomRefused):
        return exc
    cells = getattr(exc, "cells", None) or ()
    return RoomRefused(
        str(exc),
        field=getattr(exc, "field", None),
        piece=getattr(exc, "piece", None),
        cells=[tuple(c) for c in cells],
    )


def parse_room(doc: Any, library: Library | None = None) -> Any:
    """The planner Room of the room document ``doc`` (dict or JSON text), checked
    (planner.adaptive.room.check_room): RoomRefused with the field, piece and cells at fault.
    Library designs are looked up in ``library``."""
    fmt = service.optional_module(ROOM_FORMAT, "room files")
    if isinstance(doc, bytes | str):
        try:
            doc = json.loads(doc)
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise RoomRefused(f"not a JSON file: {exc}") from exc
    if not isinstance(doc, dict):
        raise RoomRefused("a room file is a JSON object (format roombots-room)")
    try:
        return fmt.room_from_json(doc, resolve=design_resolver(library))  # checks it too
    except (ValueError, KeyError, TypeError) as exc:  # RoomError among them
        raise refused(exc) from exc


def room_document(room: Any) -> dict[str, Any]:
    """The room file of a planner Room (planner.io.room_format.room_to_json)."""
    fmt = service.optional_module(ROOM_FORMAT, "room files")
    data = fmt.room_to_json(room)
    return json.loads(data) if isinstance(data, str) else data


def example_rooms() -> list[str]:
    """The names of the example rooms (web_assets/rooms/*.json)."""
    return sorted(p.stem for p in EXAMPLE_DIR.glob("*.json"))


def load_example(name: str) -> dict[str, Any]:
    """Example room ``name`` as a room document; BadInput when there is none."""
    if name not in example_rooms():
        raise service.BadInput(
            f"unknown example room {name!r}; valid: {', '.join(example_rooms())}"
        )
    return json.loads(Path(EXAMPLE_DIR / f"{name}.json").read_text())
