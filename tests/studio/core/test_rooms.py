"""Rooms in the SQLite library (a real file), their designs' library references, and the Room
tab's layout edits as pure functions on a room document."""

from __future__ import annotations

import sqlite3

import pytest

from studio.core import room_layout as layout
from studio.core.library import Library, LibraryError, NotFound
from studio.core.rooms import RoomRefused, RoomStore, inline_designs

CELLS = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]


def room_doc(name="den", pieces=()):
    doc = dict(layout.DEFAULT_ROOM)
    return {**doc, "name": name, "pieces": list(pieces)}


def test_room_crud_and_restart(tmp_path):
    path = tmp_path / "sub" / "lib.sqlite3"
    lib = Library(path)
    store = RoomStore(lib)
    piece = {"name": "stool", "design": {"template": "stool"}, "at": [4, 10], "yaw": 90}
    r = store.save(room_doc("den", [piece]))
    assert r.id > 0 and r.name == "den" and r.room["pieces"] == [piece]
    assert r.summary() == {
        "id": r.id,
        "name": "den",
        "type": "SRZ",
        "pieces": 1,
        "updated": r.updated,
    }
    with pytest.raises(LibraryError, match="room named 'den' already exists"):
        store.save(room_doc("den"))
    again = store.save(room_doc("den"), overwrite=True)
    assert again.id == r.id and again.room["pieces"] == []
    other = store.save(room_doc("whatever"), name="attic")
    assert other.room["name"] == "attic"  # the stored document carries the row's name
    assert [x.name for x in store.list()] == ["attic", "den"]
    with pytest.raises(LibraryError, match="already exists"):
        store.update(other.id, name="den")
    renamed = store.update(other.id, name="loft")
    assert renamed.room["name"] == "loft" and renamed.created == other.created
    # a new Library on the same file (a restart) sees the rooms; the designs are still there
    lib.save("chair", CELLS)
    store2 = RoomStore(Library(path))
    assert store2.get(r.id).room == room_doc("den")
    assert store2.find("loft") is not None and store2.find("nope") is None
    assert [d.name for d in store2.library.list()] == ["chair"]
    store2.delete(r.id)
    with pytest.raises(NotFound):
        store2.get(r.id)
    with pytest.raises(NotFound):
        store2.delete(r.id)
    with pytest.raises(NotFound):
        store2.update(r.id, name="x")


def test_bad_rooms_are_refused_and_nothing_is_written(tmp_path):
    store = RoomStore(Library(tmp_path / "lib.sqlite3"))
    with pytest.raises(LibraryError, match="room name must be a non-empty string"):
        store.save(room_doc("  "))
    with pytest.raises(LibraryError, match="room must be a JSON object"):
        store.save([1, 2], name="x")  # type: ignore[arg-type]
    with pytest.raises(LibraryError, match="not JSON-serialisable"):
        store.save({**room_doc("nan"), "floor": float("nan")})
    assert store.list() == []
    kept = store.save(room_doc("den"))
    with pytest.raises(LibraryError, match="not JSON-serialisable"):
        store.update(kept.id, doc={"x": object()})
    assert store.get(kept.id).room == room_doc("den")


def test_a_version_1_file_gains_the_rooms_table(tmp_path):
    path = tmp_path / "old.sqlite3"
    with sqlite3.connect(path) as con:  # the designs table as schema version 1 made it
        con.execute(
            "CREATE TABLE designs (id INTEGER PRIMARY KEY AUTOINCREMENT, name TEXT NOT NULL "
            "UNIQUE, cells TEXT NOT NULL, recipe TEXT, gaits TEXT NOT NULL DEFAULT '[]', "
            "places TEXT NOT NULL DEFAULT '[]', created REAL NOT NULL, updated REAL NOT NULL)"
        )
        con.execute(
            "INSERT INTO designs (name, cells, created, updated) VALUES ('old', '[]', 0, 0)"
        )
        con.execute("PRAGMA user_version=1")
    lib = Library(path)
    assert [d.name for d in lib.list()] == ["old"]
    assert RoomStore(lib).save(room_doc()).name == "den"
    with sqlite3.connect(path) as con:
        assert con.execute("PRAGMA user_version").fetchone()[0] == 2


