"""ControllerParams: the controller's numbers, passed in, today's values by default."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from planner.control import DEFAULT_PARAMS, Controller, ControllerParams
from planner.worlds.assemble import default_starts, world_grid


def test_defaults_are_the_values_of_every_golden_run():
    p = ControllerParams()
    assert p == DEFAULT_PARAMS
    assert (p.retry_s, p.memory_s, p.max_turns, p.unjam_s, p.waypoint_cells) == (
        1.0,
        5.0,
        2,
        40.0,
        7.0,
    )
    assert (p.listen_s, p.revisit_cost, p.local_steps, p.local_nodes, p.local_turns) == (
        1.5,
        6.0,
        3,
        150,
        12,
    )
    assert (p.chain_bonus, p.off_map, p.handover_s, p.yield_cost, p.standoff_cells) == (
        30.0,
        50.0,
        45.0,
        100.0,
        4.0,
    )
    assert (p.detour_s, p.standoff_memo, p.standoff_wait_s, p.makeway_s) == (20.0, True, 3.0, 10.0)
    assert (p.hold_factor, p.hold_slack_s) == (2.0, 2.0)


def test_every_field_has_a_docstring_with_its_meaning():
    import ast
    import inspect

    import planner.control.params as module

    tree = ast.parse(inspect.getsource(module))
    body = next(n for n in tree.body if isinstance(n, ast.ClassDef)).body
    documented = {
        a.target.id
        for a, b in zip(body, body[1:], strict=False)
        if isinstance(a, ast.AnnAssign)
        and isinstance(a.target, ast.Name)
        and isinstance(b, ast.Expr)
        and isinstance(b.value, ast.Constant)
    }
    assert documented == {f.name for f in dataclasses.fields(ControllerParams)}


def test_params_are_frozen_and_reach_the_controller(cube_recipe):
    with pytest.raises(dataclasses.FrozenInstanceError):
        DEFAULT_PARAMS.retry_s = 2.0  # type: ignore[misc]
    starts = default_starts(cube_recipe, 1)
    grid = world_grid(cube_recipe, starts)
    rng = np.random.default_rng(0)
    assert Controller(0, starts[0], cube_recipe, "reserve", grid, rng).params is DEFAULT_PARAMS
    quick = dataclasses.replace(ControllerParams(), listen_s=0.25)
    ctl = Controller(0, starts[0], cube_recipe, "reserve", grid, rng, params=quick)
    assert ctl.params is quick
    first, _ = ctl.decide(0.0)
    assert first.seconds == 0.25  # the listening round


def test_overrides_set_the_named_fields_and_nothing_else():
    from planner.control import with_overrides

    got = with_overrides(DEFAULT_PARAMS, ["handover_s=60", "max_turns=3", "standoff_memo=false"])
    assert got == dataclasses.replace(
        DEFAULT_PARAMS, handover_s=60.0, max_turns=3, standoff_memo=False
    )
    assert isinstance(got.max_turns, int) and isinstance(got.handover_s, float)
    assert with_overrides(DEFAULT_PARAMS, []) == DEFAULT_PARAMS


@pytest.mark.parametrize(
    ("item", "message"),
    [
        ("handover=60", "unknown controller parameter 'handover'; valid: chain_bonus"),
        ("handover_s", "NAME=VALUE"),
        ("handover_s=soon", "handover_s: a number, got 'soon'"),
        ("handover_s=nan", "handover_s: a finite value"),
        ("handover_s=-1", "handover_s: a finite value >= 0"),
        ("max_turns=2.5", "max_turns: an integer, got '2.5'"),
        ("standoff_memo=1", "standoff_memo: true or false"),
    ],
)
def test_a_bad_override_names_the_field(item, message):
    from planner.control import with_overrides

    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        with_overrides(DEFAULT_PARAMS, [item])


@pytest.mark.slow
@pytest.mark.usefixtures("cloud_tables")
def test_run_assembly_hands_the_params_to_every_controller(cube_recipe):
    from planner.worlds import run_assembly

    base = run_assembly(cube_recipe, "reserve", seed=0)
    other = run_assembly(
        cube_recipe, "reserve", seed=0, params=dataclasses.replace(DEFAULT_PARAMS, listen_s=3.0)
    )
    assert [t.as_json() for t in base.trace] != [t.as_json() for t in other.trace]
    assert run_assembly(cube_recipe, "reserve", seed=0, params=DEFAULT_PARAMS).trace == base.trace
