"""Close to a seed: the exact last steps, and the dead ends they find."""

from __future__ import annotations

from planner.control import Move
from planner.navigation.moves import MetamoduleState


def test_a_configuration_with_no_way_in_is_not_a_way_in_again(cube_recipe, at_last_seed):
    # the chair's last seed (seed 41): the map put a pose 1 step from an arrival, but the
    # metamodule landed there in a configuration from which no exact plan (steps and turns)
    # gets in; it stepped out and back in, between map distances 1 and 6, for 300 s. A
    # configuration the exact plan failed from (with only the structure in the way) is
    # remembered, and a step landing in it is no longer worth its map distance.
    k = len(cube_recipe.seeds) - 1

    # A: 2 steps from an arrival by the map, no way in from its configuration
    ctl = at_last_seed(MetamoduleState("SRZ", 433, 1, 0, (-1, 0, 0)))
    assert ctl.strategy.priority.base_key() == 2.0
    ctl.decide(1.0)
    assert (k, 1, 0, (-1, 0, 0), 433) in ctl.knowledge.dead
    # farther out (5 steps by the map) the step the map prefers is not taken once its landing
    # is remembered as such
    steps, held = ctl.seeds.approach_map(k), ctl.seeds.map_configs(k)
    far = sorted(q for q, d in steps.items() if d == 5 and q in held)[0]
    start = MetamoduleState("SRZ", held[far][0], *far)
    first, _ = at_last_seed(start).decide(1.0)
    assert isinstance(first, Move)
    b = first.after
    assert 0 < steps[(b.fixed_end, b.rot, b.cell)] < 5
    other = at_last_seed(start)
    other.knowledge.dead.add((k, b.fixed_end, b.rot, b.cell, b.config))
    second, _ = other.decide(1.0)
    assert isinstance(second, Move)
    assert (second.after.cell, second.after.config) != (b.cell, b.config)


def test_close_in_the_first_move_is_the_start_of_an_exact_way_in(cube_recipe, at_last_seed):
    # within local_steps of an arrival by the map, the move taken is the first of a way the
    # exact search finds: a step the map puts closer, or a turn (foot kept)
    k = len(cube_recipe.seeds) - 1
    probe = at_last_seed(MetamoduleState("SRZ", 0, 0, 0, (-9, 0, 0)))
    steps, held = probe.seeds.approach_map(k), probe.seeds.map_configs(k)
    pose = sorted(q for q, d in steps.items() if d == 1 and q in held)[0]
    ctl = at_last_seed(MetamoduleState("SRZ", held[pose][0], *pose))
    decision, _ = ctl.decide(1.0)
    assert isinstance(decision, Move), decision
    if decision.kind == "step":
        a = decision.after
        assert steps[(a.fixed_end, a.rot, a.cell)] == 0
    else:
        assert decision.kind in ("turn", "fold")
