"""A room's recipe: pieces joined with their groups, homes, and maps that move with a piece."""

from __future__ import annotations

import pytest

from planner.adaptive import home_pieces, joined, translated
from planner.io.templates import load_template
from planner.navigation.seeds import approach_states, search_approach_states
from planner.recipes.for_assembly import assembly_recipe
from planner.worlds.starts import default_starts

pytestmark = pytest.mark.usefixtures("cloud_tables")


@pytest.fixture(scope="module")
def cube():
    return assembly_recipe(load_template("cube16").cells, "SRZ", name="cube16")


def test_joined_keeps_each_pieces_order_and_support(cube):
    far = translated(cube, (12, 0, 0))
    room = joined([cube, far])
    assert room.groups == (0,) * 4 + (1,) * 4
    assert [s.order for s in room.seeds] == list(range(8))
    for a, b in zip(cube.seeds, room.seeds[4:], strict=True):
        assert b.support == (a.support + 4 if a.support >= 0 else -1)
        assert [(c[0] - 12, c[1], c[2]) for c in b.cells] == list(a.cells)


def test_pieces_of_other_types_are_refused(cube):
    par = assembly_recipe(load_template("cube16").cells, "PAR", name="par")
    with pytest.raises(ValueError, match="share a metamodule type"):
        joined([cube, par])


def test_every_piece_gets_its_seed_count_of_homes_and_spares_none(cube):
    far = translated(cube, (12, 0, 0))
    starts = default_starts(joined([cube, far]), 10)
    homes = home_pieces([cube, far], starts)
    assert homes.count(0) == 4 and homes.count(1) == 4 and homes.count(None) == 2


def test_homes_are_the_least_sum_of_squared_walks(cube):
    """Oracle: the assignment against every way of giving 4 of 10 starts to each of two
    cubes (10 choose 4 times 6 choose 4)."""
    import itertools

    import numpy as np

    far = translated(cube, (9, 5, 0))
    pieces = [cube, far]
    starts = default_starts(joined(pieces), 10)
    feet = np.array([s.cell for s in starts], dtype=float)
    mid = [np.mean([c for s in p.seeds for c in s.cells], axis=0) for p in pieces]

    def cost(homes) -> float:
        return sum(
            float(((feet[i] - mid[h]) ** 2).sum()) for i, h in enumerate(homes) if h is not None
        )

    best = np.inf
    for a in itertools.combinations(range(10), 4):
        rest = [i for i in range(10) if i not in a]
        for b in itertools.combinations(rest, 4):
            homes = [0 if i in a else 1 if i in b else None for i in range(10)]
            best = min(best, cost(homes))
    homes = home_pieces(pieces, starts)
    assert homes.count(0) == 4 and homes.count(1) == 4
    assert cost(homes) == pytest.approx(best)


def test_an_approach_map_moves_with_its_seed(cube):
    """Oracle: the map of a seed moved by (di, dj) is the map of the seed, moved."""
    s = cube.seeds[1]
    earlier = tuple(cube.seeds[0].cells)
    here = approach_states("SRZ", s.cells, s.foot_face, earlier)
    moved = translated(cube, (7, -3, 0))
    m = moved.seeds[1]
    there = approach_states("SRZ", m.cells, m.foot_face, tuple(moved.seeds[0].cells))
    shift = {(e, r, (c[0] + 7, c[1] - 3, c[2])): d for (e, r, c), d in here.steps.items()}
    assert shift == there.steps
    # and what a search of its own at the new place finds (no cache, no move)
    steps, _ = search_approach_states("SRZ", m.cells, m.foot_face, tuple(moved.seeds[0].cells))
    assert steps == there.steps


def test_each_pieces_queue_puts_the_nearest_first(cube):
    import numpy as np

    from planner.adaptive import room_plan

    far = translated(cube, (12, 0, 0))
    starts = default_starts(joined([cube, far]), 8)
    plan = room_plan([cube, far], starts)
    for g, piece in enumerate((cube, far)):
        mine = [i for i, r in enumerate(plan.roles) if r.home == g]
        assert sorted(plan.roles[i].queue for i in mine) == list(range(len(piece.seeds)))
        middle = np.mean([c for s in piece.seeds for c in s.cells], axis=0)
        by_queue = sorted(mine, key=lambda i: plan.roles[i].queue)
        d = [np.linalg.norm(np.asarray(starts[i].cell) - middle) for i in by_queue]
        assert d == sorted(d)


def test_a_queued_metamodule_waits_in_storage_until_its_turn(cube):
    """Only queue_ahead metamodules of a piece leave storage at once; the next goes when one
    of them has taken a seed there (heard as any seed news is)."""
    import dataclasses

    import numpy as np

    from planner.control import Controller
    from planner.control.messages import SeedTaken, Wait
    from planner.control.params import DEFAULT_PARAMS
    from planner.control.roles import Plan, Role
    from planner.worlds.assemble import world_grid

    room = joined([cube, translated(cube, (12, 0, 0))])
    starts = default_starts(room, 8)
    grid = world_grid(room, starts)
    params = dataclasses.replace(DEFAULT_PARAMS, queue_ahead=2)
    plan = Plan(roles=(Role(home=0, queue=4),) + (Role(home=0),) * 7)
    ctl = Controller(0, starts[0], room, "reserve", grid, np.random.default_rng(0), params, plan)
    ctl.decide(0.0)  # the first look only listens
    first = ctl.decide(2.0).decision
    assert isinstance(first, Wait) and "queued" in first.reason
    assert ctl.status(2.0).seed_distance == float("inf")  # it claims no priority meanwhile
    ctl.receive(SeedTaken(5, 2.5, 0), 2.5)
    ctl.receive(SeedTaken(6, 2.6, 4), 2.6)  # the other piece's seed: not its turn yet
    assert "queued" in ctl.decide(3.0).decision.reason
    ctl.receive(SeedTaken(6, 3.5, 1), 3.5)
    assert "queued" not in ctl.decide(4.0).decision.reason
