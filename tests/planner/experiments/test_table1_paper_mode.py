"""Table I's paper mode, one small cell: the record says its mode, the same seed gives the same
run, and collisions are pairs (docs/assembly.md, "Paper mode", "Counting collisions")."""

from __future__ import annotations

import pytest

import planner.experiments.table1 as table1

pytestmark = pytest.mark.usefixtures("cloud_tables")

JOB = ("paper", "SRZ", "step", 2)
"""A cell the paper mode assembles in about 170 s of world time (about 2 s)."""


def _without_wall(run: dict) -> dict:
    return {k: v for k, v in run.items() if k != "wall_time_s"}


def test_paper_mode_cell_is_deterministic_and_says_its_mode():
    first = table1.run_one(JOB)
    again = table1.run_one(JOB)
    assert _without_wall(first) == _without_wall(again)
    assert first["mode"] == "paper"
    assert (first["type"], first["strategy"], first["condition"]) == JOB[1:]
    assert first["moves_total"] > 0 and len(first["trace"]) > 0
    assert first["collisions"] == len(first["colliding_pairs"]) <= max(first["bumps"], 0)
    assert all(a < b for a, b in first["colliding_pairs"])


def test_paper_mode_status_is_id_and_foot_and_runs_only_the_papers_strategies():
    from planner.control.paper_mode import PaperController
    from planner.worlds.assemble import assembly_world

    paper = table1.goal_recipe("SRZ")
    world = assembly_world(paper, "greedy", seed=0, controller=PaperController)
    status = world.ctl[0].status(0.0)
    assert status.cells == (status.foot,)
    with pytest.raises(ValueError, match="paper mode runs the paper's strategies"):
        assembly_world(paper, "reserve", seed=0, controller=PaperController)
