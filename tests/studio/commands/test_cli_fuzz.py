"""The command line's file inputs fuzzed: a gait file for `replay`, a shape and a recipe file for
`recipe`, a recipe and a start file for `assemble`, a recipe for `loadtest`, each a real one with one value poisoned
(tests/api_fuzz.py: NaN, surrogates, deep nesting, huge arrays, wrong types, keys added or
removed). Every run ends with exit 0 or 2, never an exception, the refusals in one line, and
within its time bound."""

from __future__ import annotations

import contextlib
import io
import json
import tempfile
import time
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from studio.cli import main
from tests import api_fuzz
from tests.studio.commands.test_cli_inputs import GAIT

pytestmark = pytest.mark.usefixtures("cloud_tables")

EXAMPLES = 120
BOUND_S = 30.0
"""Longest any one run may take (a valid start file runs a cube16 assembly: about a second)."""


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """Real files to poison: {command: (argv with FILE for the poisoned one, the document)}."""
    root = tmp_path_factory.mktemp("cli-fuzz")
    recipe = root / "cube16.json"
    assert main(["recipe", "--template", "cube16", "--type", "SRZ", "-o", str(recipe)]) == 0
    from planner.io.formats import load_recipe_file
    from planner.worlds.starts import default_starts

    r = load_recipe_file(recipe)
    feet = [{"foot": list(m.cell)} for m in default_starts(r, len(r.seeds))]
    start = {"format": "roombots-start", "version": 1, "metamodules": feet}
    shape = {"format": "roombots-shape", "version": 1, "name": "bar", "cells": []}
    shape["cells"] = [[i, 0, 0] for i in range(8)]
    return {
        "replay": (["replay", "FILE", "--threads", "1"], GAIT),
        "recipe": (["recipe", "FILE", "--type", "SRZ", "--time-limit", "5"], shape),
        "check": (["recipe", "--check", "FILE"], json.loads(recipe.read_text())),
        "assemble": (["assemble", str(recipe), "--start", "FILE"], start),
        "loadtest": (["loadtest", "FILE", "--load", "table"], json.loads(recipe.read_text())),
    }


@pytest.mark.slow
def test_poisoned_files_exit_0_or_2_in_one_line(inputs):
    codes: dict[int, int] = {}

    @settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None)
    @given(st.sampled_from(sorted(inputs)), st.data())
    def one(command, data):
        argv, doc = inputs[command]
        _, bad = data.draw(api_fuzz.poisoned(doc))
        with tempfile.TemporaryDirectory() as tmp:
            path = Path(tmp) / "input.json"
            path.write_bytes(api_fuzz.to_json(bad))
            err = io.StringIO()
            t0 = time.monotonic()
            with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
                try:
                    code = main([str(path) if a == "FILE" else a for a in argv])
                except SystemExit as exc:
                    code = exc.code
            took = time.monotonic() - t0
        codes[code] = codes.get(code, 0) + 1
        assert code in (0, 2), (command, code, err.getvalue()[-500:])
        assert took < BOUND_S, (command, took)
        if code == 2:
            lines = [ln for ln in err.getvalue().splitlines() if "error" in ln]
            assert len(lines) == 1 and "Traceback" not in err.getvalue(), err.getvalue()[-500:]

    one()
    assert codes.get(2, 0) > EXAMPLES / 2, codes