def test_library_designs_are_inlined_for_jobs(tmp_path):
    lib = Library(tmp_path / "lib.sqlite3")
    lib.save("bar", CELLS)
    lib.save("with recipe", CELLS, recipe={"format": "roombots-recipe", "seeds": []})
    doc = room_doc(
        pieces=[
            {"name": "a", "design": {"library": "bar"}, "at": [0, 10], "yaw": 0},
            {"name": "b", "design": {"library": "with recipe"}, "at": [8, 10], "yaw": 0},
            {"name": "c", "design": {"template": "stool"}, "at": [14, 10], "yaw": 0},
        ]
    )
    out = inline_designs(doc, lib)
    a, b, c = (p["design"] for p in out["pieces"])
    assert a["shape"]["cells"] == CELLS and a["shape"]["name"] == "bar"
    assert b == {"recipe": {"format": "roombots-recipe", "seeds": []}}
    assert c == {"template": "stool"}
    assert doc["pieces"][0]["design"] == {"library": "bar"}  # the argument is left alone
    missing = room_doc(pieces=[{"name": "x", "design": {"library": "gone"}, "at": [0, 0]}])
    with pytest.raises(
        RoomRefused, match="piece 'x': pieces.0..design: no design named 'gone'"
    ) as err:
        inline_designs(missing, lib)
    assert err.value.field == "pieces[0].design" and err.value.piece == "x"


def test_layout_edits_return_new_documents():
    doc = room_doc()
    one = layout.add_piece(doc, {"template": "chair"}, (4, 8))
    two = layout.add_piece(one, {"template": "chair"}, (12, 8), yaw=90)
    assert doc["pieces"] == [] and len(one["pieces"]) == 1  # each edit leaves its argument
    assert layout.piece_names(two) == ["chair", "chair 2"]
    assert two["pieces"][1] == {
        "name": "chair 2",
        "design": {"template": "chair"},
        "at": [12, 8],
        "yaw": 90,
    }
    turned = layout.rotate_piece(two, "chair 2")
    assert turned["pieces"][1]["yaw"] == 180 and two["pieces"][1]["yaw"] == 90
    assert layout.rotate_piece(turned, "chair 2", 2)["pieces"][1]["yaw"] == 0
    moved = layout.move_piece(turned, "chair", (1, 2))
    assert moved["pieces"][0]["at"] == [1, 2] and turned["pieces"][0]["at"] == [4, 8]
    assert layout.piece_names(layout.remove_piece(moved, "chair")) == ["chair 2"]
    table = layout.reshaped(moved, "chair", {"template": "table"})
    assert table["pieces"][0]["design"] == {"template": "table"}
    assert table["pieces"][0]["at"] == [1, 2]
    walked = layout.reshaped(moved, "chair 2", None, [20, 3, 270])
    assert walked["pieces"][1]["at"] == [20, 3] and walked["pieces"][1]["yaw"] == 270
    assert walked["pieces"][1]["design"] == {"template": "chair"}
    assert layout.without_pieces(walked)["pieces"] == []
    with pytest.raises(ValueError, match="no piece named 'sofa'"):
        layout.move_piece(doc, "sofa", (0, 0))


def test_design_choices_and_their_forms():
    labels = layout.design_choices(["chair", "table"], ["my bench"])
    assert labels == ["current design", "template: chair", "template: table", "library: my bench"]
    assert layout.chosen_design("template: table") == {"template": "table"}
    assert layout.chosen_design("library: my bench") == {"library": "my bench"}
    current = {"shape": {"name": "design", "cells": CELLS}}
    assert layout.chosen_design("current design", current) is current
    with pytest.raises(ValueError, match="current design is empty"):
        layout.chosen_design("current design", None)
    assert layout.design_label(current) == "design"
    assert layout.design_label({"library": "my bench"}) == "my bench"
