"""Runs that once ended in a livelock of the living (docs/assembly.md, "Dead ends found
without the neighbours" and "Revisits up on a structure, off the map"): each now finishes."""

from __future__ import annotations

import numpy as np
import pytest

from planner.adaptive import run_pieces, run_reshape
from planner.io.templates import load_template
from planner.recipes.for_assembly import assembly_recipe
from planner.worlds.starts import default_starts, rows_beside


def _chair():
    return assembly_recipe(load_template("chair").cells, "SRZ", name="chair")


@pytest.mark.slow
def test_a_pose_dead_in_three_configurations_is_left_for_good():
    """Chair with two faults, seed 96: a metamodule 3 map steps from seed 9 flipped between
    the two ends of the same cells, a new configuration each time, until the no-progress stop."""
    chair = _chair()
    r = run_pieces([chair], ["chair"], default_starts(chair, 12), "reserve", 96, 2).to_json()
    assert r["success"], r["failures"]["why"]


@pytest.mark.slow
def test_a_metamodule_on_a_structure_off_the_map_does_not_flip_for_ever():
    """chair -> table, seed 73: a metamodule on the table top's edge, off its seed's map, flipped
    between two poses of the same cells under the force alone."""
    chair = _chair()
    table = [tuple(c) for c in load_template("table").cells]
    pool = rows_beside(np.array(list(chair.cells) + table), "SRZ", 2 * (10 + 16) + 8)
    r = run_reshape(chair, table, pool, seed=73, baseline=False).to_json()
    assert r["success"] and r["collisions"] == 0, r["deadlock"]
