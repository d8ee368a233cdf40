"""Seeding recipes: every template, errors as data, determinism, random blobs (hypothesis)."""

from __future__ import annotations

import dataclasses
import random

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from planner.io.templates import list_templates, load_template
from planner.recipes.errors import RecipeError
from planner.recipes.solver import solve_recipe
from planner.recipes.verify import verify_seeds
from tests.planner.recipes.test_recipe_checker import check_recipe, supported_cover_exists

pytestmark = pytest.mark.usefixtures("cloud_tables")

# which types build which template (the README table says the same)
BUILDS = {
    "bench": ("PAR", "PER", "SRS", "SRZ"),
    "chair": ("PAR", "SRS", "SRZ"),
    "cube16": ("PAR", "PER", "SRS", "SRZ"),
    "shelf": ("PAR", "PER", "SRS", "SRZ"),
    "sofa": ("PAR", "PER", "SRS", "SRZ"),
    "stool": ("SRS", "SRZ"),
    "table": ("PAR", "PER", "SRS", "SRZ"),
}


def box(nx, ny, nz, x0=0, y0=0, z0=0):
    return [(x0 + i, y0 + j, z0 + k) for i in range(nx) for j in range(ny) for k in range(nz)]


def test_every_template_is_listed():
    assert sorted(BUILDS) == list_templates()
    for name in list_templates():
        n, cells = load_template(name)
        assert n == name and len(cells) % 4 == 0


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(BUILDS))
def test_template_recipes(name):
    _, cells = load_template(name)
    for t in BUILDS[name]:
        recipe = solve_recipe(cells, t, time_limit_s=20, name=name)
        assert recipe.type_name == t and recipe.name == name
        check_recipe(recipe, cells)
        assert verify_seeds(t, recipe.seeds, cells) == []


def test_seat_heights_are_real_furniture():
    # seats about 4 cells (44 cm) high: the top of the seat layer is at k = 4
    for name in ("stool", "chair", "bench", "sofa"):
        _, cells = load_template(name)
        seat = [c for c in cells if c[2] == 3]
        assert len(seat) >= 9, name


def test_same_input_same_recipe_any_order():
    _, cells = load_template("chair")
    a = solve_recipe(cells, "SRZ")
    shuffled = list(cells)
    random.Random(3).shuffle(shuffled)
    b = solve_recipe(shuffled, "SRZ")
    assert a.seeds == b.seeds


def test_chair_is_fast_when_warm():
    _, cells = load_template("chair")
    solve_recipe(cells, "SRZ")
    r = solve_recipe(cells, "SRZ")
    assert r.solve_time_s < 2.0  # the benchmark holds the 0.5 s figure; this guards regressions


# ------------------------------------------------------------------ errors as data


def test_count_error_says_how_many():
    cells = box(4, 2, 2) + [(0, 0, 2)]
    with pytest.raises(RecipeError) as e:
        solve_recipe(cells, "SRZ")
    err = e.value
    assert err.code == "count"
    assert "remove 1" in err.message and "add 3" in err.message
    assert len(err.cells) == 1 and err.cells[0] in cells
    rest = [c for c in cells if c != err.cells[0]]
    solve_recipe(rest, "SRZ")  # removing the highlighted cell fixes it


def test_floating_cells_are_listed():
    cells = box(4, 2, 2) + box(2, 2, 1, x0=10, z0=3)
    with pytest.raises(RecipeError) as e:
        solve_recipe(cells, "SRZ")
    assert e.value.code == "floating"
    assert sorted(e.value.cells) == sorted(box(2, 2, 1, x0=10, z0=3))
    assert "not connected to the floor" in e.value.message


def test_type_error_names_other_types():
    _, cells = load_template("stool")
    with pytest.raises(RecipeError) as e:
        solve_recipe(cells, "PAR")
    err = e.value
    assert err.code == "type"
    assert "PAR cannot build" in err.message
    assert err.other_types == ["SRS", "SRZ"]
    assert err.cells and set(err.cells) <= set(cells)


def test_brute_force_cover_check_can_say_both():
    _, cells = load_template("cube16")
    assert supported_cover_exists("PAR", cells)
    assert not supported_cover_exists("PAR", [(0, 0, 0), (1, 0, 0), (0, 0, 1), (1, 0, 1)])


def test_a_standing_square_needs_the_u_shape():
    # 4 cells in a 2 x 2 square standing on the floor: only a U covers it, and PAR has no U
    cells = [(0, 0, 0), (1, 0, 0), (0, 0, 1), (1, 0, 1)]
    with pytest.raises(RecipeError) as e:
        solve_recipe(cells, "PAR")
    assert e.value.code == "type"
    assert e.value.other_types == ["PER", "SRS", "SRZ"]
    assert sorted(e.value.cells) == sorted(cells)


def test_timeout_is_not_infeasibility():
    with pytest.raises(RecipeError) as e:
        solve_recipe(box(10, 5, 4), "SRZ", time_limit_s=0.0)
    assert e.value.code == "timeout"
    assert "ran out of time" in e.value.message


@pytest.mark.parametrize(
    "cells, fragment",
    [
        ([(0, 0, -1), (1, 0, 0), (2, 0, 0), (3, 0, 0)], "below the floor"),
        ([(0, 0, 0)] * 4, "duplicated"),
        ([(0.5, 0, 0)] * 4, "integer"),
        ([], "no cells"),
        ([(0, 0, 0, 0)], "triples"),
        ([(10**7, 0, 0)] * 4, "within"),
    ],
)
def test_invalid_shapes(cells, fragment):
    with pytest.raises(RecipeError) as e:
        solve_recipe(cells, "SRZ")
    assert e.value.code == "invalid" and fragment in e.value.message


