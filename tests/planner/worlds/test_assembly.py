"""The distributed assembly in the lattice world: strategies, determinism, invariants, inputs."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from planner.control.force import alpha, force_vector
from planner.io.templates import load_template
from planner.recipes.solver import solve_recipe
from planner.worlds.assemble import default_starts, load_starts, run_assembly, world_grid

pytestmark = pytest.mark.usefixtures("cloud_tables")


@pytest.fixture(scope="module")
def cube_recipe():
    _, cells = load_template("cube16")
    return solve_recipe(cells, "SRZ", time_limit_s=30.0)


def test_alpha_of_each_strategy():
    d = np.array([0.0, 2.0, 4.0, 6.0, 8.0, 10.0])
    assert alpha("greedy", d).tolist() == [0.0] * 6
    assert alpha("step", d).tolist() == [1.0] * 6
    assert alpha("slope", d).tolist() == [1.0, 1.0, 1.0, 0.5, 0.0, 0.0]
    assert alpha("slope-as-printed", d).tolist() == [-1.0, -0.5, 0.0, 0.5, 1.0, 1.5]
    with pytest.raises(ValueError, match="valid"):
        alpha("nope", d)


def test_seeds_attract_and_neighbours_repel():
    foot = np.array([0, 0, 0])
    pull = force_vector(foot, np.array([[10, 0, 0]]), np.zeros((0, 3)), "step")
    assert pull.tolist() == [1.0, 0.0, 0.0]
    both = force_vector(foot, np.array([[10, 0, 0]]), np.array([[0, 3, 0]]), "step")
    np.testing.assert_allclose(both, [1.0, -1.0, 0.0])
    greedy = force_vector(foot, np.array([[10, 0, 0]]), np.array([[0, 3, 0]]), "greedy")
    np.testing.assert_allclose(greedy, [1.0, 0.0, 0.0])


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
    from planner.recipes.build_order import _opens_to_floor, approach_order

    ordered = approach_order(cube_recipe)
    cells = np.array(cube_recipe.cells)
    lo, hi = cells.min(axis=0)[:2], cells.max(axis=0)[:2]
    assert sorted(ordered.cells) == sorted(cube_recipe.cells)
    for k, s in enumerate(ordered.seeds):
        assert s.order == k and s.support < k
        earlier = tuple(c for x in ordered.seeds[:k] for c in x.cells)
        assert _opens_to_floor(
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


def _controller(recipe, state, heard=()):
    """A reserve controller past its listening round, with ``heard`` status messages."""
    from planner.control.controller import Controller
    from planner.worlds.assemble import world_grid

    grid = world_grid(recipe, default_starts(recipe))
    ctl = Controller(1, state, recipe, "reserve", grid, np.random.default_rng(1))
    ctl._listened = True
    for msg in heard:
        ctl.receive(msg, 0.0)
    return ctl


def _controller_at_last_seed(recipe, state):
    """_controller with every seed but the last filled (and in its view)."""
    k = len(recipe.seeds) - 1
    ctl = _controller(recipe, state)
    for seed in recipe.seeds[:k]:
        ctl.view.add(np.array(seed.cells), dockable=True)
    ctl.filled, ctl.taken = set(range(k)), dict.fromkeys(range(k), 9)
    return ctl


def test_a_metamodule_without_priority_steps_out_of_the_active_seed(cube_recipe):
    # the table's dead-lock at seed 7 (seed 41): metamodule 1 lost priority while its body
    # was in the seed's cells (hanging under the top, 1.4 cells from the seed's foot); without
    # priority it could only step out to 4 cells or more, it had no such step and stood off
    # there for 300 s, walling in the one with priority
    from planner.control.controller import _cells, fold_cloud
    from planner.control.messages import Move, Status
    from planner.navigation.moves import MetamoduleState

    seed = cube_recipe.seeds[0]
    fold_in = set(_cells(seed.cells)) | set(_cells(fold_cloud("SRZ", seed)))
    state = MetamoduleState("SRZ", 1210, 1, 7, (3, 2, 0))
    assert set(_cells(state.cells())) & fold_in
    leader = Status(0, 0.0, (-2, 0, 0), tuple((-2, 0, z) for z in range(4)), 0.0)
    ctl = _controller(cube_recipe, state, [leader])
    decision, _ = ctl.decide(0.5)
    assert ctl.rank(ctl._neighbours(0.5)) == 1
    assert isinstance(decision, Move), decision
    assert not set(_cells(decision.after.cells())) & fold_in


def test_a_metamodule_without_priority_inside_the_stand_off_steps_farther_out(cube_recipe):
    # the table's seed 7 (seed 9): metamodule 3 handed priority over while hanging under the
    # top 1 cell below the seed, outside the seed's cells but with no step out to the 4-cell
    # stand-off, and waited there for 180 s while the others could not get in. With no step
    # to the stand-off it takes the step that lands farthest out.
    from planner.control.messages import Move, Status
    from planner.navigation.moves import MetamoduleState

    seed = cube_recipe.seeds[0]
    state = MetamoduleState("SRZ", 371, 0, 11, (3, 2, 0))
    leader = Status(0, 0.0, (-2, 0, 0), tuple((-2, 0, z) for z in range(4)), 0.0)
    ctl = _controller(cube_recipe, state, [leader])
    here = ctl._seed_distance(0)
    assert here < 4.0
    decision, _ = ctl.decide(0.5)
    assert ctl.rank(ctl._neighbours(0.5)) == 1
    assert isinstance(decision, Move), decision
    assert np.linalg.norm(np.subtract(decision.after.cell, seed.foot)) > here


def test_priority_keeps_its_best_key_while_stepping_back(cube_recipe):
    # the table's seed 7 (seeds 9 and 41): the one with priority stepped between map distances
    # 2 and 3 to get round; at 3 a neighbour at 3 with a lower id took priority, back at 2 it
    # took it again, and every swap restarted its 45 s hand-over clock (100 s without a
    # hand-over, then a dead-lock). It keeps its best key while it has priority, and hands
    # over HANDOVER_S after its last new best.
    from planner.control.controller import HANDOVER_S, YIELD_COST
    from planner.control.messages import Status
    from planner.navigation.moves import MetamoduleState

    def rival(t):
        return Status(0, t, (-3, 1, 0), tuple((-3, 1, z) for z in range(4)), 3.0)

    ctl = _controller(cube_recipe, MetamoduleState("SRZ", 87, 0, 6, (2, 2, 0)), [rival(0.0)])
    assert ctl._base_key() == 2.0
    ctl.decide(0.5)
    assert ctl.rank(ctl._neighbours(0.5)) == 0
    ctl.state = MetamoduleState("SRZ", 300, 1, 7, (2, 3, 0))  # one step back
    assert ctl._base_key() == 3.0
    ctl.receive(rival(1.5), 1.5)
    ctl.decide(2.0)
    assert ctl.rank(ctl._neighbours(2.0)) == 0
    assert ctl.status(2.0).seed_distance == 2.0
    late = 0.5 + HANDOVER_S + 1.0
    ctl.receive(rival(late - 0.5), late - 0.5)
    ctl.decide(late)
    assert ctl.status(late).seed_distance == 3.0 + YIELD_COST
    assert ctl.rank(ctl._neighbours(late)) == 1


def test_a_configuration_with_no_way_in_is_not_a_way_in_again(cube_recipe):
    # the chair's last seed (seed 41): the map put a pose 1 step from an arrival, but the
    # metamodule landed there in a configuration from which no exact plan (steps and turns)
    # gets in; it stepped out and back in, between map distances 1 and 6, for 300 s. A
    # configuration the exact plan failed from (with only the structure in the way) is
    # remembered, and a step landing in it is no longer worth its map distance.
    from planner.control.messages import Move
    from planner.navigation.moves import MetamoduleState

    k = len(cube_recipe.seeds) - 1

    def controller(state):
        return _controller_at_last_seed(cube_recipe, state)

    # A: 2 steps from an arrival by the map, no way in from its configuration
    ctl = controller(MetamoduleState("SRZ", 433, 1, 0, (-1, 0, 0)))
    assert ctl._base_key() == 2.0
    ctl.decide(1.0)
    assert (k, 1, 0, (-1, 0, 0), 433) in ctl._dead
    # farther out (5 steps by the map) the step the map prefers is not taken once its landing
    # is remembered as such
    steps, held = ctl._steps(k), ctl._map_configs()
    far = sorted(q for q, d in steps.items() if d == 5 and q in held)[0]
    start = MetamoduleState("SRZ", held[far][0], *far)
    first, _ = controller(start).decide(1.0)
    assert isinstance(first, Move)
    b = first.after
    assert 0 < steps[(b.fixed_end, b.rot, b.cell)] < 5
    other = controller(start)
    other._dead.add((k, b.fixed_end, b.rot, b.cell, b.config))
    second, _ = other.decide(1.0)
    assert isinstance(second, Move)
    assert (second.after.cell, second.after.config) != (b.cell, b.config)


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


@pytest.mark.slow
def test_the_stand_off_memo_changes_nothing(monkeypatch):
    # oracle: the stand-off decisions skipped because their inputs repeat give the same run as
    # recomputing every one of them
    import planner.control.controller as ctl

    recipe = solve_recipe(_room(2), "SRZ", time_limit_s=30.0)
    fast = run_assembly(recipe, "reserve", seed=1)
    monkeypatch.setattr(ctl, "STANDOFF_MEMO", False)
    slow = run_assembly(recipe, "reserve", seed=1)
    assert [t.as_json() for t in fast.trace] == [t.as_json() for t in slow.trace]


def test_a_new_neighbour_gets_a_status_in_reply(cube_recipe):
    from planner.control.controller import Controller
    from planner.control.messages import Status

    starts = default_starts(cube_recipe, 2)
    grid = world_grid(cube_recipe, starts)
    ours = Controller(0, starts[0], cube_recipe, "reserve", grid, np.random.default_rng(0))
    paper = Controller(0, starts[0], cube_recipe, "greedy", grid, np.random.default_rng(0))
    hello = Status(
        1, 0.0, starts[1].cell, tuple(map(tuple, starts[1].cells().tolist())), 9.0, False
    )
    reply = ours.receive(hello, 0.0)
    assert len(reply) == 1 and isinstance(reply[0], Status) and reply[0].sender == 0
    assert ours.receive(hello, 1.0) == []  # known now: no second reply
    assert ours.receive(hello, 1.0 + 6.0) != []  # forgotten after MEMORY_S: a reply again
    assert paper.receive(hello, 0.0) == []  # the paper's strategies only listen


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


def test_a_configuration_on_the_connector_that_cannot_fold_does_not_take_the_seed(cube_recipe):
    # the sofa (and bench seed 95, shelf seed 27): a metamodule landed on the active seed's
    # connector in a configuration from which the structure blocks every fold of at most two
    # transitions; it took the seed and waited there for 300 s ("cannot fold into seed N:
    # cloud blocked"). Now it does not take it, and does not land there in it again.
    from planner.navigation.moves import MetamoduleState
    from planner.navigation.seeds import fold_plan

    k = len(cube_recipe.seeds) - 1
    seed = cube_recipe.seeds[k]

    def controller(state):
        return _controller_at_last_seed(cube_recipe, state)

    probe = controller(MetamoduleState("SRZ", 0, 0, 0, seed.foot))
    poses = probe._poses(k)
    stuck = None
    for (end, rot), targets in sorted(poses.items()):
        for config in range(0, 1296, 7):
            state = MetamoduleState("SRZ", config, end, rot, seed.foot)
            cells = state.cells()
            if probe.view.blocked(cells).any():
                continue
            if fold_plan(state, probe.view, targets) is None:
                stuck = state
                break
        if stuck is not None:
            break
    assert stuck is not None
    ctl = controller(stuck)
    decision, out = ctl.decide(1.0)
    assert ctl.seed is None and not any(type(m).__name__ == "SeedTaken" for m in out)
    assert (k, *ctl._pose_config(stuck)) in ctl._dead
    # a foldable arrival is taken as before
    good = next(
        MetamoduleState("SRZ", b, end, rot, seed.foot)
        for (end, rot), targets in sorted(poses.items())
        for b in targets
    )
    ctl = controller(good)
    ctl.decide(1.0)
    assert ctl.seed == k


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


def _walled_in_leader(cube_recipe, ds):
    """(seed, state, d, wall cells, decision, messages) of a metamodule with priority at the
    cube's last seed, d steps from an arrival by the map (the first of ``ds`` where this
    works), in a configuration the map holds there, with a neighbour behind it in priority
    standing in every way closer it would take: its way blocked by neighbours alone."""
    from planner.control.controller import _cells
    from planner.control.messages import Status, Wait
    from planner.navigation.moves import MetamoduleState

    k = len(cube_recipe.seeds) - 1
    probe = _controller_at_last_seed(cube_recipe, MetamoduleState("SRZ", 0, 0, 0, (-9, 0, 0)))
    steps, held = probe._steps(k), probe._map_configs()
    for d, pose in sorted((dq, q) for q, dq in steps.items() if dq in ds and q in held):
        state = MetamoduleState("SRZ", held[pose][0], *pose)
        own = set(_cells(state.cells()))
        wall: set = set()
        for _ in range(30):
            ctl = _controller_at_last_seed(cube_recipe, state)
            ctl.receive(Status(7, 0.9, state.cell, tuple(sorted(wall)), 100.0), 0.9)
            decision, out = ctl.decide(1.0)
            if isinstance(decision, Wait):
                if wall:
                    return k, state, d, wall, decision, out
                break
            a = decision.after
            new = set(_cells(decision.cloud)) - own - wall
            if not new or not (
                decision.kind == "turn" or steps.get((a.fixed_end, a.rot, a.cell), 99) < d
            ):
                break  # a way within its own cells, or not a way closer
            wall |= new
    raise AssertionError("no pose to wall in")


def test_a_leader_whose_way_in_only_neighbours_block_asks_them_to_make_way(cube_recipe):
    # the sofa's near arm: the one with priority stood 1 to 5 steps from the seed, its way in
    # blocked by metamodules standing off round it, and swung between two poses for 300 s
    # (here within LOCAL_STEPS, where it plans the way in exactly; on the cube's open floor
    # farther out most steps closer sweep only the metamodule's own cells, which no
    # neighbour can block)
    from planner.control.controller import _cells
    from planner.control.messages import MakeWay, Status, Wait

    k, state, d, wall, decision, out = _walled_in_leader(cube_recipe, (1, 2, 3))
    assert "make way" in decision.reason, decision
    asks = [m for m in out if isinstance(m, MakeWay)]
    assert len(asks) == 1 and asks[0].seed == k and asks[0].key < 100.0
    assert asks[0].cells & wall and not asks[0].cells & set(_cells(state.cells()))
    # asked again at once: it waits without sending the request again
    ctl = _controller_at_last_seed(cube_recipe, state)
    ctl.receive(Status(7, 0.9, state.cell, tuple(sorted(wall)), 100.0), 0.9)
    ctl.decide(1.0)
    again, out2 = ctl.decide(1.5)
    assert isinstance(again, Wait) and not [m for m in out2 if isinstance(m, MakeWay)]


def test_a_metamodule_asked_to_make_way_steps_out_of_the_cells(cube_recipe):
    from planner.control.controller import _cells
    from planner.control.messages import MakeWay, Move
    from planner.navigation.moves import MetamoduleState

    k = len(cube_recipe.seeds) - 1
    state = MetamoduleState("SRZ", 1210, 1, 7, (3, 2, 0))
    own = set(_cells(state.cells()))

    def controller(key: float, until: float, seed: int = k):
        ctl = _controller_at_last_seed(cube_recipe, state)
        ctl.receive(MakeWay(0, 0.5, seed, frozenset(own), until, key), 0.5)
        return ctl

    ctl = controller(-1.0, 20.0)  # asked by one with priority over it
    assert ctl._way_asked(k, 1.0) == own
    out, _ = ctl.decide(1.0)
    assert isinstance(out, Move), out
    assert len(set(_cells(out.after.cells())) & own) < len(own)
    # not honoured: a request from one behind it, one that lapsed, one for another seed
    for key, until, seed in ((1e9, 20.0, k), (-1.0, 0.8, k), (-1.0, 20.0, k - 1)):
        assert controller(key, until, seed)._way_asked(k, 1.0) == set()
