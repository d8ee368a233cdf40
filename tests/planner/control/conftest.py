"""Controllers of our strategy standing in the cube's lattice world, for the tests of its parts."""

from __future__ import annotations

import numpy as np
import pytest

from planner.control import Controller, SeedFilled, SeedTaken, Status, Wait
from planner.io.templates import load_template
from planner.navigation.moves import MetamoduleState
from planner.recipes.solver import solve_recipe
from planner.worlds.assemble import default_starts, world_grid


@pytest.fixture(scope="module")
def cube_recipe():
    _, cells = load_template("cube16")
    return solve_recipe(cells, "SRZ", time_limit_s=30.0)


def _listening(recipe, state: MetamoduleState, heard=()) -> Controller:
    """A reserve controller past its listening round (its first decision, at 0 s), with
    ``heard`` status messages taken in at 0 s."""
    grid = world_grid(recipe, default_starts(recipe))
    ctl = Controller(1, state, recipe, "reserve", grid, np.random.default_rng(1))
    first, _ = ctl.decide(0.0)
    assert isinstance(first, Wait) and first.reason == "listening for neighbours"
    for msg in heard:
        ctl.receive(msg, 0.0)
    return ctl


@pytest.fixture
def controller(cube_recipe):
    """controller(state, heard=()): a reserve controller in the cube's world, past its
    listening round."""

    def make(state: MetamoduleState, heard: tuple[Status, ...] = ()) -> Controller:
        return _listening(cube_recipe, state, heard)

    return make


@pytest.fixture
def at_last_seed(cube_recipe):
    """at_last_seed(state): ``controller`` with every seed but the last taken (by metamodule
    9) and filled, as heard."""

    def make(state: MetamoduleState) -> Controller:
        ctl = _listening(cube_recipe, state)
        for seed in cube_recipe.seeds[:-1]:
            ctl.receive(SeedTaken(9, 0.0, seed.order), 0.0)
            ctl.receive(SeedFilled(9, 0.0, seed.order, seed.cells), 0.0)
        return ctl

    return make
