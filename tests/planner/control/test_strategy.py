"""The strategies behind one interface: the paper's force-field controller and ours."""

from __future__ import annotations

import typing

import numpy as np
import pytest

from planner.control import (
    OUR_STRATEGY,
    PAPER_STRATEGIES,
    STRATEGIES,
    Controller,
    PaperStrategy,
    ReserveStrategy,
    Strategy,
    StrategyName,
)
from planner.worlds.assemble import default_starts, world_grid


def test_strategy_names_are_one_closed_set():
    assert set(typing.get_args(StrategyName)) == set(STRATEGIES)
    assert set(PAPER_STRATEGIES) | {"slope-as-printed", OUR_STRATEGY} == set(STRATEGIES)


def test_each_name_gets_its_strategy(cube_recipe):
    starts = default_starts(cube_recipe, 1)
    grid = world_grid(cube_recipe, starts)

    def make(name):
        return Controller(0, starts[0], cube_recipe, name, grid, np.random.default_rng(0))

    for name in STRATEGIES:
        rules = make(name).strategy
        assert isinstance(rules, Strategy) and rules.name == name
        if name == OUR_STRATEGY:
            assert isinstance(rules, ReserveStrategy)
            assert rules.confirms and rules.alpha == "slope"
        else:
            assert isinstance(rules, PaperStrategy)
            assert not rules.confirms and rules.alpha == name
    with pytest.raises(ValueError, match="valid"):
        make("fastest")


def test_only_ours_reserves_and_releases(cube_recipe):
    starts = default_starts(cube_recipe, 1)
    grid = world_grid(cube_recipe, starts)
    for name in ("greedy", OUR_STRATEGY):
        ctl = Controller(0, starts[0], cube_recipe, name, grid, np.random.default_rng(0))
        decisions = [ctl.decide(t) for t in (0.0, 2.0)]
        kinds = {type(m).__name__ for d in decisions for m in d.messages}
        bumped = {type(m).__name__ for m in ctl.bumped(3.0)}
        if name == OUR_STRATEGY:
            assert "Reserve" in kinds and "Release" in bumped
        else:
            assert kinds == {"Status"} and bumped == {"Status"}


def test_a_metamodule_with_no_seed_left_steps_out_of_a_takers_fold(cube_recipe):
    """A spare left without a seed (faults bring spares) that stands where a taker folds steps
    out; standing idle there it closed the last seed for good."""
    from planner.control.cells import cell_tuples
    from planner.control.messages import Move, SeedTaken, Wait

    starts = default_starts(cube_recipe, 1)
    grid = world_grid(cube_recipe, starts)

    def idle(clear: frozenset) -> Move | Wait:
        ctl = Controller(0, starts[0], cube_recipe, OUR_STRATEGY, grid, np.random.default_rng(0))
        ctl.decide(0.0)  # the first look only listens
        for s in cube_recipe.seeds:
            ctl.receive(SeedTaken(7, 0.5, s.order, clear if s.order == 0 else frozenset()), 0.5)
        return ctl.decide(2.0).decision

    assert isinstance(idle(frozenset()), Wait)
    assert isinstance(idle(frozenset(cell_tuples(starts[0].cells()))), Move)


def test_one_waiting_for_a_seed_not_ready_makes_way_for_anyones_way_in(cube_recipe):
    """A reshape's claimant of a later seed, waiting for it to be ready, steps out of the way
    in that the claimant of an earlier seed asks for (it used to honour requests for its own
    seed only, and the run dead-locked)."""
    from planner.control.cells import cell_tuples
    from planner.control.messages import MakeWay, Move, Wait
    from planner.control.roles import Plan, Role

    starts = default_starts(cube_recipe, 2)
    grid = world_grid(cube_recipe, starts)
    plan = Plan(roles=(Role(claim=3), Role(claim=0)))

    def waiting(asked: frozenset) -> Move | Wait:
        ctl = Controller(
            0, starts[0], cube_recipe, OUR_STRATEGY, grid, np.random.default_rng(0), plan=plan
        )
        ctl.decide(0.0)  # the first look only listens
        ctl.receive(MakeWay(1, 0.5, 0, asked, 60.0, 3.0), 0.5)
        return ctl.decide(2.0).decision

    calm = waiting(frozenset())
    assert isinstance(calm, Wait) and "not active" in calm.reason
    assert isinstance(waiting(frozenset(cell_tuples(starts[0].cells()))), Move)
