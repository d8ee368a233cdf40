"""The distributed assembly in the lattice world: strategies, determinism, invariants, inputs."""

from __future__ import annotations

import json

import numpy as np
import pytest

from planner.io.templates import load_template
from planner.recipes.solver import solve_recipe
from planner.worlds import default_starts, load_starts, run_assembly
from tests.rooms import stool_row

pytestmark = pytest.mark.usefixtures("cloud_tables")


@pytest.fixture(scope="module")
def cube_recipe():
    _, cells = load_template("cube16")
    return solve_recipe(cells, "SRZ", time_limit_s=30.0)


@pytest.mark.slow
def test_same_seed_same_trace(cube_recipe):
    a = run_assembly(cube_recipe, "reserve", seed=3).as_json(with_trace=True)
    b = run_assembly(cube_recipe, "reserve", seed=3).as_json(with_trace=True)
    a.pop("wall_time_s")
    b.pop("wall_time_s")
    assert json.dumps(a) == json.dumps(b)


@pytest.mark.slow
@pytest.mark.parametrize(("strategy", "seed"), [("reserve", 0), ("greedy", 1), ("slope", 2)])
def test_invariants_hold(cube_recipe, strategy, seed):
    # check=True makes the world assert after every transition: no shared cell, every
    # metamodule held by its fixed end on a connector, seeds filled in recipe order
    r = run_assembly(cube_recipe, strategy, seed=seed, check=True)
    assert r.seeds_filled == len(r.final_cells) // 4
    if r.success:
        assert sorted(map(tuple, r.final_cells)) == sorted(cube_recipe.cells)
        assert r.deadlock is False
    else:
        assert isinstance(r.deadlock, str) and r.deadlock
    assert r.moves_total == sum(r.moves_per_metamodule)
    assert len(r.moves_per_metamodule) == 4


@pytest.mark.slow
def test_our_strategy_assembles_the_cube(cube_recipe):
    # ours assembles the cube from every seed tried without a collision; the paper's
    # strategies collide several times per run here
    results = [run_assembly(cube_recipe, "reserve", seed=s) for s in range(4)]
    assert all(r.success for r in results)
    assert sum(r.collisions for r in results) == 0
    greedy = [run_assembly(cube_recipe, "greedy", seed=s) for s in range(2)]
    assert sum(r.collisions for r in greedy) > 0
    assert (
        results[0].as_json(with_trace=True)["trace"] != results[1].as_json(with_trace=True)["trace"]
    )


# (seed, seeds placed before it) whose map opens, recorded from the real approach maps of two
# cube stools (SRZ, solve_recipe): of a stool's four seeds only the orders 2 3 1 0 and 3 2 1 0
# open


def test_default_starts_are_about_twenty_cells_away(cube_recipe):
    starts = default_starts(cube_recipe)
    assert len(starts) == 4
    feet = np.array([s.cell for s in starts])
    goal = np.array([s.foot for s in cube_recipe.seeds])
    d = np.abs(feet[:, None, :] - goal[None, :, :]).sum(axis=2).min(axis=1)
    assert (d >= 17).all() and (d <= 24).all()
    assert (np.array([s.cells()[:, 2] for s in starts]) == [0, 1, 2, 3]).all()


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("not json", "start file"),
        ('{"format": "x", "version": 1}', "format"),
        ('{"format": "roombots-start", "version": 2, "metamodules": []}', "version"),
        ('{"format": "roombots-start", "version": 1, "metamodules": []}', "metamodules"),
        (
            '{"format": "roombots-start", "version": 1, "metamodules": [{"foot": [1, 2]}]}',
            r"metamodules\[0\]\.foot",
        ),
        (
            '{"format": "roombots-start", "version": 1, "metamodules": [{"foot": [1, 2, 0], "config": 5000}]}',
            r"metamodules\[0\]\.config",
        ),
    ],
)
def test_bad_start_files_are_rejected(tmp_path, content, message):
    path = tmp_path / "start.json"
    path.write_text(content)
    with pytest.raises(ValueError, match=message):
        load_starts(path, "SRZ")


def test_start_in_a_blocked_cell_is_rejected(cube_recipe):
    starts = default_starts(cube_recipe)
    starts[1] = starts[0]
    with pytest.raises(ValueError, match="both start"):
        run_assembly(cube_recipe, "greedy", starts=starts)


def test_on_transition_streams_the_trace_in_order(cube_recipe):
    seen = []
    r = run_assembly(cube_recipe, "reserve", seed=1, on_transition=seen.append)
    assert seen == r.trace
    assert len(seen) >= r.moves_total


@pytest.mark.slow
def test_a_room_of_two_stools_assembles():
    # 8 metamodules: dead-locked at seed 3 before approach_order regrouped a stool's seeds
    recipe = solve_recipe(stool_row(2), "SRZ", time_limit_s=30.0)
    r = run_assembly(recipe, "reserve", seed=0)
    assert r.success and r.collisions == 0, r.deadlock
