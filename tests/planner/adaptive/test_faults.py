"""Faults: drawn by the seed, noticed by silence alone, a dead metamodule's seed taken again."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from planner.adaptive import (
    WorldJob,
    draw_faults,
    failure_report,
    lattice_engine,
    plan_reshape,
    run_pieces,
)
from planner.control.hearing import Hearing
from planner.control.messages import SeedTaken, Status
from planner.control.params import DEFAULT_PARAMS
from planner.io.templates import load_template
from planner.navigation.occupancy import OccupancyGrid
from planner.recipes.for_assembly import assembly_recipe
from planner.worlds.starts import default_starts, rows_beside

pytestmark = pytest.mark.usefixtures("cloud_tables")


@given(st.integers(0, 8), st.integers(8, 80), st.integers(0, 2**31 - 1), st.integers(1, 60))
def test_faults_are_drawn_by_the_seed(fail, n, seed, seeds):
    a = draw_faults(fail, n, seed, seeds)
    assert a == draw_faults(fail, n, seed, seeds)
    assert len(a) == fail and all(0 <= i < n for i in a)
    assert all(0 < t <= 10 + 15 * seeds for t in a.values())


def test_more_faults_than_metamodules_is_an_error():
    with pytest.raises(ValueError, match="fail must be 0 to 3"):
        draw_faults(4, 3, 0, 1)


def _cube():
    return assembly_recipe(load_template("cube16").cells, "SRZ", name="cube16")


def test_fault_injection_is_reproducible_by_seed():
    cube = _cube()
    pool = default_starts(cube, len(cube.seeds) + 2)
    a = run_pieces([cube], ["cube"], pool, seed=5, fail=2)
    b = run_pieces([cube], ["cube"], pool, seed=5, fail=2)
    assert a.fields["failures"] == b.fields["failures"]
    assert [t.as_json() for t in a.result.trace] == [t.as_json() for t in b.result.trace]
    assert a.fields["failures"]["injected"] == 2
    c = run_pieces([cube], ["cube"], pool, seed=6, fail=2)
    assert c.fields["failures"]["metamodules"] != a.fields["failures"]["metamodules"] or (
        c.fields["failures"]["times_s"] != a.fields["failures"]["times_s"]
    )


def test_a_silent_neighbour_is_presumed_dead_and_its_seed_freed():
    cube = _cube()
    grid = OccupancyGrid((-10, -10, 0), (30, 30, 10))
    h = Hearing(0, cube, grid)
    h.take_in(Status(1, 0.0, (0, 0, 0), ((0, 0, 0), (0, 0, 1), (0, 0, 2), (0, 0, 3)), 3.0), 0.0)
    h.take_in(SeedTaken(1, 0.0, 0), 0.0)
    assert h.active_seed() == 1
    h.watch(10.0, (1, 0, 0), silence_s=20.0, seed_timeout_s=45.0)
    assert not h.dead and h.active_seed() == 1
    h.watch(30.0, (1, 0, 0), silence_s=20.0, seed_timeout_s=45.0)
    assert 1 in h.dead and grid.blocked(np.array([[0, 0, 2]]))[0]
    h.watch(50.0, (1, 0, 0), silence_s=20.0, seed_timeout_s=45.0)
    assert h.active_seed() == 0  # free again: a spare may take it
    h.take_in(Status(1, 51.0, (0, 0, 0), ((0, 0, 0), (0, 0, 1), (0, 0, 2), (0, 0, 3)), 3.0), 51.0)
    assert 1 not in h.dead and not grid.blocked(np.array([[0, 0, 2]]))[0]  # alive after all


def test_a_dead_ones_stale_cells_where_the_watcher_stands_are_not_obstacles():
    """The last status of one that stopped can be a step old: the watcher may stand in those
    cells since (an obstacle in its own cells would leave it no move for ever); a bump near
    them finds where the dead one is, and that stays an obstacle."""
    cube = _cube()
    grid = OccupancyGrid((-10, -10, 0), (30, 30, 10))
    h = Hearing(0, cube, grid)
    old = ((4, 0, 0), (5, 0, 0), (6, 0, 0), (7, 0, 0))
    h.take_in(Status(1, 0.0, (4, 0, 0), old, 3.0), 0.0)
    own = {(6, 0, 0), (7, 0, 0), (8, 0, 0), (9, 0, 0)}
    h.watch(30.0, (6, 0, 0), silence_s=20.0, seed_timeout_s=45.0, own=own)
    assert 1 in h.dead
    assert grid.blocked(np.array([[4, 0, 0], [5, 0, 0]])).all()
    assert not grid.blocked(np.array(sorted(own))).any()
    h.touched(31.0, [(5, 1, 0), (5, 1, 1)])  # where it stepped to before it stopped
    h.watch(80.0, (6, 0, 0), silence_s=20.0, seed_timeout_s=45.0, own=own)
    assert grid.blocked(np.array([[5, 1, 0], [5, 1, 1]])).all()  # not let go as a bump is
    h.touched(32.0, [(15, 15, 0)])  # far from any dead one: a bump, let go after a while
    h.watch(90.0, (6, 0, 0), silence_s=20.0, seed_timeout_s=45.0, own=own)
    assert not grid.blocked(np.array([[15, 15, 0]]))[0]
    h.take_in(Status(1, 91.0, (4, 0, 0), old, 3.0), 91.0)  # alive after all: all of it freed
    assert not grid.blocked(np.array([[4, 0, 0], [5, 1, 0], [5, 1, 1]])).any()


@pytest.mark.slow
def test_a_dead_metamodules_seed_is_taken_by_a_spare():
    """A leaver given a new seed stops right after it has left: the others notice its silence,
    free its seed, and a spare from storage fills it."""
    chair = assembly_recipe(load_template("chair").cells, "SRZ", name="chair")
    table = [tuple(c) for c in load_template("table").cells]
    every = np.array(list(chair.cells) + table)
    pool = rows_beside(every, "SRZ", 60)
    plan = plan_reshape(chair, table, pool, [s.cell for s in pool[30:]], spares=1)
    params = dataclasses.replace(DEFAULT_PARAMS, fault_watch=True)
    job = WorldJob(plan.recipe, plan.starts, plan.plan, params=params, around=every)
    clean = lattice_engine(job)
    assert clean.result.success
    victim = next(i for i, r in enumerate(plan.plan.roles) if r.claim is not None and r.turn == 0)
    path = plan.plan.roles[victim].leave
    t_left = next(
        rec.t_end
        for rec in clean.result.trace
        if rec.metamodule == victim
        and not rec.collided
        and rec.cells_after == path[-1].cells().tolist()
    )
    run = lattice_engine(dataclasses.replace(job, faults={victim: t_left + 0.2}))
    report = failure_report(run, {victim: t_left + 0.2}, plan.plan.claims)
    assert run.dead == {victim: pytest.approx(run.dead[victim])}
    assert report["seeds_retaken"] == 1, report
    claimed = plan.plan.roles[victim].claim
    filler = {s: i for i, s in run.seed_of.items()}
    assert claimed in filler and filler[claimed] != victim
    assert filler[claimed] >= len(chair.seeds)  # a spare from storage
    # the run goes on past it (whether it finishes depends on where the dead one stands:
    # here by the way in to a later seed, docs/adaptive.md)
    assert run.result.seeds_filled > claimed


def test_a_dead_one_in_an_unbuilt_seed_closes_it_for_good():
    """The report tells the runs no controller could finish: a dead metamodule stands in the
    cells of a seed never filled."""
    from typing import cast

    from planner.adaptive import WorldRun, closed_by_dead
    from planner.adaptive.reshape import folded_state
    from planner.navigation.moves import MetamoduleState
    from planner.worlds.results import AssemblyResult

    cube = _cube()
    last = cube.seeds[-1]
    folded = folded_state("SRZ", last)
    far = default_starts(cube, 1)[0]

    def run(dead_state: MetamoduleState) -> WorldRun:
        filled = {i: s.order for i, s in enumerate(cube.seeds[:-1])}
        states = tuple(folded for _ in filled) + (dead_state,)
        return WorldRun(
            result=cast(AssemblyResult, None),
            states=states,
            dead={len(states) - 1: 40.0},
            takers={},
            done=tuple(filled),
            seed_of=filled,
            parked=frozenset(),
        )

    assert closed_by_dead(cube, run(folded)) == [
        {"seed": last.order, "why": "a dead metamodule in its cells"}
    ]
    assert closed_by_dead(cube, run(far)) == []
