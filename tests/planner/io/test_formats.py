"""Shape and recipe files: golden files, round trips, schemas, malformed and hostile input."""

from __future__ import annotations

import copy
import dataclasses
import json
import pathlib
import time

import jsonschema
import pytest

from planner.io.formats import (
    FormatError,
    dump_json,
    load_json_file,
    load_recipe_file,
    load_shape_file,
    loads,
    recipe_from_json,
    recipe_to_json,
    shape_from_json,
    shape_to_json,
)
from planner.io.templates import list_templates, load_template
from planner.recipes.solver import solve_recipe

pytestmark = pytest.mark.usefixtures("cloud_tables")

ROOT = pathlib.Path(__file__).resolve().parents[3]
GOLDEN = ROOT / "tests" / "golden"
SCHEMAS = ROOT / "planner" / "io" / "schemas"
# Regenerate the golden recipe (only when the solver is meant to change its answer):
#   r = solve_recipe(load_template("cube16")[1], "SRZ", name="cube16")
#   save_json_file("tests/golden/recipe_v1.json",
#                  recipe_to_json(dataclasses.replace(r, solve_time_s=0.0)))


def schema(name):
    return json.loads((SCHEMAS / f"{name}.schema.json").read_text())


@pytest.fixture(scope="module")
def golden_recipe():
    return json.loads((GOLDEN / "recipe_v1.json").read_text())


# ------------------------------------------------------------------ golden files and schemas


def test_schemas_are_valid_json_schemas():
    for name in ("shape", "recipe"):
        jsonschema.Draft202012Validator.check_schema(schema(name))


def test_golden_shape_loads_and_round_trips():
    text = (GOLDEN / "shape_v1.json").read_text()
    obj = json.loads(text)
    jsonschema.validate(obj, schema("shape"))
    name, cells = load_shape_file(GOLDEN / "shape_v1.json")
    assert name == "step" and len(cells) == 8 and cells[0] == (0, 0, 0)
    again = shape_to_json(name, cells, obj["description"])
    assert again == obj
    assert dump_json(again) == text


def test_golden_recipe_loads_and_round_trips(golden_recipe):
    jsonschema.validate(golden_recipe, schema("recipe"))
    recipe = load_recipe_file(GOLDEN / "recipe_v1.json")
    assert recipe.name == "cube16" and recipe.type_name == "SRZ" and len(recipe.seeds) == 4
    assert recipe_to_json(recipe) == golden_recipe
    assert dump_json(recipe_to_json(recipe)) == (GOLDEN / "recipe_v1.json").read_text()


def test_solver_still_gives_the_golden_recipe(golden_recipe):
    _, cells = load_template("cube16")
    r = solve_recipe(cells, "SRZ", name="cube16")
    assert recipe_to_json(dataclasses.replace(r, solve_time_s=0.0)) == golden_recipe


def test_templates_match_the_shape_schema():
    for name in list_templates():
        obj = load_json_file(ROOT / "web_assets" / "templates" / f"{name}.json")
        jsonschema.validate(obj, schema("shape"))
        assert shape_from_json(obj)[0] == name


def test_export_import_round_trip_of_solved_recipes():
    for name in ("chair", "table"):
        _, cells = load_template(name)
        r = solve_recipe(cells, "SRZ", name=name)
        obj = json.loads(dump_json(recipe_to_json(r)))
        jsonschema.validate(obj, schema("recipe"))
        assert recipe_from_json(obj, cells) == r


def test_shape_round_trip_keeps_order():
    cells = [(3, 1, 0), (0, 0, 0), (-2, 5, 7)]
    assert shape_from_json(json.loads(json.dumps(shape_to_json("x", cells)))) == ("x", cells)


# ------------------------------------------------------------------ malformed shapes


def shape_obj(**kw):
    obj = {"format": "roombots-shape", "version": 1, "name": "s", "cells": [[0, 0, 0]]}
    obj.update(kw)
    return obj


