"""Laying out a room: the edits of the Room tab as pure functions on a room document.

Each edit returns a new document and leaves its argument alone; the caller checks the new one
(studio.core.rooms.parse_room) and keeps the old one when it is refused, so a refused edit
changes nothing. A piece's design is one of the room file's design forms: ``{"template":
name}``, ``{"library": name}``, ``{"shape": shape file}`` or ``{"recipe": recipe file}``.
"""

from __future__ import annotations

import copy
from typing import Any

from studio.core import service

YAWS = (0, 90, 180, 270)
"""The yaws a piece may take (degrees counter-clockwise about +z)."""
CURRENT: str = "current design"
"""The design source that is the Design tab's design."""
TEMPLATE = "template: "
LIBRARY = "library: "

DEFAULT_ROOM: dict[str, Any] = {
    "format": "roombots-room",
    "version": 1,
    "name": "room",
    "type": "SRZ",
    "floor": {"min": [0, 0], "max": [24, 20]},
    "walls": [],
    "obstacles": [],
    "storage": {"min": [0, 0], "max": [24, 6]},
    "pieces": [],
}
"""An empty room for when no example room is there: a 24 x 20 cell floor (2.6 x 2.2 m) with
its first six rows the storage area."""


def pieces(doc: dict[str, Any]) -> list[dict[str, Any]]:
    """The room's pieces (the document's own list)."""
    return list(doc.get("pieces") or [])


def piece_names(doc: dict[str, Any]) -> list[str]:
    return [str(p.get("name")) for p in pieces(doc)]


def find_piece(doc: dict[str, Any], name: str) -> int:
    """The index of piece ``name``; BadInput when the room has none of that name."""
    names = piece_names(doc)
    if name not in names:
        raise service.BadInput(f"the room has no piece named {name!r}")
    return names.index(name)


def fresh_name(doc: dict[str, Any], base: str) -> str:
    """``base``, or ``base 2``, ``base 3``, ... : a piece name the room does not use yet."""
    names = set(piece_names(doc))
    base = base.strip() or "piece"
    if base not in names:
        return base
    n = 2
    while f"{base} {n}" in names:
        n += 1
    return f"{base} {n}"


def design_label(design: dict[str, Any]) -> str:
    """A short name of a design form: the template's or library design's name, else the file's."""
    if "template" in design:
        return str(design["template"])
    if "library" in design:
        return str(design["library"])
    for key in ("shape", "recipe"):
        if isinstance(design.get(key), dict):
            return str(design[key].get("name") or key)
    return "piece"


def _edited(doc: dict[str, Any]) -> dict[str, Any]:
    return copy.deepcopy(doc)


def add_piece(
    doc: dict[str, Any], design: dict[str, Any], at: tuple[int, int], yaw: int = 0
) -> dict[str, Any]:
    """``doc`` with a new piece of ``design``, its footprint's min corner at cell ``at`` (i, j),
    turned by ``yaw``, named after its design."""
    out = _edited(doc)
    name = fresh_name(doc, design_label(design))
    out["pieces"] = [
        *pieces(out),
        {"name": name, "design": copy.deepcopy(design), "at": [int(at[0]), int(at[1])], "yaw": yaw},
    ]
    return out


def move_piece(doc: dict[str, Any], name: str, at: tuple[int, int]) -> dict[str, Any]:
    """``doc`` with piece ``name``'s footprint min corner at ``at`` (its yaw kept)."""
    out = _edited(doc)
    out["pieces"][find_piece(doc, name)]["at"] = [int(at[0]), int(at[1])]
    return out


def rotate_piece(doc: dict[str, Any], name: str, quarter_turns: int = 1) -> dict[str, Any]:
    """``doc`` with piece ``name`` turned ``quarter_turns`` x 90 degrees counter-clockwise, its
    footprint's min corner kept."""
    out = _edited(doc)
    piece = out["pieces"][find_piece(doc, name)]
    piece["yaw"] = (int(piece.get("yaw", 0)) + 90 * quarter_turns) % 360
    return out


def remove_piece(doc: dict[str, Any], name: str) -> dict[str, Any]:
    out = _edited(doc)
    del out["pieces"][find_piece(doc, name)]
    return out


def reshaped(
    doc: dict[str, Any], name: str, design: dict[str, Any] | None, at: list[int] | None = None
) -> dict[str, Any]:
    """``doc`` after piece ``name`` was rebuilt as ``design`` (None: its own) at ``at`` ([i, j,
    yaw]; None: where it was): what a finished reshape or move job leaves in the room."""
    out = _edited(doc)
    piece = out["pieces"][find_piece(doc, name)]
    if design is not None:
        piece["design"] = copy.deepcopy(design)
    if at is not None:
        piece["at"] = [int(at[0]), int(at[1])]
        piece["yaw"] = int(at[2])
    return out


def without_pieces(doc: dict[str, Any]) -> dict[str, Any]:
    out = _edited(doc)
    out["pieces"] = []
    return out


def design_choices(templates: list[str], library_names: list[str]) -> list[str]:
    """The design sources of the Room tab's dropdowns: the current design, the templates, the
    library's designs."""
    return [CURRENT, *(TEMPLATE + t for t in templates), *(LIBRARY + n for n in library_names)]


def chosen_design(label: str, current: dict[str, Any] | None = None) -> dict[str, Any]:
    """The design form of a dropdown label (``design_choices``); ``current`` is the form of the
    current design (BadInput when the label asks for it and there is none)."""
    if label == CURRENT:
        if current is None:
            raise service.BadInput("the current design is empty or has no valid recipe yet")
        return current
    if label.startswith(TEMPLATE):
        return {"template": label[len(TEMPLATE) :]}
    if label.startswith(LIBRARY):
        return {"library": label[len(LIBRARY) :]}
    raise service.BadInput(f"unknown design source {label!r}")
