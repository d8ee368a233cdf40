"""Hearing.heads and Hearing.seed_ready, which keep each piece's head and where its first
unfilled seed is, against the obvious scans of every seed (their former code), over random
histories of a room's seed news."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.adaptive.pieces import joined, translated
from planner.control.hearing import Hearing
from planner.io.templates import load_template
from planner.navigation.occupancy import OccupancyGrid
from planner.recipes.solver import solve_recipe

pytestmark = pytest.mark.usefixtures("cloud_tables")


@pytest.fixture(scope="module")
def room():
    cube = solve_recipe(load_template("cube16").cells, "SRZ", time_limit_s=30.0)
    stool = solve_recipe(load_template("stool").cells, "SRZ", time_limit_s=30.0)
    return joined([cube, translated(stool, (8, 0, 0)), translated(cube, (16, 0, 0))], "three")


def _scan(h: Hearing, recipe) -> list[int]:
    out: dict[int, int] = {}
    for s in recipe.seeds:
        g = recipe.groups[s.order]
        free = s.order not in h.taken and s.order not in h.filled
        if g not in out and free and not (h.claims.get(s.order) not in (None, h.id)):
            out[g] = s.order
    return sorted(out.values())


def _ready_scan(h: Hearing, recipe, order: int) -> bool:
    group = recipe.groups[order]
    for o in sorted(s.order for s in recipe.seeds):
        if o >= order:
            return True
        if o not in h.filled and recipe.groups[o] == group:
            return False
    return True


EVENTS = st.lists(
    st.tuples(st.sampled_from(["take", "fill", "free", "claim", "unclaim"]), st.integers(0, 40)),
    max_size=60,
)


@settings(max_examples=60, deadline=None)
@given(EVENTS)
def test_heads_equals_the_scan_of_every_seed(room, events):
    h = Hearing(0, room, OccupancyGrid((-10, -10, 0), (40, 30, 10)))
    n = len(room.seeds)
    for kind, k in events:
        order = k % n
        if kind == "take":
            h.take(order, 1 + k % 3)
        elif kind == "fill":
            h.take(order, 1)
            h.fill(order)
        elif kind == "free" and order not in h.filled:
            h.untake(order)
        elif kind == "claim":
            h.claims[order] = k % 3
        elif kind == "unclaim":
            h.claims.pop(order, None)
        assert h.heads() == _scan(h, room)
        assert [h.seed_ready(o) for o in range(n)] == [_ready_scan(h, room, o) for o in range(n)]
