"""Room files: the golden room, the example rooms, the schema, and every malformed thing named."""

from __future__ import annotations

import copy
import json
import pathlib
import time
from typing import Any

import jsonschema
import numpy as np
import pytest
from referencing import Registry, Resource

from planner.adaptive import RoomError, piece_recipes, place_cells, storage_slots
from planner.io.formats import recipe_to_json
from planner.io.room_format import (
    MAX_PIECES,
    dump_room,
    load_room,
    room_from_json,
    room_to_json,
    save_room,
)
from planner.io.templates import load_template
from planner.recipes import solve_recipe, verify_seeds

pytestmark = pytest.mark.usefixtures("cloud_tables")

ROOT = pathlib.Path(__file__).resolve().parents[3]
GOLDEN = ROOT / "tests" / "golden" / "room_v1.json"
ROOMS = ROOT / "web_assets" / "rooms"
SCHEMAS = ROOT / "planner" / "io" / "schemas"
LIBRARY = {"cube16 copy": json.loads((ROOT / "web_assets/templates/cube16.json").read_text())}


def resolve(name: str) -> dict:
    return LIBRARY[name]  # a KeyError for a name not there, as a dict lookup gives


@pytest.fixture(scope="module")
def validator():
    schemas = [
        json.loads((SCHEMAS / f"{n}.schema.json").read_text()) for n in ("shape", "recipe", "room")
    ]
    registry = Registry().with_resources((s["$id"], Resource.from_contents(s)) for s in schemas)
    jsonschema.Draft202012Validator.check_schema(schemas[2])
    return jsonschema.Draft202012Validator(schemas[2], registry=registry)


@pytest.fixture()
def golden():
    return json.loads(GOLDEN.read_text())


def refused(obj, resolver=resolve) -> RoomError:
    before = copy.deepcopy(obj)
    with pytest.raises(RoomError) as info:
        room_from_json(obj, resolver)
    assert obj == before  # nothing of the input changed
    return info.value


# ------------------------------------------------------------------ golden file, examples, schema


def test_the_golden_room_loads_and_round_trips(golden, validator, tmp_path):
    validator.validate(golden)
    room = load_room(GOLDEN, resolve)
    assert room == room_from_json(golden, resolve)
    assert room_to_json(room) == golden
    assert dump_room(room_to_json(room)) == GOLDEN.read_text()
    assert room_from_json(room_to_json(room), resolve) == room
    save_room(tmp_path / "room.json", room)
    assert load_room(tmp_path / "room.json", resolve) == room
    assert (room.name, room.type_name, room.floor, room.storage) == (
        "golden room",
        "SRZ",
        (0, 0, 32, 20),
        (0, 0, 30, 6),
    )
    assert [p.source for p in room.pieces] == [
        "inline recipe",
        "template:stool",
        "inline shape",
        "library:cube16 copy",
    ]
    assert [p.yaw for p in room.pieces] == [90, 180, 270, 0]
    stool = room.pieces[1]
    assert stool.cells == place_cells(load_template("stool").cells, (8, 10), 180)
    assert stool.recipe is None


def test_the_golden_rooms_recipe_piece_is_placed_and_buildable(golden):
    room = room_from_json(golden, resolve)
    p = room.pieces[0]
    assert p.recipe is not None and tuple(p.recipe.cells) == p.cells
    assert verify_seeds("SRZ", p.recipe.seeds, p.cells) == []
    assert min(c[0] for c in p.cells) == 2 and min(c[1] for c in p.cells) == 10
    assert {c[1] for c in p.cells} == {10, 11, 12, 13}  # a quarter turn: 4 x 2 became 2 x 4


@pytest.mark.parametrize("path", sorted(ROOMS.glob("*.json")), ids=lambda p: p.stem)
def test_the_example_rooms_load_validate_and_round_trip(path, validator):
    obj = json.loads(path.read_text())
    validator.validate(obj)
    room = load_room(path)
    assert room_to_json(room) == obj and dump_room(obj) == path.read_text()
    need = sum(p.metamodules for p in room.pieces)
    assert len(storage_slots(room)) >= need + 4  # every piece's metamodules and 4 spares


def _free_between(a, b) -> int:
    """Free cells between two footprints (Chebyshev distance - 1)."""
    a, b = np.array(a)[:, :2], np.array(b)[:, :2]
    return int(np.abs(a[:, None] - b[None]).max(axis=2).min()) - 1


def test_the_living_room_has_four_templates_and_room_to_walk():
    room = load_room(ROOMS / "living_room.json")
    sources = [p.source for p in room.pieces]
    assert len(set(sources)) == 4 and all(s.startswith("template:") for s in sources)
    assert sum(p.metamodules for p in room.pieces) >= 60
    blocked = room.blocked_cells()
    i0, j0, i1, j1 = room.storage
    storage = [(i, j, 0) for i in range(i0, i1) for j in range(j0, j1)]
    for n, p in enumerate(room.pieces):
        assert _free_between(p.cells, blocked) >= 4 and _free_between(p.cells, storage) >= 4
        for q in room.pieces[:n]:
            assert _free_between(p.cells, q.cells) >= 4, (p.name, q.name)


