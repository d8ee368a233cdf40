"""Build plans: the schema, the golden file, replay to the recipe's cells, and a broken plan."""

from __future__ import annotations

import copy
import json
import pathlib

import jsonschema
import pytest

from planner.io.formats import FormatError, load_recipe_file
from planner.io.plan_format import replay_plan
from planner.worlds.build_plan import build_plan

pytestmark = pytest.mark.usefixtures("cloud_tables")

ROOT = pathlib.Path(__file__).resolve().parents[3]
SCHEMA = json.loads((ROOT / "planner" / "io" / "schemas" / "plan.schema.json").read_text())
GOLDEN_RECIPE = ROOT / "tests" / "golden" / "traces" / "recipe-cube16-PER.json"
GOLDEN_PLAN = ROOT / "tests" / "golden" / "plan_v1.json"

# Regenerate the golden plan (only after a change meant to alter the assembly, as the golden
# traces):  build_plan(load_recipe_file(GOLDEN_RECIPE), "reserve", 0)[1] written with
# studio.core.exports.plan_json_bytes to tests/golden/plan_v1.json


def _cells(recipe):
    return sorted([int(v) for v in c] for c in recipe.cells)


def test_the_schema_is_a_valid_json_schema():
    jsonschema.Draft202012Validator.check_schema(SCHEMA)


def test_golden_plan_validates_and_replays_to_the_recipe():
    golden = json.loads(GOLDEN_PLAN.read_text())
    jsonschema.validate(golden, SCHEMA)
    assert replay_plan(golden) == _cells(load_recipe_file(GOLDEN_RECIPE))


def test_the_plan_of_the_golden_recipe_is_the_golden_file():
    _, plan = build_plan(load_recipe_file(GOLDEN_RECIPE), "reserve", 0)
    assert json.loads(json.dumps(plan)) == json.loads(GOLDEN_PLAN.read_text())


@pytest.mark.parametrize("name", ["recipe-cube16-SRZ", "recipe-stool-SRS", "recipe-chair-SRZ"])
def test_a_plan_replays_to_its_recipes_cells(name):
    recipe = load_recipe_file(ROOT / "tests" / "golden" / "traces" / f"{name}.json")
    built, plan = build_plan(recipe, "reserve", 1)
    jsonschema.validate(plan, SCHEMA)
    assert replay_plan(plan) == _cells(recipe)
    assert sorted(mm["seed"] for mm in plan["metamodules"]) == list(range(len(built.seeds)))
    assert plan["moves_total"] == sum(len(mm["moves"]) for mm in plan["metamodules"])


def test_a_move_that_does_not_start_where_its_metamodule_stands_is_refused():
    plan = json.loads(GOLDEN_PLAN.read_text())
    broken = copy.deepcopy(plan)
    mm = next(m for m in broken["metamodules"] if len(m["moves"]) > 2)
    mm["moves"][1]["cells_before"] = mm["start_cells"]
    mm["moves"][0]["cells_after"] = [[c[0], c[1], c[2] + 5] for c in mm["moves"][0]["cells_after"]]
    with pytest.raises(FormatError, match=r"moves\[1\]"):
        replay_plan(broken)
    wrong_seed = copy.deepcopy(plan)
    wrong_seed["metamodules"][0]["seed"] = (wrong_seed["metamodules"][0]["seed"] + 1) % len(
        wrong_seed["seeds"]
    )
    with pytest.raises(FormatError, match="does not end in seed"):
        replay_plan(wrong_seed)
