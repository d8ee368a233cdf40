"""Rooms: placing cells and recipes by quarter turns, storage slots, the geometric checks and
the pieces' recipes."""

from __future__ import annotations

import dataclasses
import functools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.adaptive import (
    MIN_GAP,
    YAWS,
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
from planner.geometry.metamodule import TYPE_NAMES
from planner.io.templates import list_templates, load_template
from planner.recipes import RecipeError, solve_recipe, verify_seeds
from planner.worlds.starts import START_SPACING, standing_pose

pytestmark = pytest.mark.usefixtures("cloud_tables")

SMALL = ["cube16", "stool", "chair", "bench", "table"]
"""Templates solved in well under a second; shelf and sofa are marked slow."""


@functools.cache
def template_recipe(name: str, type_name: str = "SRZ"):
    return solve_recipe(load_template(name).cells, type_name, name=name)


def piece(name: str, template: str, at=(0, 0), yaw: int = 0, cells=None) -> PlacedPiece:
    shape = load_template(template).cells if cells is None else cells
    return PlacedPiece(
        name=name,
        source=f"template:{template}",
        design={"template": template},
        at=at,
        yaw=yaw,
        cells=place_cells(shape, at, yaw),
    )


def room(*pieces: PlacedPiece, **changes) -> Room:
    """A 30 x 20 floor, a back wall just off it at j = 20, an obstacle at (26..27, 16..17),
    storage j < 6 (10 x 2 slots); pieces to be placed at j >= 8."""
    base = Room(
        name="test room",
        type_name="SRZ",
        floor=(0, 0, 30, 20),
        walls=(CellBox((-1, 20, 0), (30, 20, 5)),),
        obstacles=(CellBox((26, 16, 0), (27, 17, 5)),),
        storage=(0, 0, 30, 6),
        pieces=pieces,
    )
    return dataclasses.replace(base, **changes)


def error(r: Room) -> RoomError:
    with pytest.raises(RoomError) as info:
        check_room(r)
    return info.value


# ------------------------------------------------------------------ placing cells


def test_place_cells_turns_counter_clockwise_and_puts_the_min_corner_at_at():
    # an L along +i with a step up at its end: a quarter turn makes it run along +j
    cells = [(0, 0, 0), (1, 0, 0), (2, 0, 0), (2, 0, 1)]
    assert place_cells(cells, (5, 7), 0) == ((5, 7, 0), (6, 7, 0), (7, 7, 0), (7, 7, 1))
    assert place_cells(cells, (5, 7), 90) == ((5, 7, 0), (5, 8, 0), (5, 9, 0), (5, 9, 1))
    assert place_cells(cells, (5, 7), 180) == ((5, 7, 0), (5, 7, 1), (6, 7, 0), (7, 7, 0))
    assert place_cells(cells, (5, 7), 270) == ((5, 7, 0), (5, 7, 1), (5, 8, 0), (5, 9, 0))
    # where the cells were does not matter
    moved = [(i - 40, j + 3, k) for i, j, k in cells]
    assert place_cells(moved, (5, 7), 90) == place_cells(cells, (5, 7), 90)


@pytest.mark.parametrize("yaw", [45, -90, 360, 1])
def test_place_cells_refuses_a_yaw_that_is_not_a_quarter_turn(yaw):
    with pytest.raises(RoomError) as info:
        place_cells([(0, 0, 0)], (0, 0), yaw)
    assert info.value.field == "yaw" and str(yaw) in info.value.message


cell_sets = st.sets(
    st.tuples(st.integers(-20, 20), st.integers(-20, 20), st.integers(0, 6)),
    min_size=1,
    max_size=30,
)


@settings(max_examples=150, deadline=None)
@given(
    cells=cell_sets,
    at=st.tuples(st.integers(-50, 50), st.integers(-50, 50)),
    yaw=st.sampled_from(YAWS),
)
def test_place_cells_is_a_rigid_quarter_turn(cells, at, yaw):
    placed = place_cells(cells, at, yaw)
    arr = np.array(placed)
    assert len(set(placed)) == len(cells)  # cell count kept, no two cells merged
    assert (arr[:, 0].min(), arr[:, 1].min()) == at
    assert sorted(k for *_, k in placed) == sorted(k for *_, k in cells)
    # four quarter turns give the cells back (up to translation); turns add up
    again = cells
    for _ in range(4):
        again = place_cells(again, (0, 0), 90)
    assert again == place_cells(cells, (0, 0), 0)
    assert place_cells(place_cells(cells, (0, 0), 90), at, yaw) == place_cells(
        cells, at, (yaw + 90) % 360
    )
    # distances between cells are kept
    src = np.array(sorted(cells))
    d_src = np.sort(np.abs(src[:, None] - src[None]).sum(axis=2), axis=None)
    d_out = np.sort(np.abs(arr[:, None] - arr[None]).sum(axis=2), axis=None)
    assert (d_src == d_out).all()


# ------------------------------------------------------------------ placing recipes


def _check_placed(name: str, type_name: str = "SRZ") -> None:
    recipe = template_recipe(name, type_name)
    for yaw in YAWS:
        for at in ((0, 0), (17, -9)):
            placed = place_recipe(recipe, at, yaw)
            want = place_cells(recipe.cells, at, yaw)
            assert tuple(placed.cells) == want, (name, yaw, at)
            assert verify_seeds(type_name, placed.seeds, want) == [], (name, yaw, at)
            assert [s.config for s in placed.seeds] == [s.config for s in recipe.seeds]
            assert [s.arrival for s in placed.seeds] == [s.arrival for s in recipe.seeds]


@pytest.mark.parametrize("name", SMALL)
def test_a_placed_template_recipe_is_buildable_at_every_yaw(name):
    _check_placed(name)


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(set(list_templates()) - set(SMALL)))
def test_a_placed_big_template_recipe_is_buildable_at_every_yaw(name):
    _check_placed(name)