def test_two_stools_is_small():
    room = load_room(ROOMS / "two_stools.json")
    assert len(room.pieces) == 2 and sum(p.metamodules for p in room.pieces) <= 12


@pytest.mark.slow
@pytest.mark.parametrize("name", ["two_stools"])
def test_the_example_rooms_pieces_have_recipes(name):
    # about 20 s with no approach maps on disk; the living room's take 7 min cold, so
    # bench/bench_adaptive.py (which builds it) checks those
    room = load_room(ROOMS / f"{name}.json")
    for p, r in zip(room.pieces, piece_recipes(room), strict=True):
        assert tuple(r.cells) == p.cells and verify_seeds("SRZ", r.seeds, p.cells) == []


# ------------------------------------------------------------------ malformed rooms


def _set(obj, path: str, value):
    """obj with the value at ``path`` ("pieces.1.yaw") set; "DELETE" removes it."""
    *head, last = path.split(".")
    node: Any = obj
    for key in head:
        node = node[int(key)] if isinstance(node, list) else node[key]
    key: Any = int(last) if isinstance(node, list) else last
    if value == "DELETE":
        del node[key]
    else:
        node[key] = value
    return obj


BAD = [
    # (path, value, field, piece, words in the message)
    ("format", "roombots-shape", "format", None, "roombots-room"),
    ("version", 2, "version", None, "not supported"),
    ("colour", "red", "colour", None, "not a known field"),
    ("pieces", "DELETE", "pieces", None, "missing"),
    ("name", "", "name", None, "1 to 200"),
    ("type", "ABC", "type", None, "SRZ"),
    ("floor.max", [300, 20], "floor", None, "at most 200"),
    ("floor.max", [0, 20], "floor.max", None, "greater than min"),
    ("floor.min", [0, 1.5], "floor.min[1]", None, "integer"),
    ("storage.max", [40, 6], "storage", None, "not on the floor"),
    ("walls.0.min", [-20, 20, 0], "walls[0].min[0]", None, "between"),
    ("walls.0.max", [32, 20, 40], "walls[0].max[2]", None, "between 0 and 39"),
    ("walls.0.max", [-2, 20, 7], "walls[0].max[0]", None, "at least min"),
    ("obstacles.0", {"min": [1, 1, 0], "max": [1, 1, 0]}, "storage", None, "storage area"),
    ("pieces.1.yaw", 45, "pieces[1].yaw", "stool", "0, 90, 180 or 270"),
    ("pieces.1.yaw", True, "pieces[1].yaw", "stool", "got True"),
    ("pieces.1.at", [8], "pieces[1].at", "stool", "2 entries"),
    ("pieces.1.at", "DELETE", "pieces[1].at", "stool", "missing"),
    ("pieces.1.size", 3, "pieces[1].size", "stool", "not a known field"),
    ("pieces.1.name", "step", "pieces[2].name", "step", "also the name of pieces[1]"),
    ("pieces.1.name", 7, "pieces[1].name", None, "string"),
    (
        "pieces.1.design",
        {"template": "throne"},
        "pieces[1].design.template",
        "stool",
        "no template 'throne'",
    ),
    ("pieces.1.design", {}, "pieces[1].design", "stool", "exactly one"),
    (
        "pieces.1.design",
        {"template": "stool", "library": "x"},
        "pieces[1].design",
        "stool",
        "exactly one",
    ),
    ("pieces.1.design", {"drawing": "x"}, "pieces[1].design.drawing", "stool", "not a known field"),
    ("pieces.3.design", {"library": "nope"}, "pieces[3].design.library", "box", "no design 'nope'"),
    (
        "pieces.2.design.shape.cells.0",
        [0, 0, -1],
        "pieces[2].design.shape.cells[0][2]",
        "step",
        "between 0",
    ),
    (
        "pieces.0.design.recipe.seeds.1.foot_rot",
        7,
        "pieces[0].design.recipe.seeds[1].cells",
        "cube recipe",
        "foot rotation 7",
    ),
    (
        "pieces.0.design.recipe.format",
        "x",
        "pieces[0].design.recipe.format",
        "cube recipe",
        "roombots-recipe",
    ),
    # geometry (check_room)
    ("pieces.2.at", [8, 10], "pieces[2].at", "step", "overlaps 'stool' (pieces[1])"),
    ("pieces.2.at", [13, 10], "pieces[2].at", "step", "closer than 2 free cells to 'stool'"),
    ("pieces.3.at", [26, 14], "pieces[3].at", "box", "stands in a wall or an obstacle"),
    ("pieces.3.at", [24, 12], "pieces[3].at", "box", "closer than 2 free cells to a wall"),
    ("pieces.3.at", [22, 4], "pieces[3].at", "box", "stands in the storage area"),
    ("pieces.3.at", [22, 7], "pieces[3].at", "box", "closer than 2 free cells to the storage"),
    ("pieces.3.at", [30, 10], "pieces[3].at", "box", "off the floor"),
    ("storage.max", [6, 6], "storage", None, "holds 4 standing metamodules"),
]


