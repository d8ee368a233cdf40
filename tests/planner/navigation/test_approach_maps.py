"""Approach maps and the open-floor step table."""

from __future__ import annotations

import numpy as np
import pytest

from planner.io.templates import load_template
from planner.recipes.solver import solve_recipe

pytestmark = pytest.mark.usefixtures("cloud_tables")


@pytest.fixture(scope="module")
def cube_recipe():
    _, cells = load_template("cube16")
    return solve_recipe(cells, "SRZ", time_limit_s=30.0)


def test_approach_map_chain_is_free_step_by_step(cube_recipe):
    # from a configuration the map holds at a pose, some feasible step (cloud checked against
    # the structure) lands on a pose the map puts one closer, in a configuration it holds there
    from planner.navigation.moves import MetamoduleState, generate_moves
    from planner.navigation.seeds import approach_states, structure_grid

    seed = cube_recipe.seeds[-1]
    earlier = tuple(c for s in cube_recipe.seeds[:-1] for c in s.cells)
    dist, held = approach_states(cube_recipe.type_name, seed.cells, seed.foot_face, earlier)
    assert min(dist.values()) == 0 and max(dist.values()) >= 3
    grid = structure_grid(seed.cells, earlier, margin=10)
    rng = np.random.default_rng(0)
    keys = [k for k in held if dist[k] > 0]
    for n in rng.choice(len(keys), size=12, replace=False):
        e, r, c = keys[n]
        q = MetamoduleState(cube_recipe.type_name, held[keys[n]][0], e, r, c)
        moves = generate_moves(q, grid)
        closer = [
            moves.state(i)
            for i in range(len(moves))
            if dist.get((moves.state(i).fixed_end, moves.state(i).rot, moves.state(i).cell), 99)
            == dist[keys[n]] - 1
        ]
        assert closer, f"no step closer from {keys[n]}"


def test_floor_table_turns_with_the_pose():
    # the open-floor step table is one search per fixed end, turned by quarter turns about z
    from planner.navigation.floor_steps import RADIUS, floor_table

    table = floor_table("SRZ")
    assert len(table) == 8
    for steps in table.values():
        assert steps[RADIUS, RADIUS] == 0 and steps.max() > 5
        assert (steps >= 0).sum() > 0.9 * steps.size
    by_end = {}
    for (end, _rot), steps in table.items():
        by_end.setdefault(end, []).append(steps)
    for group in by_end.values():
        assert sorted(np.rot90(group[0], 1).ravel().tolist()) == sorted(group[1].ravel().tolist())


def test_map_window_drops_only_cells_that_cannot_touch_the_map(cube_recipe):
    # the oracle of the shared maps: a map searched with every earlier cell of a room (a taller
    # structure out of the window, a block inside it) equals the one approach_states keeps,
    # searched with the window's cells only, moved to the origin and back
    from planner.navigation.seeds import (
        MAP_WINDOW,
        approach_states,
        map_surroundings,
        search_approach_states,
    )

    seed = cube_recipe.seeds[1]
    own = tuple(c for s in cube_recipe.seeds[:1] for c in s.cells)
    c = np.asarray(seed.cells)
    x_far = int(c[:, 0].max()) + MAP_WINDOW + 1
    x_near = int(c[:, 0].max()) + MAP_WINDOW
    y = int(c[:, 1].min())
    tower = tuple((x, y + j, k) for x in (x_far, x_far + 1) for j in range(2) for k in range(7))
    block = tuple((x_near, y, k) for k in range(2))
    earlier = (*own, *tower, *block)
    near, z_top = map_surroundings(seed.cells, earlier)
    assert set(near) == set(own) | set(block) and z_top == 6
    full = search_approach_states(cube_recipe.type_name, seed.cells, seed.foot_face, earlier)
    kept = approach_states(cube_recipe.type_name, seed.cells, seed.foot_face, earlier)
    assert kept.steps == full[0] and kept.configs == full[1]


def test_watch_map_searches_counts_searches_not_cache_reads(cube_recipe):
    from planner.navigation.seeds import approach_states, watch_map_searches

    seed = cube_recipe.seeds[0]
    times: list[float] = []
    with watch_map_searches(times.append):
        approach_states(cube_recipe.type_name, seed.cells, seed.foot_face, ())
        read = len(times)
        # a map round a dead metamodule's cells is always searched (kept in memory only)
        approach_states(cube_recipe.type_name, seed.cells, seed.foot_face, (), ((9, 9, 0),))
    approach_states(cube_recipe.type_name, seed.cells, seed.foot_face, (), ((9, 8, 0),))
    assert len(times) == read + 1 and times[-1] > 0
