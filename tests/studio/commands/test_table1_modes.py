"""roombots table1 --mode: the modes not re-run keep their runs from the folder's table1.json."""

from __future__ import annotations

import json

import pytest

from studio.cli import UsageError
from studio.commands.table1 import kept_runs


def test_other_modes_are_kept_and_runs_from_before_the_modes_are_not(tmp_path):
    path = tmp_path / "table1.json"
    runs = [{"mode": "paper", "k": 1}, {"mode": "augmented", "k": 2}, {"k": 3}]
    path.write_text(json.dumps(runs))
    assert kept_runs(path, ("paper",)) == [{"mode": "augmented", "k": 2}]
    assert kept_runs(path, ("augmented", "ours")) == [{"mode": "paper", "k": 1}]
    assert kept_runs(tmp_path / "absent.json", ("paper",)) == []


def test_a_folder_with_something_else_in_table1_json_is_refused(tmp_path):
    path = tmp_path / "table1.json"
    path.write_text("{not json")
    with pytest.raises(UsageError, match="is not a table1.json"):
        kept_runs(path, ("paper",))
    path.write_text(json.dumps({"runs": []}))
    with pytest.raises(UsageError, match="not a list of runs"):
        kept_runs(path, ("paper",))
