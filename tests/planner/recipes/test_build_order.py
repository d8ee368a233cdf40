"""Build orders for assembly: every seed's approach map opens to the floor in its order, another cover where none does."""

from __future__ import annotations

import numpy as np
import pytest

from planner.io.templates import load_template
from planner.recipes.solver import solve_recipe

pytestmark = pytest.mark.usefixtures("cloud_tables")


@pytest.fixture(scope="module")
def cube_recipe():
    _, cells = load_template("cube16")
    return solve_recipe(cells, "SRZ", time_limit_s=30.0)


def test_approach_order_keeps_a_working_order_and_every_map_reaches_the_floor(cube_recipe):
    from planner.navigation.seeds import approach_map
    from planner.recipes.build_order import approach_order, opens_to_floor

    ordered = approach_order(cube_recipe)
    cells = np.array(cube_recipe.cells)
    lo, hi = cells.min(axis=0)[:2], cells.max(axis=0)[:2]
    assert sorted(ordered.cells) == sorted(cube_recipe.cells)
    for k, s in enumerate(ordered.seeds):
        assert s.order == k and s.support < k
        earlier = tuple(c for x in ordered.seeds[:k] for c in x.cells)
        assert opens_to_floor(
            approach_map(ordered.type_name, s.cells, s.foot_face, earlier), lo, hi, s.cells
        )


def _closing_recipe(n: int = 16):
    """A made-up recipe of ``n`` upright seeds on the floor, 3 cells apart in x."""
    from planner.recipes.solver import Recipe, Seed

    seeds = tuple(
        Seed(k, "I", tuple((3 * k, 0, z) for z in range(4)), (0, 0, -1), 0, 0, -1, 0)
        for k in range(n)
    )
    return Recipe("closing", "SRZ", 0.11, seeds)