@pytest.mark.parametrize("type_name", TYPE_NAMES)
def test_placed_recipes_of_every_type_are_buildable(type_name):
    _check_placed("cube16", type_name)


def test_place_recipe_at_yaw_0_is_a_translation():
    recipe = template_recipe("stool")
    placed = place_recipe(recipe, (3, 4), 0)
    assert [s.foot_rot for s in placed.seeds] == [s.foot_rot for s in recipe.seeds]
    assert [s.foot_face for s in placed.seeds] == [s.foot_face for s in recipe.seeds]
    assert placed.cells == [(i + 3, j + 4, k) for i, j, k in recipe.cells]


# ------------------------------------------------------------------ storage


def test_storage_slots_are_spaced_rows_inside_the_storage_area():
    r = room(storage=(2, 1, 13, 8))  # 11 x 7 cells: 3 x 2 squares of 3 x 3
    slots = storage_slots(r)
    assert slots == [(3, 2, 0), (6, 2, 0), (9, 2, 0), (3, 5, 0), (6, 5, 0), (9, 5, 0)]
    assert START_SPACING == 3


def test_storage_starts_stand_straight_up_on_the_slots():
    r = room()
    states = storage_starts(r, 12)
    assert len(states) == 12 and len(storage_slots(r)) == 20
    cfg, rot = standing_pose("SRZ")
    for st_, slot in zip(states, storage_slots(r), strict=False):
        assert (st_.config, st_.rot, st_.cell) == (cfg, rot, slot)
        cells = st_.cells()
        assert (cells[:, :2] == slot[:2]).all() and sorted(cells[:, 2]) == [0, 1, 2, 3]
    assert storage_starts(r, 12) == states  # deterministic
    assert storage_starts(r, 0) == []


def test_storage_starts_say_how_many_fit():
    with pytest.raises(RoomError) as info:
        storage_starts(room(), 21)
    e = info.value
    assert e.field == "storage" and e.piece is None
    assert "holds 20 standing metamodules" in e.message and "21 are needed" in e.message


# ------------------------------------------------------------------ geometric checks


def test_a_good_room_passes_and_blocked_cells_are_the_boxes():
    r = room(piece("a", "cube16", (2, 8)), piece("b", "stool", (9, 8), 90))
    check_room(r)
    blocked = r.blocked_cells()
    assert len(blocked) == 32 * 6 + 2 * 2 * 6
    assert blocked.shape[1] == 3 and (np.unique(blocked, axis=0) == blocked).all()
    assert room(walls=(), obstacles=()).blocked_cells().shape == (0, 3)


