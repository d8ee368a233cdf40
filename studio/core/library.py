"""The design library: designs with their recipe, best gaits and preferred floor places, in SQLite.

The same file holds the rooms (studio.core.rooms): its ``rooms`` table is created here, with
the designs', so one ``Library`` opens both.

One file (default in the user data directory, ``platformdirs``), WAL journal, every write in
its own ``BEGIN IMMEDIATE`` transaction on a fresh connection, so threads and processes can
write at once without corrupting it. Payloads (shape, recipe, gaits, places) are stored as JSON
text exactly as given; the library does not interpret them beyond checking they are strict
JSON (studio.core.strict_json) and that names are printable text.
"""

from __future__ import annotations

import contextlib
import json
import sqlite3
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import platformdirs

from planner.recipes.errors import MAX_COORD
from studio.core import strict_json

SCHEMA_VERSION = 2
"""2: the ``rooms`` table (a version-1 file gains it, empty, when it is opened)."""

_SCHEMA = """
CREATE TABLE IF NOT EXISTS designs (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    name TEXT NOT NULL UNIQUE,
    cells TEXT NOT NULL,
    recipe TEXT,
    gaits TEXT NOT NULL DEFAULT '[]',
    places TEXT NOT NULL DEFAULT '[]',
    created REAL NOT NULL,
    updated REAL NOT NULL
);
CREATE TABLE IF NOT EXISTS rooms (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    name TEXT NOT NULL UNIQUE,
    room TEXT NOT NULL,
    created REAL NOT NULL,
    updated REAL NOT NULL
);
"""

MAX_NAME = 120


class LibraryError(ValueError):
    """A bad request to the library (unknown id, duplicate or empty name, bad payload)."""


class NotFound(LibraryError):
    """No design with that id."""


def default_db_path() -> Path:
    """``<user data dir>/roombots-studio/designs.sqlite3``."""
    return Path(platformdirs.user_data_dir("roombots-studio", appauthor=False)) / "designs.sqlite3"


@dataclass(frozen=True)
class Design:
    id: int
    name: str
    cells: list[list[int]]
    recipe: dict[str, Any] | None
    gaits: list[Any] = field(default_factory=list)
    places: list[Any] = field(default_factory=list)
    created: float = 0.0
    updated: float = 0.0

    def as_json(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "name": self.name,
            "cells": self.cells,
            "recipe": self.recipe,
            "gaits": self.gaits,
            "places": self.places,
            "created": self.created,
            "updated": self.updated,
        }

    def summary(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "name": self.name,
            "cells": len(self.cells),
            "has_recipe": self.recipe is not None,
            "gaits": len(self.gaits),
            "places": len(self.places),
            "updated": self.updated,
        }


def check_name(name: Any, what: str = "design") -> str:
    """``name`` stripped, else LibraryError: ``what`` (design, room) names need 1..MAX_NAME
    characters."""
    if not isinstance(name, str) or not name.strip():
        raise LibraryError(f"{what} name must be a non-empty string")
    name = name.strip()
    if len(name) > MAX_NAME:
        raise LibraryError(f"{what} name is longer than {MAX_NAME} characters")
    try:
        return strict_json.printable(name, f"{what} name")
    except strict_json.StrictJSONError as exc:
        raise LibraryError(str(exc)) from None


def _check_cells(cells: Any) -> list[list[int]]:
    if not isinstance(cells, list | tuple):
        raise LibraryError("cells must be a list of [i, j, k] integer triples")
    out = []
    for n, c in enumerate(cells):
        if (
            not isinstance(c, list | tuple)
            or len(c) != 3
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in c)
        ):
            raise LibraryError(
                f"cells[{n}] must be [i, j, k] integers, got {strict_json.safe_text(repr(c), 60)}"
            )
        if max(abs(v) for v in c) > MAX_COORD:
            raise LibraryError(
                f"cells[{n}] = {list(c)} is too far out (|coordinate| <= {MAX_COORD})"
            )
        out.append([int(v) for v in c])
    return out


