"""Ours: priority by approach steps, and its hand-over."""

from __future__ import annotations

from planner.control import DEFAULT_PARAMS, Status
from planner.navigation.moves import MetamoduleState


def test_priority_keeps_its_best_key_while_stepping_back(controller):
    # the table's seed 7 (seeds 9 and 41): the one with priority stepped between map distances
    # 2 and 3 to get round; at 3 a neighbour at 3 with a lower id took priority, back at 2 it
    # took it again, and every swap restarted its 45 s hand-over clock (100 s without a
    # hand-over, then a dead-lock). It keeps its best key while it has priority, and hands
    # over handover_s after its last new best.
    def rival(t):
        return Status(0, t, (-3, 1, 0), tuple((-3, 1, z) for z in range(4)), 3.0)

    ctl = controller(MetamoduleState("SRZ", 87, 0, 6, (2, 2, 0)), [rival(0.0)])
    priority = ctl.strategy.priority
    assert priority.base_key() == 2.0
    ctl.decide(0.5)
    assert priority.rank(ctl.neighbours(0.5)) == 0
    ctl.state = MetamoduleState("SRZ", 300, 1, 7, (2, 3, 0))  # one step back
    assert priority.base_key() == 3.0
    ctl.receive(rival(1.5), 1.5)
    ctl.decide(2.0)
    assert priority.rank(ctl.neighbours(2.0)) == 0
    assert ctl.status(2.0).seed_distance == 2.0
    late = 0.5 + DEFAULT_PARAMS.handover_s + 1.0
    ctl.receive(rival(late - 0.5), late - 0.5)
    ctl.decide(late)
    assert ctl.status(late).seed_distance == 3.0 + DEFAULT_PARAMS.yield_cost
    assert priority.rank(ctl.neighbours(late)) == 1


def test_off_the_map_the_key_is_off_map_plus_the_distance(controller):
    ctl = controller(MetamoduleState("SRZ", 0, 0, 0, (-12, 0, 0)))
    distance = ctl.knowledge.seed_distance(0)
    assert ctl.strategy.priority.base_key() == DEFAULT_PARAMS.off_map + distance
    assert ctl.status(0.5).seed_distance == DEFAULT_PARAMS.off_map + distance
