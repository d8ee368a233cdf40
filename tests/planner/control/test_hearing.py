"""What a controller hears and keeps: its neighbours' status, their memory, the seeds."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from planner.control import Controller, SeedFilled, SeedTaken, Status, cell_tuples
from planner.worlds.assemble import default_starts, world_grid


def _pair(recipe):
    starts = default_starts(recipe, 2)
    grid = world_grid(recipe, starts)
    ours = Controller(0, starts[0], recipe, "reserve", grid, np.random.default_rng(0))
    paper = Controller(0, starts[0], recipe, "greedy", grid, np.random.default_rng(0))
    hello = Status(1, 0.0, starts[1].cell, cell_tuples(starts[1].cells()), 9.0, False)
    return ours, paper, hello


def test_a_new_neighbour_gets_a_status_in_reply(cube_recipe):
    ours, paper, hello = _pair(cube_recipe)
    reply = ours.receive(hello, 0.0)
    assert len(reply) == 1 and isinstance(reply[0], Status) and reply[0].sender == 0
    assert ours.receive(hello, 1.0) == []  # known now: no second reply
    assert ours.receive(hello, 1.0 + 6.0) != []  # forgotten after memory_s: a reply again
    assert paper.receive(hello, 0.0) == []  # the paper's strategies only listen


def test_a_neighbour_that_moved_unheard_gets_a_status_in_reply(cube_recipe):
    # heard 1 s ago, well within memory_s: no reply while it stands still or moved just now,
    # one when it comes back with new cells after more than greet_gap_s unheard
    ours, paper, hello = _pair(cube_recipe)
    ours.receive(hello, 0.0)
    assert ours.receive(hello, 3.0) == []  # the same cells
    cells = tuple((c[0] + 1, c[1], c[2]) for c in hello.cells)
    moved = replace(hello, time=3.5, foot=cells[0], cells=cells)
    assert ours.receive(moved, 4.0) == []  # heard 1 s before: it knew us
    back = replace(hello, time=7.0)
    reply = ours.receive(back, 7.0)
    assert len(reply) == 1 and reply[0].sender == 0
    paper.receive(hello, 0.0)
    assert paper.receive(back, 7.0) == []


def test_ours_remembers_a_neighbour_for_memory_s_the_paper_for_one_decision(cube_recipe):
    ours, paper, hello = _pair(cube_recipe)
    for ctl in (ours, paper):
        ctl.receive(hello, 0.0)
        assert [n.sender for n in ctl.neighbours(0.5)] == [1]
    ours.decide(0.5)
    paper.decide(0.5)
    assert [n.sender for n in ours.neighbours(4.0)] == [1]
    assert paper.neighbours(4.0) == []  # heard before its last decision
    assert ours.neighbours(5.5) == []  # older than memory_s


def test_seed_messages_activate_the_next_seed(cube_recipe):
    ours, _, _ = _pair(cube_recipe)
    first = cube_recipe.seeds[0]
    assert ours.hearing.active_seed() == 0
    ours.receive(SeedTaken(3, 1.0, 0, frozenset({(0, 0, 5)})), 1.0)
    assert ours.hearing.active_seed() == 1 and not ours.hearing.seed_ready(1)
    assert ours.hearing.clear_cells((0, 0, 0)) == {(0, 0, 5)}
    assert ours.hearing.clear_cells((0, 20, 0)) == set()  # beyond what a decision reads
    ours.receive(SeedFilled(3, 2.0, 0, first.cells), 2.0)
    assert ours.hearing.seed_ready(1) and ours.hearing.clear_cells((0, 0, 0)) == set()
    assert ours.view.blocked(np.array(first.cells)).all()
