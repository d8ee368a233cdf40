"""Fix suggestions: the edit is small, and the edited shape gets a recipe of the suggested type."""

from __future__ import annotations

import json

import numpy as np
import pytest

from planner.io.formats import save_json_file, shape_to_json
from planner.recipes.errors import RecipeError
from planner.recipes.solver import solve_recipe
from planner.recipes.suggest import ring_cells, suggest_fix
from studio.cli import main

pytestmark = pytest.mark.usefixtures("cloud_tables")

BAR5 = [(i, 0, 0) for i in range(5)]
PLATE = [(i, j, 0) for i in range(3) for j in range(3)]
CROSS = [(1, 1, 0), (0, 1, 0), (2, 1, 0), (1, 0, 0), (1, 2, 0), (1, 1, 1), (1, 1, 2), (1, 1, 3)]


def _edited(cells, found):
    out = set(map(tuple, cells)) - set(found.remove)
    assert not out & set(found.add) and set(found.remove) <= set(map(tuple, cells))
    return sorted(out | set(found.add))


@pytest.mark.parametrize(("cells", "most"), [(BAR5, 1), (PLATE, 1), (CROSS, 4)])
def test_an_unbuildable_shape_gets_a_small_edit_that_a_type_builds(cells, most):
    for t in ("PAR", "PER", "SRS", "SRZ"):
        with pytest.raises(RecipeError):
            solve_recipe(cells, t, 2.0)
    found = suggest_fix(cells, 10.0)
    assert found is not None and 1 <= found.size <= most
    solve_recipe(_edited(cells, found), found.type_name, 5.0)  # the oracle: no RecipeError


def test_a_buildable_shape_needs_no_edit():
    found = suggest_fix([(i, 0, 0) for i in range(4)], 5.0)
    assert found is not None and found.size == 0


def test_the_ring_is_around_the_shape_and_above_the_floor():
    ring = ring_cells(np.array(BAR5), 1)
    assert len(ring) == 5 * 2 + 2 + 5  # both sides, both ends, on top; none below k = 0
    assert (ring[:, 2] >= 0).all()


def test_the_cli_json_has_type_add_remove_and_the_edit_gets_a_recipe(tmp_path, capsys):
    shape = tmp_path / "plate.json"
    save_json_file(shape, shape_to_json("plate", PLATE))
    assert main(["recipe", str(shape), "--suggest", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["ok"] and set(out) >= {"type", "add", "remove"}
    fixed = sorted(
        (set(PLATE) - {tuple(c) for c in out["remove"]}) | {tuple(c) for c in out["add"]}
    )
    save_json_file(tmp_path / "fixed.json", shape_to_json("fixed", fixed))
    assert main(["recipe", str(tmp_path / "fixed.json"), "--type", out["type"]]) == 0
    assert main(["recipe", str(shape), "--suggest", "--max-edits", "0"]) == 2
    assert "--max-edits" in capsys.readouterr().err


RING_TABLE = [(i, j, k) for i in (0, 3) for j in (0, 3) for k in range(2)] + [
    (i, j, 2) for i in range(4) for j in range(4) if i in (0, 3) or j in (0, 3)
]
STOOL = [(i, j, k) for i in (0, 2) for j in (0, 2) for k in range(3)] + [
    (i, j, 3) for i in range(3) for j in range(3)
]
SIDE_TABLE = (
    [(1, 1, k) for k in range(3)] + [(0, 1, 0)] + [(i, j, 3) for i in range(3) for j in range(3)]
)


@pytest.mark.slow
@pytest.mark.parametrize("cells", [RING_TABLE, STOOL, SIDE_TABLE], ids=["ring", "stool", "side"])
def test_the_furniture_shapes_that_got_none_get_a_fix_within_10_s(cells):
    for t in ("PAR", "PER", "SRS", "SRZ"):
        with pytest.raises(RecipeError):
            solve_recipe(cells, t, 2.0)
    found = suggest_fix(cells, 10.0)
    assert found is not None and 1 <= found.size <= 6
    solve_recipe(_edited(cells, found), found.type_name, 5.0)
