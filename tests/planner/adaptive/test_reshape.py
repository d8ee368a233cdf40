"""Reshape plans and runs: a piece into itself, chair into table (supported at every step, by
replay of the trace), a move, and the from-scratch baseline."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

from planner.adaptive import folded_state, plan_reshape, run_reshape
from planner.io.templates import load_template
from planner.recipes.for_assembly import assembly_recipe
from planner.worlds.starts import rows_beside

pytestmark = pytest.mark.usefixtures("cloud_tables")


def _recipe(name: str):
    return assembly_recipe(load_template(name).cells, "SRZ", name=name)


def _pool(old, new_cells, extra: int = 0):
    every = np.array(list(old.cells) + [tuple(c) for c in new_cells])
    return rows_beside(every, old.type_name, 2 * (len(old.seeds) + len(new_cells) // 4) + extra)


def test_folded_state_holds_the_seeds_cells():
    chair = _recipe("chair")
    for s in chair.seeds:
        assert folded_state("SRZ", s).cells().tolist() == [list(c) for c in s.cells]


def test_a_piece_reshaped_into_itself_keeps_every_metamodule_and_moves_none():
    chair = _recipe("chair")
    r = run_reshape(chair, chair.cells, _pool(chair, chair.cells), baseline=False)
    assert r.success
    assert r.fields["kept_metamodules"] == len(chair.seeds)
    assert r.fields["leaving_metamodules"] == 0
    assert r.result.moves_total == 0


def _supported_at_every_step(plan, result) -> None:
    """Replay: the metamodules standing as structure (kept, leavers not yet gone, seeds filled)
    form parts that each touch the floor, after every transition."""
    roles = plan.plan.roles
    settled: dict[int, set[tuple[int, ...]]] = {
        i: set(map(tuple, s.cells().tolist()))
        for i, (s, r) in enumerate(zip(plan.starts, roles, strict=True))
        if r.built is not None or r.leave
    }
    for rec in result.trace:
        if rec.collided:
            continue
        i = rec.metamodule
        if rec.kind == "fold":
            settled[i] = set(map(tuple, rec.cells_after))
        else:
            settled.pop(i, None)
        cells = set().union(*settled.values()) if settled else set()
        seen: set[tuple[int, ...]] = set()
        for c in cells:
            if c in seen:
                continue
            part, todo = {c}, deque([c])
            while todo:
                x = todo.popleft()
                for d in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)):
                    y = (x[0] + d[0], x[1] + d[1], x[2] + d[2])
                    if y in cells and y not in part:
                        part.add(y)
                        todo.append(y)
            seen |= part
            assert min(p[2] for p in part) == 0, (
                f"a part hangs after {rec.t_end:.1f} s: {sorted(part)[:4]}"
            )


@pytest.mark.slow
def test_chair_into_table_keeps_the_structure_supported_and_beats_starting_over():
    chair = _recipe("chair")
    table = [tuple(c) for c in load_template("table").cells]
    pool = _pool(chair, table)
    plan = plan_reshape(chair, table, pool, [s.cell for s in pool[len(pool) // 2 :]])
    assert plan.leaving, "a table is not a chair: some metamodules must leave"
    r = run_reshape(chair, table, pool, seed=0)
    assert r.success and r.result.collisions == 0
    assert r.result.seeds_filled == len(plan.recipe.seeds)
    _supported_at_every_step(plan, r.result)
    assert r.fields["moves_from_scratch"] > 0
    assert r.result.moves_total <= 0.6 * r.fields["moves_from_scratch"]


@pytest.mark.slow
def test_moving_a_piece_rebuilds_it_at_the_new_place():
    cube = _recipe("cube16")
    moved = [(i + 6, j, k) for i, j, k in cube.cells]
    r = run_reshape(cube, moved, _pool(cube, moved), baseline=False)
    assert r.success and r.result.collisions == 0
    assert sorted(map(tuple, r.result.final_cells)) == sorted(moved)


def test_same_seed_same_reshape():
    cube = _recipe("cube16")
    moved = [(i + 6, j, k) for i, j, k in cube.cells]
    a = run_reshape(cube, moved, _pool(cube, moved), seed=3, baseline=False)
    b = run_reshape(cube, moved, _pool(cube, moved), seed=3, baseline=False)
    assert [t.as_json() for t in a.result.trace] == [t.as_json() for t in b.result.trace]


@pytest.mark.parametrize("seed", [6, 17])
def test_leavers_stand_up_in_their_slots_so_the_next_one_gets_in(seed):
    # chair -> stool sends three leavers to three slots in a row, 3 cells apart: lying on its
    # slot the first reached across the next one, and that parker swung short of it for good
    chair = _recipe("chair")
    stool = list(load_template("stool").cells)
    pool = _pool(chair, stool, 8)
    r = run_reshape(chair, stool, pool, seed=seed, baseline=False)
    assert r.success and r.result.collisions == 0
    assert r.fields["parked"] == r.fields["to_storage"] == 3
    slots = {tuple(s.cell[:2]) for s in pool}
    last = {t.metamodule: t for t in r.result.trace if not t.collided}
    parked = [t.cells_after for t in last.values() if tuple(t.cells_after[0][:2]) in slots]
    assert len(parked) == 3
    for cells in parked:  # a column over the slot
        assert sorted(c[2] for c in cells) == [0, 1, 2, 3]
        assert {tuple(c[:2]) for c in cells} == {tuple(cells[0][:2])}