def test_pieces_overlapping_name_the_later_piece_and_the_shared_cells():
    e = error(room(piece("a", "cube16", (2, 8)), piece("b", "cube16", (4, 9), 90)))
    assert (e.field, e.piece) == ("pieces[1].at", "b")
    assert "overlaps 'a' (pieces[0])" in e.message
    a = set(place_cells(load_template("cube16").cells, (2, 8), 0))
    b = set(place_cells(load_template("cube16").cells, (4, 9), 90))
    assert set(e.cells) == a & b and e.cells


def test_pieces_need_min_gap_free_cells_between_them():
    # cube16 spans i 2..5; the next piece at i = 5 + MIN_GAP leaves MIN_GAP - 1 free cells
    close = room(piece("a", "cube16", (2, 8)), piece("b", "cube16", (5 + MIN_GAP, 8)))
    e = error(close)
    assert (e.field, e.piece) == ("pieces[1].at", "b") and "free cells" in e.message
    assert {c[0] for c in e.cells} == {5, 5 + MIN_GAP}  # the cells of both pieces
    # diagonal neighbours count too
    e = error(room(piece("a", "cube16", (2, 8)), piece("b", "cube16", (6, 10 + MIN_GAP - 1))))
    assert e.piece == "b"
    check_room(room(piece("a", "cube16", (2, 8)), piece("b", "cube16", (6 + MIN_GAP, 8))))


def test_a_piece_in_a_wall_or_an_obstacle():
    inner = (CellBox((-1, 20, 0), (30, 20, 5)), CellBox((14, 8, 0), (14, 19, 5)))
    e = error(room(piece("a", "cube16", (12, 12)), walls=inner))
    assert (e.field, e.piece) == ("pieces[0].at", "a") and "wall or an obstacle" in e.message
    assert set(e.cells) == {(14, j, k) for j in (12, 13) for k in (0, 1)}
    e = error(room(piece("a", "cube16", (23, 15))))  # under the obstacle at (26..27, 16..17)
    assert "stands in a wall or an obstacle" in e.message and (26, 16, 0) in e.cells


def test_a_piece_too_close_to_a_wall():
    # the back wall is at j = 20; a stool (4 x 4) at j = 15 ends at j = 18
    e = error(room(piece("a", "stool", (2, 15))))
    assert e.field == "pieces[0].at" and "wall or an obstacle" in e.message
    assert "free cells" in e.message and (2, 18, 0) in e.cells and (2, 20, 0) in e.cells
    check_room(room(piece("a", "stool", (2, 20 - 4 - MIN_GAP))))


def test_a_piece_in_or_next_to_the_storage_area():
    e = error(room(piece("a", "cube16", (2, 4))))
    assert (e.field, e.piece) == ("pieces[0].at", "a") and "storage area" in e.message
    assert set(e.cells) == {(i, j, k) for i in range(2, 6) for j in (4, 5) for k in (0, 1)}
    e = error(room(piece("a", "cube16", (2, 6 + MIN_GAP - 1))))
    assert "closer than" in e.message and "storage area" in e.message
    check_room(room(piece("a", "cube16", (2, 6 + MIN_GAP))))


def test_a_piece_off_the_floor():
    e = error(room(piece("a", "cube16", (28, 8))))
    assert (e.field, e.piece) == ("pieces[0].at", "a") and "off the floor" in e.message
    assert {c[0] for c in e.cells} == {30, 31} and len(e.cells) == 8
    e = error(room(piece("a", "cube16", (-3, 8))))
    assert {c[0] for c in e.cells} == {-3, -2, -1}


def test_a_piece_no_type_can_build_is_named_with_its_cells():
    e = error(room(piece("odd", "cube16", (2, 8), cells=[(0, 0, 0), (1, 0, 0), (2, 0, 0)])))
    assert (e.field, e.piece) == ("pieces[0].design", "odd")
    assert "not a multiple of 4" in e.message
    floating = [
        (0, 0, 0),
        (1, 0, 0),
        (2, 0, 0),
        (3, 0, 0),
        (0, 0, 2),
        (1, 0, 2),
        (2, 0, 2),
        (3, 0, 2),
    ]
    e = error(room(piece("float", "cube16", (2, 8), cells=floating)))
    assert e.piece == "float" and "not connected to the floor" in e.message
    assert set(e.cells) == {(i, 8, 2) for i in range(2, 6)}  # world cells


