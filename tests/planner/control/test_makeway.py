"""Ours: a leader whose way in only its neighbours block asks them to make way."""

from __future__ import annotations

import pytest

from planner.control import MakeWay, Move, Status, Wait, cell_tuples
from planner.navigation.moves import MetamoduleState


@pytest.fixture
def walled_in_leader(cube_recipe, at_last_seed):
    """walled_in_leader(ds): (seed, state, d, wall cells, decision, messages) of a metamodule
    with priority at the cube's last seed, d steps from an arrival by the map (the first of
    ``ds`` where this works), in a configuration the map holds there, with a neighbour behind
    it in priority standing in every way closer it would take: its way blocked by neighbours
    alone."""

    def find(ds):
        k = len(cube_recipe.seeds) - 1
        probe = at_last_seed(MetamoduleState("SRZ", 0, 0, 0, (-9, 0, 0)))
        steps, held = probe.seeds.approach_map(k), probe.seeds.map_configs(k)
        for d, pose in sorted((dq, q) for q, dq in steps.items() if dq in ds and q in held):
            state = MetamoduleState("SRZ", held[pose][0], *pose)
            own = set(cell_tuples(state.cells()))
            wall: set = set()
            for _ in range(30):
                ctl = at_last_seed(state)
                ctl.receive(Status(7, 0.9, state.cell, tuple(sorted(wall)), 100.0), 0.9)
                decision, out = ctl.decide(1.0)
                if isinstance(decision, Wait):
                    if wall:
                        return k, state, d, wall, decision, out
                    break
                a = decision.after
                new = set(cell_tuples(decision.cloud)) - own - wall
                if not new or not (
                    decision.kind == "turn" or steps.get((a.fixed_end, a.rot, a.cell), 99) < d
                ):
                    break  # a way within its own cells, or not a way closer
                wall |= new
        raise AssertionError("no pose to wall in")

    return find


def test_a_leader_whose_way_in_only_neighbours_block_asks_them_to_make_way(
    walled_in_leader, at_last_seed
):
    # the sofa's near arm: the one with priority stood 1 to 5 steps from the seed, its way in
    # blocked by metamodules standing off round it, and swung between two poses for 300 s
    # (here within local_steps, where it plans the way in exactly; on the cube's open floor
    # farther out most steps closer sweep only the metamodule's own cells, which no
    # neighbour can block)
    k, state, d, wall, decision, out = walled_in_leader((1, 2, 3))
    assert "make way" in decision.reason, decision
    asks = [m for m in out if isinstance(m, MakeWay)]
    assert len(asks) == 1 and asks[0].seed == k and asks[0].key < 100.0
    assert asks[0].cells & wall and not asks[0].cells & set(cell_tuples(state.cells()))
    # asked again at once: it waits without sending the request again
    ctl = at_last_seed(state)
    ctl.receive(Status(7, 0.9, state.cell, tuple(sorted(wall)), 100.0), 0.9)
    ctl.decide(1.0)
    again, out2 = ctl.decide(1.5)
    assert isinstance(again, Wait) and not [m for m in out2 if isinstance(m, MakeWay)]
    # given up handover_s after the first request for the same cells: it decides as usual
    late = 1.0 + ctl.params.handover_s + 1.0
    ctl.receive(Status(7, late - 0.1, state.cell, tuple(sorted(wall)), 100.0), late - 0.1)
    _, out3 = ctl.decide(late)
    assert not [m for m in out3 if isinstance(m, MakeWay)]


def test_a_metamodule_asked_to_make_way_steps_out_of_the_cells(cube_recipe, at_last_seed):
    k = len(cube_recipe.seeds) - 1
    state = MetamoduleState("SRZ", 1210, 1, 7, (3, 2, 0))
    own = set(cell_tuples(state.cells()))

    def asked(key: float, until: float, seed: int = k):
        ctl = at_last_seed(state)
        ctl.receive(MakeWay(0, 0.5, seed, frozenset(own), until, key), 0.5)
        return ctl

    ctl = asked(-1.0, 20.0)  # asked by one with priority over it
    assert ctl.strategy.makeway.honoured(k, 1.0) == own
    out, _ = ctl.decide(1.0)
    assert isinstance(out, Move), out
    assert len(set(cell_tuples(out.after.cells())) & own) < len(own)
    # not honoured: a request from one behind it, one that lapsed, one for another seed
    for key, until, seed in ((1e9, 20.0, k), (-1.0, 0.8, k), (-1.0, 20.0, k - 1)):
        assert asked(key, until, seed).strategy.makeway.honoured(k, 1.0) == set()
