"""What a metamodule of a room knows about the pieces: the stand-off's keepout, kept to the cells
a move generation reads, against the whole keepout it replaced (the same moves); and the open
floor's field, which goes round the other pieces."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from planner.adaptive.pieces import joined, translated
from planner.control import Controller, SeedFilled, SeedTaken
from planner.control.cells import cell_tuples
from planner.control.folding import fold_cloud
from planner.control.ours.open_floor import OpenFloor
from planner.control.ours.standoff import StandOff
from planner.io.templates import load_template
from planner.navigation.moves import MetamoduleState, generate_moves
from planner.recipes.solver import solve_recipe
from planner.worlds.assemble import default_starts, world_grid

pytestmark = pytest.mark.usefixtures("cloud_tables")


@pytest.fixture(scope="module")
def room():
    cube = solve_recipe(load_template("cube16").cells, "SRZ", time_limit_s=30.0)
    stool = solve_recipe(load_template("stool").cells, "SRZ", time_limit_s=30.0)
    return joined([cube, translated(stool, (8, 0, 0))], "two")


@pytest.fixture(scope="module")
def starts(room):
    return default_starts(room)


def _controller(room, state) -> Controller:
    return Controller(
        1, state, room, "reserve", world_grid(room, [state]), np.random.default_rng(1)
    )


def _whole_keepout(ctl: Controller) -> np.ndarray:
    """The former keepout: every unfilled seed's cells and the active seed's fold cloud, less
    the metamodule's own cells, inside its view."""
    k = ctl.knowledge
    cells = [c for s in k.seeds.recipe.seeds if s.order not in k.hearing.filled for c in s.cells]
    active = k.hearing.active_seed()
    if active is not None:
        cells.extend(cell_tuples(fold_cloud(k.type_name, k.seeds.seed(active))))
    own = k.own_cells()
    arr = np.array([c for c in cells if c not in own], dtype=np.int64).reshape(-1, 3)
    return arr[k.view.inside(arr)]


def _moves(ctl: Controller, keepout: np.ndarray):
    view = ctl.knowledge.view
    view.add(keepout, dockable=False)
    try:
        m = generate_moves(ctl.knowledge.state, view)
    finally:
        view.remove(keepout, dockable=False)
    return m.target.tolist(), m.landing_cell.tolist()


@settings(max_examples=40, deadline=None)
@given(
    st.integers(0, 10_000),
    st.integers(-3, 14),
    st.integers(-3, 7),
    st.sets(st.integers(0, 40), max_size=12),
)
def test_local_keepout_gives_the_moves_of_the_whole_one(room, starts, pick, x, y, filled):
    # standing by (or on the floor among) the pieces, where the keepout matters
    start = starts[pick % len(starts)]
    state = MetamoduleState(start.type_name, start.config, start.fixed_end, start.rot, (x, y, 0))
    orders = sorted({o % len(room.seeds) for o in filled})
    taken = {tuple(c) for o in orders for c in room.seeds[o].cells}
    assume(not taken & set(cell_tuples(state.cells())))
    ctl = _controller(room, state)
    for order in orders:
        seed = room.seeds[order]
        ctl.receive(SeedTaken(9, 0.0, order), 0.0)
        ctl.receive(SeedFilled(9, 0.0, order, seed.cells), 0.0)
    k = ctl.knowledge
    local = StandOff(k, OpenFloor(k)).keepout()
    whole = _whole_keepout(ctl)
    near = np.abs(whole - np.asarray(state.cell)).max(axis=1) <= 4
    assert sorted(cell_tuples(local)) == sorted(cell_tuples(whole[near]))
    assert _moves(ctl, local) == _moves(ctl, whole)


def test_the_floor_field_goes_round_the_other_pieces(room, starts):
    ctl = _controller(room, starts[0])
    k = ctl.knowledge
    first_cube_seed = 0
    mask, field = OpenFloor(k)._floor_field(first_cube_seed)
    lo = k.view.lo
    stool = [s for s in room.seeds if room.groups[s.order] == 1]
    legs = {(c[0], c[1]) for s in stool for c in s.cells if c[2] == 0}
    assert legs
    for x, y in legs:
        assert mask[x - lo[0], y - lo[1]], f"the stool's leg at {(x, y)} is not in the way"
    # the cube's own later seeds are not in its first seed's way
    cube_later = {(c[0], c[1]) for s in room.seeds[1:4] for c in s.cells if c[2] == 0}
    assert not all(mask[x - lo[0], y - lo[1]] for x, y in cube_later - legs)
    assert field.max() > 0