def test_a_shape_spread_over_the_whole_range_is_refused_quickly():
    import time

    cells = [
        (-1000, 0, 0),
        (-999, 0, 0),
        (-998, 0, 0),
        (-997, 0, 0),
        (1000, 1000, 0),
        (1000, 1000, 1),
        (1000, 1000, 2),
        (1000, 1000, 3),
    ]
    t0 = time.perf_counter()
    with pytest.raises(RecipeError) as e:
        solve_recipe(cells, "SRZ")
    assert e.value.code == "invalid" and "spans" in e.value.message
    assert time.perf_counter() - t0 < 0.5


@pytest.mark.parametrize("limit", [float("nan"), -1.0, 1e9, "5"])
def test_bad_time_limits(limit):
    with pytest.raises(RecipeError) as e:
        solve_recipe(box(4, 1, 1), "SRZ", time_limit_s=limit)
    assert e.value.code == "invalid" and "time_limit_s" in e.value.message


def test_unknown_type():
    with pytest.raises(RecipeError) as e:
        solve_recipe(box(4, 1, 1), "XYZ")
    assert e.value.code == "invalid" and "SRZ" in e.value.message


def test_a_million_cells_rejected_quickly():
    import time

    cells = [(i % 100, (i // 100) % 100, i // 10000) for i in range(10**6)]
    t0 = time.perf_counter()
    with pytest.raises(RecipeError) as e:
        solve_recipe(cells, "SRZ")
    assert e.value.code == "invalid" and time.perf_counter() - t0 < 0.5


# ------------------------------------------------------------------ checker vs verifier


@pytest.mark.slow
def test_checker_and_verifier_agree_on_arrivals():
    _, cells = load_template("chair")
    recipe = solve_recipe(cells, "SRZ")
    last = len(recipe.seeds) - 1
    agree = {True: 0, False: 0}
    for a in [recipe.seeds[last].arrival, *range(0, 1296, 37)]:
        seeds = list(recipe.seeds)
        seeds[last] = dataclasses.replace(seeds[last], arrival=a)
        r = dataclasses.replace(recipe, seeds=tuple(seeds))
        ok_verifier = verify_seeds("SRZ", r.seeds) == []
        try:
            check_recipe(r, cells)
            ok_checker = True
        except AssertionError:
            ok_checker = False
        assert ok_checker == ok_verifier, a
        agree[ok_checker] += 1
    assert agree[True] and agree[False]  # both outcomes were exercised


# ------------------------------------------------------------------ random blobs


@st.composite
def blobs(draw):
    """A face-connected set of 4n cells grown from the floor."""
    n = 4 * draw(st.integers(1, 8))
    rng = random.Random(draw(st.integers(0, 2**32 - 1)))
    cells = [(0, 0, 0)]
    seen = {(0, 0, 0)}
    faces = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
    while len(cells) < n:
        base = rng.choice(cells)
        f = rng.choice(faces)
        c = (base[0] + f[0], base[1] + f[1], base[2] + f[2])
        if c[2] >= 0 and c not in seen:
            seen.add(c)
            cells.append(c)
    return cells


@pytest.mark.slow
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(blobs(), st.sampled_from(["PAR", "PER", "SRS", "SRZ"]))
def test_random_blobs_get_a_checked_recipe_or_a_reason(cells, type_name):
    try:
        recipe = solve_recipe(cells, type_name, time_limit_s=3.0)
    except RecipeError as e:
        assert e.code in ("type", "timeout"), e.message
        assert e.message
        assert set(e.cells) <= set(cells)
        assert type_name not in e.other_types
        if e.code == "type" and "were found" not in e.message and len(cells) <= 16:
            # the solver says no cover exists at all: brute force must agree
            assert not supported_cover_exists(type_name, cells)
        return
    check_recipe(recipe, cells)


def _overhung(recipe) -> list[tuple[int, int]]:
    """(seed, earlier seed) pairs where the earlier seed has a cell above one of the seed's."""
    placed: dict = {}
    out = []
    for s in recipe.seeds:
        cols = {(c[0], c[1]): c[2] for c in s.cells}
        out += sorted({(s.order, o) for (x, y, z), o in placed.items() if z > cols.get((x, y), z)})
        placed.update({tuple(c): s.order for c in s.cells})
    return out


@pytest.mark.parametrize(
    "name, type_name", [("cube16", "PER"), ("cube16", "SRZ"), ("chair", "SRZ"), ("table", "SRZ")]
)
def test_seeds_are_built_bottom_up(name, type_name):
    # rule 4 of recipes_order: no seed under an overhang of an earlier one (the Table I PER
    # recipe had its seed 3 under seed 2 before the rule)
    recipe = solve_recipe(load_template(name)[1], type_name, time_limit_s=30.0)
    assert _overhung(recipe) == []


@pytest.mark.slow
def test_a_room_of_stools_is_built_bottom_up():
    # eight cube stools 4 cells apart: without rule 4 a seed lying flat under the arm of an L
    # placed before it (seeds 1 and 2 of the first stool), which nobody could fold into
    cells = [
        (cx * 8 + i, cy * 6 + j, k)
        for cx in range(4)
        for cy in range(2)
        for i in range(4)
        for j in range(2)
        for k in range(2)
    ]
    recipe = solve_recipe(cells, "SRZ", time_limit_s=60.0)
    assert _overhung(recipe) == []
