"""The obstacles file: its schema, the golden file, and the reader agreeing with both."""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest

from planner.floor_nav import NavError, load_obstacles, obstacles_from_json, obstacles_to_json

ROOT = Path(__file__).resolve().parents[3]
SCHEMA = json.loads((ROOT / "planner" / "io" / "schemas" / "obstacles.schema.json").read_text())
GOLDEN = ROOT / "tests" / "golden" / "obstacles_v1.json"


def test_the_schema_is_a_json_schema_and_the_golden_file_meets_it():
    jsonschema.Draft202012Validator.check_schema(SCHEMA)
    data = json.loads(GOLDEN.read_text())
    jsonschema.validate(data, SCHEMA)
    obs = load_obstacles(GOLDEN)
    assert len(obs.boxes) == 2 and obs.boxes[1].height == 0.3  # the default height
    again = obstacles_to_json(obs)
    jsonschema.validate(again, SCHEMA)
    assert obstacles_from_json(again) == obs


@pytest.mark.parametrize(
    "change",
    [
        {"version": 2},
        {"bounds_m": [0, 0, 1]},
        {"boxes": [{"min_m": [0, 0]}]},
        {"boxes": [{"min_m": [0, 0], "max_m": [1, 1], "height_m": 5}]},
        {"colour": "red"},
    ],
)
def test_what_the_schema_refuses_the_reader_refuses(change):
    data = {**json.loads(GOLDEN.read_text()), **change}
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, SCHEMA)
    with pytest.raises(NavError):
        obstacles_from_json(data)