@pytest.mark.parametrize(
    "obj, field, fragment",
    [
        ([], "", "JSON object"),
        (shape_obj(format="roombots-recipe"), "format", "roombots-shape"),
        (shape_obj(version=2), "version", "not supported"),
        (shape_obj(version="1"), "version", "not supported"),
        (shape_obj(version=True), "version", "not supported"),
        (shape_obj(name=7), "name", "string"),
        (shape_obj(name="x" * 5000), "name", "1 to 200"),
        (shape_obj(cells="0,0,0"), "cells", "list"),
        (shape_obj(cells=[]), "cells", "entries"),
        (shape_obj(cells=[[0, 0]]), "cells[0]", "3 entries"),
        (shape_obj(cells=[[0, 0, "1"]]), "cells[0][2]", "integer"),
        (shape_obj(cells=[[0, 0, 1.0]]), "cells[0][2]", "integer"),
        (shape_obj(cells=[[True, 0, 0]]), "cells[0][0]", "integer"),
        (shape_obj(cells=[[10**30, 0, 0]]), "cells[0][0]", "between"),
        (shape_obj(cells=[[0, 0, -1]]), "cells[0][2]", "between 0"),
        (shape_obj(cells=[[0, 0, 0], [1, 0, 0], [0, 0, 0]]), "cells[2]", "twice"),
        (shape_obj(colour="red"), "colour", "not a known field"),
        ({k: v for k, v in shape_obj().items() if k != "cells"}, "cells", "missing"),
    ],
)
def test_bad_shapes_are_rejected_naming_the_field(obj, field, fragment):
    with pytest.raises(FormatError) as e:
        shape_from_json(obj)
    assert e.value.field == field
    assert fragment in str(e.value)
    # the schema agrees, except that JSON Schema counts 1.0 as an integer and the loader does not
    if obj != [] and "1.0" not in json.dumps(obj):
        assert jsonschema.Draft202012Validator(schema("shape")).is_valid(obj) is False


def test_a_million_cells_rejected_quickly(tmp_path):
    obj = shape_obj(cells=[[0, 0, 0]] * 10**6)
    t0 = time.perf_counter()
    with pytest.raises(FormatError) as e:
        shape_from_json(obj)
    assert e.value.field == "cells" and "entries" in str(e.value)
    assert time.perf_counter() - t0 < 0.1
    path = tmp_path / "huge.json"
    path.write_text(
        '{"format": "roombots-shape", "version": 1, "name": "s", "cells": ['
        + ",".join(["[1, 2, 3]"] * 10**6)
        + "]}"
    )
    t0 = time.perf_counter()
    with pytest.raises(FormatError) as e:
        load_shape_file(path)
    assert "bytes" in str(e.value)
    assert time.perf_counter() - t0 < 0.1


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("{", "not valid JSON"),
        ('{"format": NaN}', "not acceptable"),
        ('{"a": Infinity}', "not acceptable"),
        ("[" * 100000 + "]" * 100000, "not acceptable"),
        ('{"n": ' + "9" * 5000 + "}", "not acceptable"),
    ],
)
def test_hostile_json_text(text, fragment):
    t0 = time.perf_counter()
    with pytest.raises(FormatError) as e:
        loads(text)
    assert fragment in str(e.value)
    assert time.perf_counter() - t0 < 0.5


def test_unreadable_files(tmp_path):
    with pytest.raises(FormatError, match="cannot read"):
        load_json_file(tmp_path / "missing.json")
    bad = tmp_path / "bad.json"
    bad.write_bytes(b"\xff\xfe{}")
    with pytest.raises(FormatError, match="cannot read"):
        load_json_file(bad)


# ------------------------------------------------------------------ malformed recipes


def edit(obj, fn):
    o = copy.deepcopy(obj)
    fn(o)
    return o


def set_seed(n, key, value):
    def fn(o):
        o["seeds"][n][key] = value

    return fn


BAD_RECIPES = [
    (lambda o: o.update(pitch_m=0.1), "pitch_m", None, "0.11"),
    (lambda o: o.update(pitch_m="0.11"), "pitch_m", None, "number"),
    (lambda o: o.update(type="XYZ"), "type", None, "SRZ"),
    (lambda o: o.update(seeds=[]), "seeds", None, "entries"),
    (lambda o: o.update(solve_time_s=-1), "solve_time_s", None, ">= 0"),
    (lambda o: o.pop("type"), "type", None, "missing"),
    (lambda o: o["seeds"][1].pop("cells"), "seeds[1].cells", 1, "missing"),
    (lambda o: o["seeds"][1].update(extra=1), "seeds[1].extra", 1, "not a known"),
    (set_seed(2, "order", 5), "seeds[2].order", 2, "build order"),
    (set_seed(1, "shape", "Q"), "seeds[1].shape", 1, "one of"),
    (set_seed(1, "cells", [[0, 0, 0]] * 3), "seeds[1].cells", 1, "4 entries"),
    (set_seed(1, "foot_face", [1, 1, 0]), "seeds[1].foot_face", 1, "unit axis"),
    (set_seed(1, "config", 1296), "seeds[1].config", 1, "between"),
    (set_seed(1, "foot_rot", -1), "seeds[1].foot_rot", 1, "between"),
    (set_seed(0, "support", 2), "seeds[0].support", 0, "between -1 and -1"),
    (set_seed(1, "arrival", False), "seeds[1].arrival", 1, "integer"),
    (
        set_seed(3, "cells", [[9, 9, 0], [9, 9, 1], [9, 9, 2], [9, 9, 3]]),
        "seeds[3].cells",
        3,
        "not configuration",
    ),
    (set_seed(3, "shape", "I"), "seeds[3].shape", 3, "configuration"),
    (set_seed(3, "foot_face", [0, 0, 1]), "seeds[3].foot_face", 3, "should be"),
    (set_seed(3, "support", -1), "seeds[3].support", 3, "not on it"),
    (set_seed(3, "support", 1), "seeds[3].support", 3, "rests on seed 2, not on seed 1"),
    (set_seed(3, "support", -1.5), "seeds[3].support", 3, "integer"),
]