@pytest.mark.parametrize(
    ("path", "value", "field", "piece", "words"),
    BAD,
    ids=[b[0] + "=" + repr(b[1])[:20] for b in BAD],
)
def test_every_malformed_thing_is_named(golden, path, value, field, piece, words):
    e = refused(_set(golden, path, value))
    assert (e.field, e.piece) == (field, piece), str(e)
    assert words in e.message, str(e)


def test_geometry_errors_highlight_world_cells(golden):
    e = refused(_set(golden, "pieces.2.at", [8, 10]))
    step = room_from_json(json.loads(GOLDEN.read_text()), resolve).pieces[2]
    assert e.cells and set(e.cells) <= set(place_cells(step.cells, (8, 10), 270))
    e = refused(_set(json.loads(GOLDEN.read_text()), "pieces.3.at", [30, 10]))
    assert {c[0] for c in e.cells} == {32, 33}


def test_a_wall_inside_the_room_can_hold_a_piece(golden):
    golden["walls"].append({"min": [16, 8, 0], "max": [16, 14, 3]})
    e = refused(golden)
    assert (e.field, e.piece) == ("pieces[2].at", "step") and "wall or an obstacle" in e.message
    assert all(c[0] == 16 for c in e.cells)


def test_library_designs_need_the_library(golden):
    e = refused(golden, None)
    assert (e.field, e.piece) == ("pieces[3].design.library", "box")
    assert "library designs need the studio library" in e.message
    none = refused(golden, lambda name: None)
    assert "no design 'cube16 copy'" in none.message


def test_a_library_design_that_is_not_a_design(golden):
    e = refused(golden, lambda name: {"format": "roombots-room"})
    assert e.field == "pieces[3].design.library" and "roombots-shape" in e.message
    bad_shape = dict(LIBRARY["cube16 copy"], cells=[[0, 0, 0], [0, 0, 0]])
    e = refused(golden, lambda name: bad_shape)
    assert "library design 'cube16 copy'" in e.message and "listed twice" in e.message


def test_a_library_recipe_design(golden):
    recipe = recipe_to_json(solve_recipe(load_template("cube16").cells, "SRZ", name="c"))
    room = room_from_json(golden, lambda name: recipe)
    assert room.pieces[3].recipe is not None and room.pieces[3].source == "library:cube16 copy"


def test_a_recipe_of_another_type_cannot_go_in_the_room(golden):
    par = recipe_to_json(solve_recipe(load_template("cube16").cells, "PAR", name="par cube"))
    golden["pieces"][0]["design"] = {"recipe": par}
    e = refused(golden)
    assert (e.field, e.piece) == ("pieces[0].design", "cube recipe")
    assert "for PAR" in e.message and "SRZ" in e.message


def test_an_unbuildable_shape_is_refused_on_import(golden):
    golden["pieces"][2]["design"]["shape"]["cells"].append([0, 0, 3])  # 9 cells, one floating
    e = refused(golden)
    assert (e.field, e.piece) == ("pieces[2].design", "step")
    assert "not connected to the floor" in e.message and len(e.cells) == 1


def test_hostile_rooms_are_refused_quickly(golden):
    def timed(obj) -> RoomError:
        t = time.perf_counter()
        with pytest.raises(RoomError) as info:
            room_from_json(obj)
        assert time.perf_counter() - t < 0.5  # sizes are checked before contents
        return info.value

    many = dict(golden, pieces=[golden["pieces"][1]] * 1_000_000)
    e = timed(many)
    assert e.field == "pieces" and f"0 to {MAX_PIECES}" in e.message
    huge = {"min": [-8, -8, 0], "max": [39, 27, 39]}  # the largest box this floor allows
    e = timed(dict(golden, walls=[huge] * 64))
    assert e.field == "walls" and "at most 500000" in e.message
    e = timed(dict(golden, walls=[huge] * 65))
    assert e.field == "walls" and "0 to 64" in e.message
    assert timed([1, 2]).field == ""


def test_a_room_file_that_cannot_be_read(tmp_path):
    path = tmp_path / "room.json"
    path.write_text("{not json")
    with pytest.raises(RoomError) as info:
        load_room(path)
    assert "not valid JSON" in info.value.message
    with pytest.raises(RoomError):
        load_room(tmp_path / "missing.json")