def dump_json(value: Any, what: str) -> str:
    """``value`` as JSON text, else LibraryError naming ``what``: strict JSON only
    (studio.core.strict_json: no NaN or infinity, no lone surrogate, bounded nesting), so that
    whatever is stored can be read and answered again."""
    try:
        strict_json.check(value, what)
    except strict_json.StrictJSONError as exc:
        raise LibraryError(f"{what} is not JSON-serialisable: {exc}") from None
    return json.dumps(value, allow_nan=False)


def _check_list(value: Any, what: str) -> list[Any]:
    if not isinstance(value, list):
        raise LibraryError(f"{what} must be a list")
    return value


class Library:
    """CRUD on designs in the SQLite file ``path`` (created with its folders when missing)."""

    def __init__(self, path: str | Path | None = None, timeout_s: float = 30.0):
        self.path = Path(path) if path is not None else default_db_path()
        self.timeout_s = timeout_s
        self.path.parent.mkdir(parents=True, exist_ok=True)
        with self._connect() as con:
            con.execute("PRAGMA journal_mode=WAL")
            con.executescript(_SCHEMA)
            con.execute(f"PRAGMA user_version={SCHEMA_VERSION}")

    @contextlib.contextmanager
    def reading(self) -> Iterator[sqlite3.Connection]:
        """A fresh connection to the file (the room store reads through it)."""
        with self._connect() as con:
            yield con

    @contextlib.contextmanager
    def writing(self) -> Iterator[sqlite3.Connection]:
        """A fresh connection inside ``BEGIN IMMEDIATE``, committed at the end, rolled back on an
        exception (the room store writes through it)."""
        with self._write() as con:
            yield con

    @contextlib.contextmanager
    def _connect(self) -> Iterator[sqlite3.Connection]:
        con = sqlite3.connect(self.path, timeout=self.timeout_s, isolation_level=None)
        try:
            con.execute(f"PRAGMA busy_timeout={int(self.timeout_s * 1000)}")
            con.execute("PRAGMA foreign_keys=ON")
            yield con
        finally:
            con.close()

    @contextlib.contextmanager
    def _write(self) -> Iterator[sqlite3.Connection]:
        with self._connect() as con:
            con.execute("BEGIN IMMEDIATE")
            try:
                yield con
            except BaseException:
                con.execute("ROLLBACK")
                raise
            con.execute("COMMIT")

    @staticmethod
    def _row(row: tuple) -> Design:
        return Design(
            id=row[0],
            name=row[1],
            cells=json.loads(row[2]),
            recipe=json.loads(row[3]) if row[3] is not None else None,
            gaits=json.loads(row[4]),
            places=json.loads(row[5]),
            created=row[6],
            updated=row[7],
        )

    _COLS = "id, name, cells, recipe, gaits, places, created, updated"

    def save(
        self,
        name: str,
        cells: Any,
        recipe: dict[str, Any] | None = None,
        gaits: list[Any] | None = None,
        places: list[Any] | None = None,
        overwrite: bool = False,
    ) -> Design:
        """Store a new design (or replace the one of that name with ``overwrite``)."""
        name = check_name(name)
        cells_s = dump_json(_check_cells(cells), "cells")
        recipe_s = None if recipe is None else dump_json(recipe, "recipe")
        gaits_s = dump_json(_check_list(gaits or [], "gaits"), "gaits")
        places_s = dump_json(_check_list(places or [], "places"), "places")
        now = time.time()
        with self._write() as con:
            old = con.execute("SELECT id FROM designs WHERE name = ?", (name,)).fetchone()
            if old is not None and not overwrite:
                raise LibraryError(f"a design named {name!r} already exists")
            if old is None:
                cur = con.execute(
                    "INSERT INTO designs (name, cells, recipe, gaits, places, created, updated)"
                    " VALUES (?, ?, ?, ?, ?, ?, ?)",
                    (name, cells_s, recipe_s, gaits_s, places_s, now, now),
                )
                design_id = int(cur.lastrowid or 0)
            else:
                design_id = int(old[0])
                con.execute(
                    "UPDATE designs SET cells=?, recipe=?, gaits=?, places=?, updated=? WHERE id=?",
                    (cells_s, recipe_s, gaits_s, places_s, now, design_id),
                )
            row = con.execute(
                f"SELECT {self._COLS} FROM designs WHERE id = ?", (design_id,)
            ).fetchone()
        return self._row(row)

    def get(self, design_id: int) -> Design:
        with self._connect() as con:
            row = con.execute(
                f"SELECT {self._COLS} FROM designs WHERE id = ?", (int(design_id),)
            ).fetchone()
        if row is None:
            raise NotFound(f"no design with id {design_id}")
        return self._row(row)

    def find(self, name: str) -> Design | None:
        with self._connect() as con:
            row = con.execute(
                f"SELECT {self._COLS} FROM designs WHERE name = ?", (name.strip(),)
            ).fetchone()
        return None if row is None else self._row(row)

    def list(self) -> list[Design]:
        with self._connect() as con:
            rows = con.execute(f"SELECT {self._COLS} FROM designs ORDER BY name").fetchall()
        return [self._row(r) for r in rows]

    def update(self, design_id: int, **fields: Any) -> Design:
        """Change some of name, cells, recipe, gaits, places of a design (one transaction)."""
        allowed = {"name", "cells", "recipe", "gaits", "places"}
        unknown = set(fields) - allowed
        if unknown:
            raise LibraryError(f"unknown design field(s): {', '.join(sorted(unknown))}")
        values: dict[str, Any] = {}
        if "name" in fields:
            values["name"] = check_name(fields["name"])
        if "cells" in fields:
            values["cells"] = dump_json(_check_cells(fields["cells"]), "cells")
        if "recipe" in fields:
            r = fields["recipe"]
            values["recipe"] = None if r is None else dump_json(r, "recipe")
        for key in ("gaits", "places"):
            if key in fields:
                values[key] = dump_json(_check_list(fields[key], key), key)
        with self._write() as con:
            exists = con.execute("SELECT 1 FROM designs WHERE id=?", (int(design_id),))
            if exists.fetchone() is None:
                raise NotFound(f"no design with id {design_id}")
            if "name" in values:
                clash = con.execute(
                    "SELECT id FROM designs WHERE name=? AND id<>?", (values["name"], design_id)
                ).fetchone()
                if clash is not None:
                    raise LibraryError(f"a design named {values['name']!r} already exists")
            if values:
                sets = ", ".join(f"{k}=?" for k in values)
                con.execute(
                    f"UPDATE designs SET {sets}, updated=? WHERE id=?",
                    (*values.values(), time.time(), int(design_id)),
                )
            row = con.execute(
                f"SELECT {self._COLS} FROM designs WHERE id = ?", (int(design_id),)
            ).fetchone()
        return self._row(row)

    def rename(self, design_id: int, name: str) -> Design:
        return self.update(design_id, name=name)

    def add_gait(self, design_id: int, gait: Any) -> Design:
        """Append a gait to a design's best gaits atomically (no lost update under concurrency)."""
        gait_s = dump_json(gait, "gait")
        with self._write() as con:
            row = con.execute("SELECT gaits FROM designs WHERE id=?", (int(design_id),)).fetchone()
            if row is None:
                raise NotFound(f"no design with id {design_id}")
            gaits = json.loads(row[0])
            gaits.append(json.loads(gait_s))
            con.execute(
                "UPDATE designs SET gaits=?, updated=? WHERE id=?",
                (json.dumps(gaits), time.time(), int(design_id)),
            )
        return self.get(design_id)

    def delete(self, design_id: int) -> None:
        with self._write() as con:
            cur = con.execute("DELETE FROM designs WHERE id=?", (int(design_id),))
            if cur.rowcount == 0:
                raise NotFound(f"no design with id {design_id}")

    def integrity_ok(self) -> bool:
        with self._connect() as con:
            return con.execute("PRAGMA integrity_check").fetchone()[0] == "ok"