@pytest.mark.parametrize("fn, field, seed, fragment", BAD_RECIPES)
def test_bad_recipes_are_rejected_naming_field_and_seed(golden_recipe, fn, field, seed, fragment):
    bad = edit(golden_recipe, fn)
    with pytest.raises(FormatError) as e:
        recipe_from_json(bad)
    assert e.value.field == field, str(e.value)
    assert e.value.seed == seed
    assert fragment in str(e.value)


def test_overlapping_seeds_are_rejected(golden_recipe):
    bad = edit(golden_recipe, lambda o: o["seeds"].append(dict(o["seeds"][0], order=4)))
    with pytest.raises(FormatError) as e:
        recipe_from_json(bad)
    assert e.value.seed == 4 and "also in seed 0" in str(e.value)


def test_unbuildable_order_is_rejected(golden_recipe):
    # seed 0 (on the floor) swapped with a seed resting on it: a support before its seed
    _, cells = load_template("chair")
    obj = recipe_to_json(solve_recipe(cells, "SRZ"))
    k = next(n for n, s in enumerate(obj["seeds"]) if s["support"] >= 0)
    seeds = obj["seeds"]
    sup = seeds[k]["support"]
    seeds[k], seeds[sup] = seeds[sup], seeds[k]
    for n, s in enumerate(seeds):
        s["order"] = n
    with pytest.raises(FormatError) as e:
        recipe_from_json(obj)
    assert e.value.field.startswith(f"seeds[{sup}]") and e.value.seed == sup


def test_arrival_that_crosses_earlier_seeds_is_rejected():
    import numpy as np

    from planner.recipes.arrivals import bits, seed_arrivals
    from planner.recipes.placements import CellIndex

    _, cells = load_template("chair")
    recipe = solve_recipe(cells, "SRZ")
    obj = recipe_to_json(recipe)
    last = recipe.seeds[-1]
    index = CellIndex(np.array(sorted(cells)))
    own = index.lookup(np.array(last.cells))
    arr = seed_arrivals("SRZ", np.array(last.foot), last.foot_rot, last.config, own, index)
    earlier = bits(index.lookup(np.array([c for s in recipe.seeds[:-1] for c in s.cells])))
    crossing = [a for a, b in zip(arr.config, arr.blocked, strict=True) if b & earlier]
    assert crossing, "the chair's last seed has no arrival that crosses earlier seeds"
    n = len(recipe.seeds) - 1
    with pytest.raises(FormatError) as e:
        recipe_from_json(edit(obj, set_seed(n, "arrival", crossing[0])))
    assert e.value.field == f"seeds[{n}].arrival" and e.value.seed == n
    assert "crosses earlier seeds" in str(e.value)


def test_seeds_spread_far_apart_are_refused_quickly(golden_recipe):
    def move_far(o):
        seed = o["seeds"][3]
        seed["cells"] = [[c[0] + 900, c[1] - 900, c[2]] for c in seed["cells"]]

    recipe_from_json(golden_recipe)  # load the tables first: the refusal is what is timed
    t0 = time.perf_counter()
    with pytest.raises(FormatError) as e:
        recipe_from_json(edit(golden_recipe, move_far))
    assert e.value.field == "seeds" and "span" in str(e.value)
    assert time.perf_counter() - t0 < 0.5


def test_recipe_must_cover_the_given_shape(golden_recipe):
    _, cells = load_template("cube16")
    recipe_from_json(golden_recipe, cells)
    with pytest.raises(FormatError, match="no seed covers"):
        recipe_from_json(golden_recipe, cells + [(9, 9, 0)])


@pytest.mark.parametrize("name", ["\ud800", "a\u202eb", "bell\x07", "esc\x1b[2J", "two\nlines"])
def test_names_must_be_printable_text(name):
    obj = {"format": "roombots-shape", "version": 1, "name": name, "cells": [[0, 0, 0]]}
    with pytest.raises(FormatError, match="printable"):
        shape_from_json(obj)
    described = {**obj, "name": "ok", "description": "two\nlines\tand a tab"}
    assert shape_from_json(described).name == "ok"
