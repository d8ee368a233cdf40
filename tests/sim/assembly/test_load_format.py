"""Load case files (roombots-load v1): the golden file, the schema, and every bad field named."""

from __future__ import annotations

import copy
import json
import pathlib

import jsonschema
import pytest

from planner.io.formats import FormatError
from sim.assembly.load_format import load_from_json, load_load_file, load_to_json
from sim.assembly.loads import CellForce, LoadCase, PushedPlate, RestingBody, person_load

ROOT = pathlib.Path(__file__).resolve().parents[3]
GOLDEN = ROOT / "tests" / "golden" / "load_v1.json"
SCHEMA = ROOT / "planner" / "io" / "schemas" / "load.schema.json"


@pytest.fixture(scope="module")
def validator():
    schema = json.loads(SCHEMA.read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


@pytest.fixture()
def golden():
    return json.loads(GOLDEN.read_text())


def test_the_golden_load_file_loads_and_round_trips(golden, validator):
    validator.validate(golden)
    case = load_load_file(GOLDEN)
    assert case == LoadCase(
        "golden load",
        forces=(
            CellForce((0, 3, 6), (0.0, 0.0, -49.05)),
            CellForce((1, 0, 3), (0.0, -20.0, -30.0)),
        ),
        bodies=(RestingBody(((1, 1, 3), (1, 2, 3), (2, 1, 3), (2, 2, 3)), 30.0),),
        plates=(PushedPlate(((1, 3, 4), (2, 3, 4), (1, 3, 5), (2, 3, 5)), (0, 1, 0), 5.0),),
    )
    assert load_to_json(case, golden["description"]) == golden
    assert load_from_json(load_to_json(case)) == case


def test_a_builtin_round_trips_through_the_format(validator):
    cells = [(x, y, 0) for x in range(3) for y in range(3)] + [(0, 2, 1), (1, 2, 1), (2, 2, 1)]
    case = person_load(cells)
    obj = load_to_json(case)
    validator.validate(obj)
    assert load_from_json(obj) == case


def _set(obj, path, value):
    cur = obj
    for k in path[:-1]:
        cur = cur[k]
    if value is _DEL:
        del cur[path[-1]]
    else:
        cur[path[-1]] = value


_DEL = object()

BAD = [
    (("format",), "roombots-shape", "format"),
    (("version",), 2, "version"),
    (("name",), "", "name"),
    (("extra",), 1, "extra"),
    (("forces", 0, "cell"), [0, 3], "forces[0].cell"),
    (("forces", 0, "cell", 2), -1, "forces[0].cell[2]"),
    (("forces", 0, "cell", 0), 1.5, "forces[0].cell[0]"),
    (("forces", 0, "force_n", 1), 1e6, "forces[0].force_n[1]"),
    (("forces", 0, "force_n", 1), True, "forces[0].force_n[1]"),
    (("forces", 0, "force_n"), [1, 2], "forces[0].force_n"),
    (("forces", 1, "push"), 3, "forces[1].push"),
    (("bodies", 0, "mass_kg"), 0, "bodies[0].mass_kg"),
    (("bodies", 0, "mass_kg"), -5, "bodies[0].mass_kg"),
    (("bodies", 0, "mass_kg"), _DEL, "bodies[0].mass_kg"),
    (("bodies", 0, "cells", 3), [2, 2, 4], "bodies[0].cells[3][2]"),
    (("bodies", 0, "cells", 3), [1, 1, 3], "bodies[0].cells[3]"),
    (("bodies", 0, "cells"), [], "bodies[0].cells"),
    (("plates", 0, "direction"), [0, 0, 1], "plates[0].direction"),
    (("plates", 0, "direction"), [0, 2, 0], "plates[0].direction"),
    (("plates", 0, "direction"), [0.0, 1.0, 0.0], "plates[0].direction"),
    (("plates", 0, "direction"), "y", "plates[0].direction"),
    (("plates",), {"cells": []}, "plates"),
]


@pytest.mark.parametrize(("path", "value", "field"), BAD)
def test_a_bad_field_is_refused_by_name_and_by_the_schema(golden, validator, path, value, field):
    obj = copy.deepcopy(golden)
    _set(obj, path, value)
    before = copy.deepcopy(obj)
    with pytest.raises(FormatError) as info:
        load_from_json(obj)
    assert info.value.field == field, str(info.value)
    assert str(info.value).startswith(f"{field}: ")
    assert obj == before
    if field not in SCHEMA_CANNOT:
        assert not validator.is_valid(obj)


SCHEMA_CANNOT = {"bodies[0].cells[3][2]", "plates[0].direction"}
"""What only import checks: a body's cells on one level, and a direction of integers (JSON Schema's
enum takes 1.0 for 1); the schema's descriptions say so."""


def test_a_file_with_no_load_is_refused(validator):
    obj = {"format": "roombots-load", "version": 1, "name": "nothing", "forces": []}
    with pytest.raises(FormatError, match="at least one"):
        load_from_json(obj)
    assert not validator.is_valid(obj)


def test_nan_and_unreadable_files_are_refused(tmp_path):
    p = tmp_path / "nan.json"
    p.write_text(
        '{"format": "roombots-load", "version": 1, "name": "n", '
        '"forces": [{"cell": [0, 0, 0], "force_n": [NaN, 0, 0]}]}'
    )
    with pytest.raises(FormatError, match="NaN"):
        load_load_file(p)
    with pytest.raises(FormatError, match="cannot read"):
        load_load_file(tmp_path / "missing.json")
