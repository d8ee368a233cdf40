"""Ours: a metamodule without priority keeps out of the way, at a stand-off."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from planner.control import (
    ControllerParams,
    Move,
    Status,
    cell_tuples,
    fold_cloud,
)
from planner.navigation.moves import MetamoduleState
from planner.recipes.solver import solve_recipe
from planner.worlds.assemble import run_assembly
from tests.rooms import stool_row


def _leader() -> Status:
    return Status(0, 0.0, (-2, 0, 0), tuple((-2, 0, z) for z in range(4)), 0.0)


def test_a_metamodule_without_priority_steps_out_of_the_active_seed(cube_recipe, controller):
    # the table's dead-lock at seed 7 (seed 41): metamodule 1 lost priority while its body
    # was in the seed's cells (hanging under the top, 1.4 cells from the seed's foot); without
    # priority it could only step out to 4 cells or more, it had no such step and stood off
    # there for 300 s, walling in the one with priority
    seed = cube_recipe.seeds[0]
    fold_in = set(cell_tuples(seed.cells)) | set(cell_tuples(fold_cloud("SRZ", seed)))
    state = MetamoduleState("SRZ", 1210, 1, 7, (3, 2, 0))
    assert set(cell_tuples(state.cells())) & fold_in
    ctl = controller(state, [_leader()])
    decision, _ = ctl.decide(0.5)
    assert ctl.strategy.priority.rank(ctl.neighbours(0.5)) == 1
    assert isinstance(decision, Move), decision
    assert not set(cell_tuples(decision.after.cells())) & fold_in


def test_a_metamodule_without_priority_inside_the_stand_off_steps_farther_out(
    cube_recipe, controller
):
    # the table's seed 7 (seed 9): metamodule 3 handed priority over while hanging under the
    # top 1 cell below the seed, outside the seed's cells but with no step out to the 4-cell
    # stand-off, and waited there for 180 s while the others could not get in. With no step
    # to the stand-off it takes the step that lands farthest out.
    seed = cube_recipe.seeds[0]
    ctl = controller(MetamoduleState("SRZ", 371, 0, 11, (3, 2, 0)), [_leader()])
    here = ctl.knowledge.seed_distance(0)
    assert here < ctl.params.standoff_cells
    decision, _ = ctl.decide(0.5)
    assert ctl.strategy.priority.rank(ctl.neighbours(0.5)) == 1
    assert isinstance(decision, Move), decision
    assert np.linalg.norm(np.subtract(decision.after.cell, seed.foot)) > here


@pytest.mark.slow
def test_the_stand_off_memo_changes_nothing():
    # oracle: the stand-off decisions skipped because their inputs repeat give the same run as
    # recomputing every one of them
    recipe = solve_recipe(stool_row(2), "SRZ", time_limit_s=30.0)
    fast = run_assembly(recipe, "reserve", seed=1)
    slow = dataclasses.replace(ControllerParams(), standoff_memo=False)
    slower = run_assembly(recipe, "reserve", seed=1, params=slow)
    assert [t.as_json() for t in fast.trace] == [t.as_json() for t in slower.trace]
