"""The distributed assembly in the lattice world: strategies, determinism, invariants, inputs."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from planner.io.templates import load_template
from planner.recipes.solver import solve_recipe
from planner.worlds import default_starts, load_starts, run_assembly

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


def test_approach_order_keeps_a_working_order_and_every_map_reaches_the_floor(cube_recipe):
    from planner.navigation.seeds import approach_map
    from planner.recipes.build_order import approach_order, opens_to_floor

    ordered = approach_order(cube_recipe)
    cells = np.array(cube_recipe.cells)
    lo, hi = cells.min(axis=0)[:2], cells.max(axis=0)[:2]
    assert sorted(ordered.cells) == sorted(cube_recipe.cells)
    for k, s in enumerate(ordered.seeds):
        assert s.order == k and s.support < k
        earlier = tuple(c for x in ordered.seeds[:k] for c in x.cells)
        assert opens_to_floor(
            approach_map(ordered.type_name, s.cells, s.foot_face, earlier), lo, hi, s.cells
        )


def _closing_recipe(n: int = 16):
    """A made-up recipe of ``n`` upright seeds on the floor, 3 cells apart in x."""
    from planner.recipes.solver import Recipe, Seed

    seeds = tuple(
        Seed(k, "I", tuple((3 * k, 0, z) for z in range(4)), (0, 0, -1), 0, 0, -1, 0)
        for k in range(n)
    )
    return Recipe("closing", "SRZ", 0.11, seeds)


def test_approach_order_moves_a_closed_in_seed_earlier(monkeypatch):
    # the table's dead-lock (16 seeds, SRZ): seed 6 on the top, walled in by seeds 4 and 5, had
    # an approach map of 28 poses and none on the floor; the depth-first search behind every
    # later seed ran out of its budget and kept the recipe's order, so the closest metamodule
    # walked under the table without reaching the seed and the others stood off for ever
    import planner.recipes.build_order as asm

    recipe = _closing_recipe()
    calls = []

    def fake_map(type_name, cells, foot_face, earlier):
        k = cells[0][0] // 3
        calls.append(k)
        closed = k == 6 and (15, 0, 0) in earlier  # seed 5's foot cell
        return {} if closed else {(0, 0, (-30, 0, 0)): 1}

    monkeypatch.setattr(asm, "approach_map", fake_map)
    ordered = asm.approach_order(recipe)
    order = [s.cells[0][0] // 3 for s in ordered.seeds]
    assert sorted(order) == list(range(16))
    assert order.index(6) < order.index(5)
    assert [s.order for s in ordered.seeds] == list(range(16))
    assert len(calls) <= 2 * 16  # a repair, not a search over orders


# (seed, seeds placed before it) whose map opens, recorded from the real approach maps of two
# cube stools (SRZ, solve_recipe): of a stool's four seeds only the orders 2 3 1 0 and 3 2 1 0
# open
_STOOLS_OPEN = {
    (0, ()), (0, (1,)), (0, (1, 2)), (0, (1, 2, 3)), (0, (1, 3)), (0, (2,)), (0, (2, 3)),
    (1, ()), (1, (0,)), (1, (2,)), (1, (2, 3)), (2, ()), (2, (0,)), (2, (0, 1)), (2, (0, 3)),
    (2, (1,)), (3, (0,)), (3, (0, 1)), (3, (0, 2)), (3, (1,)), (3, (2,)),
}  # fmt: skip


def test_approach_order_regroups_seeds_that_close_each_other_in(monkeypatch):
    # the room of two stools dead-locked at seed 3: after 0 1 2 it was closed in, moving it
    # earlier closed in seed 2, and the repairs undid each other; the stool's seeds are now
    # placed anew in an order found by a small search
    import planner.recipes.build_order as asm

    cells = [
        (cx * 8 + i, j, k) for cx in range(2) for i in range(4) for j in range(2) for k in range(2)
    ]
    recipe = solve_recipe(cells, "SRZ", time_limit_s=30.0)
    owner = {tuple(c): s.order for s in recipe.seeds for c in s.cells}

    def fake_map(type_name, cells, foot_face, earlier):
        k = owner[tuple(cells[0])]
        placed = tuple(sorted({owner[tuple(c)] for c in earlier}))
        far_stool = k >= 4 and set(range(4)) <= set(placed)
        return {(0, 0, (-30, 0, 0)): 1} if (k, placed) in _STOOLS_OPEN or far_stool else {}

    monkeypatch.setattr(asm, "approach_map", fake_map)
    ordered = asm.approach_order(recipe)
    order = [owner[tuple(s.cells[0])] for s in ordered.seeds]
    assert order[:4] in ([2, 3, 1, 0], [3, 2, 1, 0])
    for i, k in enumerate(order[:4]):
        assert (k, tuple(sorted(order[:i]))) in _STOOLS_OPEN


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


def _cli(*args):
    return subprocess.run(
        [sys.executable, "-m", "studio.cli", *args], capture_output=True, text=True, timeout=300
    )


@pytest.mark.slow
def test_cli_assemble_writes_result_and_trace(tmp_path, cube_recipe):
    from planner.io.formats import recipe_to_json

    rec = tmp_path / "cube.json"
    rec.write_text(json.dumps(recipe_to_json(cube_recipe)))
    trace = tmp_path / "trace.json"
    p = _cli("assemble", str(rec), "--seed", "1", "--json", "--trace", str(trace))
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    for key in (
        "success",
        "moves_total",
        "moves_per_metamodule",
        "collisions",
        "deadlock",
        "sim_time_s",
        "wall_time_s",
    ):
        assert key in out
    assert out["success"] is True
    assert len(json.loads(trace.read_text())["trace"]) >= out["moves_total"]


@pytest.mark.slow
def test_cli_assemble_builds_another_cover_when_the_recipe_has_no_order(
    tmp_path, cube_recipe, monkeypatch, capsys
):
    # the sofa's file from solve_recipe, in small: the last seed can never be approached (a
    # fake map, whatever the order); the command assembles another cover and says so
    import planner.recipes.build_order as ao
    from planner.io.formats import recipe_to_json
    from studio.cli import main

    bad = set(cube_recipe.seeds[-1].cells)
    monkeypatch.setattr(
        ao, "approach_map", lambda t, c, f, e: {} if set(c) == bad else {(0, 0, (-30, 0, 0)): 1}
    )
    rec = tmp_path / "cube.json"
    rec.write_text(json.dumps(recipe_to_json(cube_recipe)))
    assert main(["assemble", str(rec), "--json", "--trace", str(tmp_path / "t.json")]) == 0
    out = capsys.readouterr()
    assert "another cover" in out.err and "cannot" not in out.out
    assert json.loads(out.out)["success"] is True
    trace = json.loads((tmp_path / "t.json").read_text())["trace"]
    folded = {frozenset(map(tuple, r["cells_after"])) for r in trace if r["kind"] == "fold"}
    assert frozenset(bad) not in folded and len(folded) == len(cube_recipe.seeds)


@pytest.mark.slow
def test_cli_assemble_rejects_bad_input(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "roombots-recipe", "version": 1}')
    p = _cli("assemble", str(bad))
    assert p.returncode == 2 and "bad.json" in p.stderr
    p = _cli("assemble", str(bad), "--strategy", "fastest")
    assert p.returncode == 2 and "greedy" in p.stderr


def test_on_transition_streams_the_trace_in_order(cube_recipe):
    seen = []
    r = run_assembly(cube_recipe, "reserve", seed=1, on_transition=seen.append)
    assert seen == r.trace
    assert len(seen) >= r.moves_total


def _room(n_stools: int) -> list[tuple[int, int, int]]:
    """Cube stools (Table I's goal) in a row along x, 4 cells apart."""
    return [
        (cx * 8 + i, j, k)
        for cx in range(n_stools)
        for i in range(4)
        for j in range(2)
        for k in range(2)
    ]


@pytest.mark.slow
def test_a_room_of_two_stools_assembles():
    # 8 metamodules: dead-locked at seed 3 before approach_order regrouped a stool's seeds
    recipe = solve_recipe(_room(2), "SRZ", time_limit_s=30.0)
    r = run_assembly(recipe, "reserve", seed=0)
    assert r.success and r.collisions == 0, r.deadlock


def test_disassembly_finds_the_one_order_in_which_every_map_opens(monkeypatch):
    # seed k is closed in once seed k - 1 is in place: only the reverse of the recipe's order
    # works
    import planner.recipes.build_order as ao

    recipe = _closing_recipe(6)

    def fake_map(type_name, cells, foot_face, earlier):
        k = cells[0][0] // 3
        placed = {c[0] // 3 for c in earlier}
        return {} if k - 1 in placed else {(0, 0, (-30, 0, 0)): 1}

    monkeypatch.setattr(ao, "approach_map", fake_map)
    found = ao.disassembly_order(recipe)
    assert found.order == (5, 4, 3, 2, 1, 0)
    assert found.lookups <= 6 * 7 // 2  # greedy: each step tries the seeds left once
    ordered = ao.approach_order(recipe)
    assert [s.cells[0][0] // 3 for s in ordered.seeds] == [5, 4, 3, 2, 1, 0]


def test_disassembly_keeps_a_working_order_and_reports_where_it_sticks(monkeypatch):
    import planner.recipes.build_order as ao

    recipe = _closing_recipe(5)
    monkeypatch.setattr(ao, "approach_map", lambda *a: {(0, 0, (-30, 0, 0)): 1})
    assert ao.disassembly_order(recipe).order == (0, 1, 2, 3, 4)
    # seed 3 never opens: the others are taken away around it, and it is left closed in
    monkeypatch.setattr(
        ao,
        "approach_map",
        lambda t, cells, f, e: {} if cells[0][0] == 9 else {(0, 0, (-30, 0, 0)): 1},
    )
    stuck = ao.disassembly_order(recipe)
    assert stuck.order is None and stuck.closed == (3,) and stuck.left == (3,)


def test_assembly_recipe_changes_the_cover_around_a_seed_that_is_always_closed_in(monkeypatch):
    # the sofa's case in small: one placement of the cube's first recipe can never be approached
    # (a fake map), whatever the order; assembly_recipe must find a cover without it in which
    # every seed opens in order
    import planner.recipes.build_order as ao
    from planner.recipes.for_assembly import assembly_recipe

    _, cells = load_template("cube16")
    first = solve_recipe(cells, "SRZ", time_limit_s=30.0)
    bad = set(first.seeds[-1].cells)
    calls = []

    def fake_map(type_name, seed_cells, foot_face, earlier):
        calls.append(seed_cells)
        return {} if set(seed_cells) == bad else {(0, 0, (-30, 0, 0)): 1}

    monkeypatch.setattr(ao, "approach_map", fake_map)
    notes = []
    got = assembly_recipe(cells, "SRZ", progress=lambda k, m: notes.append(k))
    assert sorted(got.cells) == sorted(first.cells)
    assert all(set(s.cells) != bad for s in got.seeds)
    assert len(notes) >= 2 and notes[0] == 0
    for k, s in enumerate(got.seeds):
        assert s.order == k and s.support < k


def test_assembly_recipe_says_which_seeds_are_closed_in_when_it_gives_up(monkeypatch):
    import planner.recipes.build_order as ao
    from planner.recipes.errors import RecipeError
    from planner.recipes.for_assembly import assembly_recipe

    _, cells = load_template("cube16")
    monkeypatch.setattr(ao, "approach_map", lambda *a: {})  # nothing ever opens
    with pytest.raises(RecipeError, match="reached from the floor") as err:
        assembly_recipe(cells, "SRZ", max_covers=3)
    assert err.value.code == "assembly" and err.value.cells


def test_a_reordered_recipe_gets_arrivals_valid_in_its_new_order(cube_recipe, tmp_path):
    # the sofa's recipe from `roombots recipe --for-assembly` failed the import check: the
    # solver's arrival of seed 2 rested its head on a cell placed later in the new order
    from planner.io.formats import load_recipe_file, recipe_to_json, save_json_file
    from planner.recipes.build_order import reordered
    from planner.recipes.verify import verify_seeds

    order = (0, 2, 1, 3)
    moved = reordered(cube_recipe, order)
    assert [s.cells for s in moved.seeds] == [cube_recipe.seeds[k].cells for k in order]
    assert verify_seeds("SRZ", moved.seeds) == []
    # renumbered only, the solver's arrivals are wrong for this order
    import dataclasses

    new = {old: i for i, old in enumerate(order)}
    naive = [
        dataclasses.replace(s, order=i, support=new[s.support] if s.support >= 0 else -1)
        for i, s in enumerate(cube_recipe.seeds[k] for k in order)
    ]
    assert "arrival" in verify_seeds("SRZ", naive)[0].field
    path = tmp_path / "moved.json"
    save_json_file(path, recipe_to_json(moved))
    assert load_recipe_file(path).seeds == moved.seeds
