"""Readers of checked JSON fields for the project's file formats: each takes a parsed value and
the field's JSON path, and returns it typed or raises a FormatError that names the field (and
the seed, for recipes). Shared by the shape, recipe and room files here and by formats of other
packages (sim's load case)."""

from __future__ import annotations

from typing import Any

from planner.recipes.errors import MAX_COORD
from planner.recipes.solver import Cell

VERSION = 1
"""The one version of every roombots-* file format."""
MAX_NAME = 200
"""Longest name (characters)."""


class FormatError(ValueError):
    """A file that is not a valid shape or recipe; nothing of it was loaded."""

    def __init__(self, field: str, message: str, seed: int | None = None) -> None:
        where = f"{field}: " if field else ""
        which = f"seed {seed}: " if seed is not None else ""
        super().__init__(f"{which}{where}{message}")
        self.field = field
        self.seed = seed
        self.message = message


def is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def read_int(v, field: str, lo: int, hi: int, seed: int | None = None) -> int:
    if not is_int(v):
        raise FormatError(field, f"must be an integer, got {kind_of(v)}", seed)
    if not lo <= v <= hi:
        raise FormatError(field, f"must be between {lo} and {hi}, got {short_repr(v)}", seed)
    return v


def read_text(
    v, field: str, max_len: int = MAX_NAME, seed: int | None = None, lines: bool = False
) -> str:
    """A name: printable text only (no control characters, terminal escapes, right-to-left
    overrides or lone surrogates, which the terminal and UTF-8 files cannot take); ``lines``
    also lets a description have line breaks and tabs."""
    if not isinstance(v, str):
        raise FormatError(field, f"must be a string, got {kind_of(v)}", seed)
    if not 0 < len(v) <= max_len:
        raise FormatError(field, f"must be 1 to {max_len} characters", seed)
    for n, ch in enumerate(v):
        if not ch.isprintable() and not (lines and ch in "\n\t"):
            raise FormatError(
                field, f"must be printable text: character {n} (U+{ord(ch):04X}) is not", seed
            )
    return v


def read_list(v, field: str, lo: int, hi: int, seed: int | None = None) -> list[Any]:
    if not isinstance(v, list):
        raise FormatError(field, f"must be a list, got {kind_of(v)}", seed)
    if not lo <= len(v) <= hi:
        raise FormatError(
            field,
            f"must have {lo}" + (f" to {hi}" if hi != lo else "") + f" entries, got {len(v)}",
            seed,
        )
    return v


def read_object(
    v, field: str, keys: set[str], required: set[str], seed: int | None = None
) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise FormatError(field, f"must be an object, got {kind_of(v)}", seed)
    for k in sorted(required - v.keys()):
        raise FormatError(join_field(field, k), "is missing", seed)
    for k in sorted(v.keys() - keys, key=str):
        raise FormatError(join_field(field, str(k)[:40]), "is not a known field", seed)
    return v


def read_cell(v, field: str, seed: int | None = None) -> Cell:
    read_list(v, field, 3, 3, seed)
    i = read_int(v[0], f"{field}[0]", -MAX_COORD, MAX_COORD, seed)
    j = read_int(v[1], f"{field}[1]", -MAX_COORD, MAX_COORD, seed)
    k = read_int(v[2], f"{field}[2]", 0, MAX_COORD, seed)
    return (i, j, k)


def join_field(field: str, key: str) -> str:
    return f"{field}.{key}" if field else key


def kind_of(v) -> str:
    return {
        bool: "a boolean",
        int: "an integer",
        float: "a number",
        str: "a string",
        list: "a list",
        dict: "an object",
        type(None): "null",
    }.get(type(v), type(v).__name__)


def short_repr(v) -> str:
    s = repr(v)
    return s if len(s) <= 30 else s[:27] + "..."


def read_header(obj, fmt: str, keys: set[str], required: set[str]) -> dict[str, Any]:
    if not isinstance(obj, dict):
        raise FormatError("", f"a {fmt} file is a JSON object, got {kind_of(obj)}")
    if obj.get("format") != fmt:
        raise FormatError("format", f"must be {fmt!r}, got {short_repr(obj.get('format'))}")
    if not is_int(obj.get("version")) or obj["version"] != VERSION:
        raise FormatError(
            "version",
            f"version {short_repr(obj.get('version'))} is not supported "
            f"(this program reads version {VERSION})",
        )
    return read_object(obj, "", keys, required)