def test_the_storage_area_itself():
    e = error(room(storage=(0, 0, 31, 6)))
    assert e.field == "storage" and "not on the floor" in e.message
    e = error(room(storage=(0, 0, 0, 6)))
    assert e.field == "storage" and "empty" in e.message
    e = error(room(obstacles=(CellBox((4, 2, 0), (4, 2, 3)),)))
    assert e.field == "storage" and e.cells == [(4, 2, k) for k in range(4)]
    # too small for the pieces: 2 slots, a stool needs 7
    e = error(room(piece("a", "stool", (2, 8)), storage=(0, 0, 6, 3)))
    assert e.field == "storage" and "holds 2" in e.message and "7 are needed" in e.message


def test_names_unique_and_type_known():
    e = error(room(piece("a", "cube16", (2, 8)), piece("a", "cube16", (12, 8))))
    assert (e.field, e.piece) == ("pieces[1].name", "a")
    assert error(room(type_name="XYZ")).field == "type"
    assert error(room(floor=(0, 0, 0, 10))).field == "floor"


def test_room_error_as_json():
    e = RoomError("pieces[1].at", "too close", "b", [np.array([3, 2, 1]), (0, 0, 0)])
    assert str(e) == "piece 'b': pieces[1].at: too close"
    assert e.as_json() == {
        "field": "pieces[1].at",
        "message": "too close",
        "piece": "b",
        "cells": [[0, 0, 0], [3, 2, 1]],
    }


# ------------------------------------------------------------------ the pieces' recipes


def _recipe_piece(name: str, at, yaw: int) -> PlacedPiece:
    recipe = place_recipe(template_recipe("cube16"), at, yaw)
    return PlacedPiece(name, "inline recipe", {}, at, yaw, tuple(recipe.cells), recipe)


def test_piece_recipes_are_buildable_in_world_cells_and_named_after_the_pieces():
    # the same design at two places and a recipe design (cube16: its approach maps are cached)
    r = room(
        piece("a", "cube16", (2, 8)),
        piece("b", "cube16", (12, 10)),
        _recipe_piece("c", (20, 8), 0),
    )
    check_room(r)
    recipes = piece_recipes(r)
    assert [x.name for x in recipes] == ["a", "b", "c"]
    for p, x in zip(r.pieces, recipes, strict=True):
        assert tuple(x.cells) == p.cells and x.type_name == "SRZ"
        assert verify_seeds("SRZ", x.seeds, p.cells) == []
    # the same design at another place is the same recipe moved there
    moved = place_recipe(recipes[0], (12, 10), 0)
    assert moved.seeds == recipes[1].seeds


def test_piece_recipes_name_an_unbuildable_piece_and_its_cells():
    three = [(0, 0, 0), (1, 0, 0), (2, 0, 0), (0, 1, 0), (1, 1, 0), (2, 1, 0)]
    r = room(piece("a", "cube16", (2, 8)), piece("odd", "cube16", (12, 8), cells=three))
    with pytest.raises(RoomError) as info:
        piece_recipes(r)
    e = info.value
    assert (e.field, e.piece) == ("pieces[1].design", "odd")
    assert e.message.startswith("SRZ cannot build it:") and "multiple of 4" in e.message
    assert e.cells and set(e.cells) <= set(r.pieces[1].cells)  # world cells to remove


def test_rooms_can_be_cache_keys():
    a = room(piece("a", "cube16", (2, 8)))
    b = room(piece("a", "cube16", (2, 8)))
    assert a == b and hash(a) == hash(b) and len({a, b}) == 1
    assert a != room(piece("a", "cube16", (2, 9)))


@pytest.mark.slow
def test_piece_recipes_name_a_piece_the_rooms_type_cannot_build():
    # PER has no cover of the stool (SRZ and SRS have; proving it takes ~5 s); the cube is fine
    r = room(piece("cube", "cube16", (2, 8)), piece("stool", "stool", (12, 8), 90), type_name="PER")
    check_room(r)  # geometry alone cannot tell
    with pytest.raises(RoomError) as info:
        piece_recipes(r)
    e = info.value
    assert (e.field, e.piece) == ("pieces[1].design", "stool")
    assert e.message.startswith("PER cannot build it:")
    assert isinstance(e.__cause__, RecipeError) and e.__cause__.code == "type"
    assert set(e.cells) <= set(r.pieces[1].cells)