def test_approach_order_moves_a_closed_in_seed_earlier(monkeypatch):
    # the table's dead-lock (16 seeds, SRZ): seed 6 on the top, walled in by seeds 4 and 5, had
    # an approach map of 28 poses and none on the floor; the depth-first search behind every
    # later seed ran out of its budget and kept the recipe's order, so the closest metamodule
    # walked under the table without reaching the seed and the others stood off for ever
    import planner.recipes.build_order as asm

    recipe = _closing_recipe()
    calls = []

    def fake_map(type_name, cells, foot_face, earlier):
        k = cells[0][0] // 3
        calls.append(k)
        closed = k == 6 and (15, 0, 0) in earlier  # seed 5's foot cell
        return {} if closed else {(0, 0, (-30, 0, 0)): 1}

    monkeypatch.setattr(asm, "approach_map", fake_map)
    ordered = asm.approach_order(recipe)
    order = [s.cells[0][0] // 3 for s in ordered.seeds]
    assert sorted(order) == list(range(16))
    assert order.index(6) < order.index(5)
    assert [s.order for s in ordered.seeds] == list(range(16))
    assert len(calls) <= 2 * 16  # a repair, not a search over orders


_STOOLS_OPEN = {
    (0, ()), (0, (1,)), (0, (1, 2)), (0, (1, 2, 3)), (0, (1, 3)), (0, (2,)), (0, (2, 3)),
    (1, ()), (1, (0,)), (1, (2,)), (1, (2, 3)), (2, ()), (2, (0,)), (2, (0, 1)), (2, (0, 3)),
    (2, (1,)), (3, (0,)), (3, (0, 1)), (3, (0, 2)), (3, (1,)), (3, (2,)),
}  # fmt: skip


def test_approach_order_regroups_seeds_that_close_each_other_in(monkeypatch):
    # the room of two stools dead-locked at seed 3: after 0 1 2 it was closed in, moving it
    # earlier closed in seed 2, and the repairs undid each other; the stool's seeds are now
    # placed anew in an order found by a small search
    import planner.recipes.build_order as asm

    cells = [
        (cx * 8 + i, j, k) for cx in range(2) for i in range(4) for j in range(2) for k in range(2)
    ]
    recipe = solve_recipe(cells, "SRZ", time_limit_s=30.0)
    owner = {tuple(c): s.order for s in recipe.seeds for c in s.cells}

    def fake_map(type_name, cells, foot_face, earlier):
        k = owner[tuple(cells[0])]
        placed = tuple(sorted({owner[tuple(c)] for c in earlier}))
        far_stool = k >= 4 and set(range(4)) <= set(placed)
        return {(0, 0, (-30, 0, 0)): 1} if (k, placed) in _STOOLS_OPEN or far_stool else {}

    monkeypatch.setattr(asm, "approach_map", fake_map)
    ordered = asm.approach_order(recipe)
    order = [owner[tuple(s.cells[0])] for s in ordered.seeds]
    assert order[:4] in ([2, 3, 1, 0], [3, 2, 1, 0])
    for i, k in enumerate(order[:4]):
        assert (k, tuple(sorted(order[:i]))) in _STOOLS_OPEN


def test_disassembly_finds_the_one_order_in_which_every_map_opens(monkeypatch):
    # seed k is closed in once seed k - 1 is in place: only the reverse of the recipe's order
    # works
    import planner.recipes.build_order as ao

    recipe = _closing_recipe(6)

    def fake_map(type_name, cells, foot_face, earlier):
        k = cells[0][0] // 3
        placed = {c[0] // 3 for c in earlier}
        return {} if k - 1 in placed else {(0, 0, (-30, 0, 0)): 1}

    monkeypatch.setattr(ao, "approach_map", fake_map)
    found = ao.disassembly_order(recipe)
    assert found.order == (5, 4, 3, 2, 1, 0)
    assert found.lookups <= 6 * 7 // 2  # greedy: each step tries the seeds left once
    ordered = ao.approach_order(recipe)
    assert [s.cells[0][0] // 3 for s in ordered.seeds] == [5, 4, 3, 2, 1, 0]


def test_disassembly_keeps_a_working_order_and_reports_where_it_sticks(monkeypatch):
    import planner.recipes.build_order as ao

    recipe = _closing_recipe(5)
    monkeypatch.setattr(ao, "approach_map", lambda *a: {(0, 0, (-30, 0, 0)): 1})
    assert ao.disassembly_order(recipe).order == (0, 1, 2, 3, 4)
    # seed 3 never opens: the others are taken away around it, and it is left closed in
    monkeypatch.setattr(
        ao,
        "approach_map",
        lambda t, cells, f, e: {} if cells[0][0] == 9 else {(0, 0, (-30, 0, 0)): 1},
    )
    stuck = ao.disassembly_order(recipe)
    assert stuck.order is None and stuck.closed == (3,) and stuck.left == (3,)


def test_assembly_recipe_changes_the_cover_around_a_seed_that_is_always_closed_in(monkeypatch):
    # the sofa's case in small: one placement of the cube's first recipe can never be approached
    # (a fake map), whatever the order; assembly_recipe must find a cover without it in which
    # every seed opens in order
    import planner.recipes.build_order as ao
    from planner.recipes.for_assembly import assembly_recipe

    _, cells = load_template("cube16")
    first = solve_recipe(cells, "SRZ", time_limit_s=30.0)
    bad = set(first.seeds[-1].cells)
    calls = []

    def fake_map(type_name, seed_cells, foot_face, earlier):
        calls.append(seed_cells)
        return {} if set(seed_cells) == bad else {(0, 0, (-30, 0, 0)): 1}

    monkeypatch.setattr(ao, "approach_map", fake_map)
    notes = []
    got = assembly_recipe(cells, "SRZ", progress=lambda k, m: notes.append(k))
    assert sorted(got.cells) == sorted(first.cells)
    assert all(set(s.cells) != bad for s in got.seeds)
    assert len(notes) >= 2 and notes[0] == 0
    for k, s in enumerate(got.seeds):
        assert s.order == k and s.support < k


def test_assembly_recipe_says_which_seeds_are_closed_in_when_it_gives_up(monkeypatch):
    import planner.recipes.build_order as ao
    from planner.recipes.errors import RecipeError
    from planner.recipes.for_assembly import assembly_recipe

    _, cells = load_template("cube16")
    monkeypatch.setattr(ao, "approach_map", lambda *a: {})  # nothing ever opens
    with pytest.raises(RecipeError, match="reached from the floor") as err:
        assembly_recipe(cells, "SRZ", max_covers=3)
    assert err.value.code == "assembly" and err.value.cells


def test_a_reordered_recipe_gets_arrivals_valid_in_its_new_order(cube_recipe, tmp_path):
    # the sofa's recipe from `roombots recipe --for-assembly` failed the import check: the
    # solver's arrival of seed 2 rested its head on a cell placed later in the new order
    from planner.io.formats import load_recipe_file, recipe_to_json, save_json_file
    from planner.recipes.build_order import reordered
    from planner.recipes.verify import verify_seeds

    order = (0, 2, 1, 3)
    moved = reordered(cube_recipe, order)
    assert [s.cells for s in moved.seeds] == [cube_recipe.seeds[k].cells for k in order]
    assert verify_seeds("SRZ", moved.seeds) == []
    # renumbered only, the solver's arrivals are wrong for this order
    import dataclasses

    new = {old: i for i, old in enumerate(order)}
    naive = [
        dataclasses.replace(s, order=i, support=new[s.support] if s.support >= 0 else -1)
        for i, s in enumerate(cube_recipe.seeds[k] for k in order)
    ]
    assert "arrival" in verify_seeds("SRZ", naive)[0].field
    path = tmp_path / "moved.json"
    save_json_file(path, recipe_to_json(moved))
    assert load_recipe_file(path).seeds == moved.seeds
