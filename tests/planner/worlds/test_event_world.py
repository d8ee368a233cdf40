"""The event loop shared by the worlds: one reach table, decided exactly by integer distances."""

from __future__ import annotations

import math
import typing

import numpy as np
import pytest

from planner.control.messages import (
    Freed,
    Leaving,
    Left,
    MakeWay,
    Message,
    Parked,
    Release,
    Reserve,
    SeedFilled,
    SeedTaken,
    Status,
)
from planner.worlds.reach import (
    EVERYONE,
    RANGE_CELLS,
    REACH_CELLS,
    RELEASE_RANGE_CELLS,
    RESERVE_RANGE_CELLS,
    hearers,
    reach_cells,
    squared_distances,
)

MESSAGES: list[Message] = [
    Status(0, 0.0, (0, 0, 0), ((0, 0, 0),), 1.0),
    SeedTaken(0, 0.0, 3),
    SeedFilled(0, 0.0, 3, ((0, 0, 0),)),
    Reserve(0, 0.0, frozenset(), 1.0),
    Release(0, 0.0),
    MakeWay(0, 0.0, 3, frozenset(), 1.0, 2.0),
    Leaving(0, 0.0, ((0, 0, 0),)),
    Left(0, 0.0),
    Parked(0, 0.0, ((0, 0, 0),)),
    Freed(0, 0.0, 3),
]


def slow_hearers(feet: np.ndarray, sender: int, msg: Message) -> list[int]:
    """The obvious loop: everyone else for seed news (and adaptive furniture's), else those within the message's range
    by the Euclidean norm."""
    out = []
    for j in range(len(feet)):
        if j == sender:
            continue
        if isinstance(msg, (SeedTaken, SeedFilled, Leaving, Left, Parked, Freed)):
            out.append(j)
            continue
        if isinstance(msg, (Reserve, MakeWay)):
            reach = RESERVE_RANGE_CELLS
        elif isinstance(msg, Release):
            reach = RELEASE_RANGE_CELLS
        else:
            reach = RANGE_CELLS
        if np.linalg.norm(np.subtract(feet[j], feet[sender])) <= reach:
            out.append(j)
    return out


def test_every_message_type_has_a_reach():
    assert set(REACH_CELLS) == set(typing.get_args(Message))
    assert {type(m) for m in MESSAGES} == set(typing.get_args(Message))
    assert reach_cells(MESSAGES[1]) == reach_cells(MESSAGES[2]) == EVERYONE == math.inf


def _feet_on_the_boundaries(sender_cell: tuple[int, int, int]) -> np.ndarray:
    """Fixed ends at, just inside and just outside every reach (and random ones)."""
    offsets = [(0, 0, 0)]
    for r in (8, 9, 13):
        offsets += [(r, 0, 0), (r + 1, 0, 0), (0, -r, 0), (0, 0, r - 1)]
    offsets += [(4, 4, 4), (5, 5, 5), (12, 4, 3), (3, 4, 12), (5, 12, 0), (6, 6, 7), (6, 7, 7)]
    offsets += [(2, 3, 6), (1, 4, 8), (8, 1, 4), (7, 4, 4), (9, 1, 0), (12, 5, 1)]
    rng = np.random.default_rng(0)
    offsets += [tuple(v) for v in rng.integers(-15, 16, size=(300, 3)).tolist()]
    return np.asarray(sender_cell, dtype=np.int64) + np.array(offsets, dtype=np.int64)


@pytest.mark.parametrize("msg", MESSAGES, ids=lambda m: type(m).__name__)
def test_the_reach_table_picks_whom_the_slow_loop_picks(msg):
    feet = _feet_on_the_boundaries((-20, 7, 0))
    for sender in (0, 1, 57, len(feet) - 1):
        d2 = squared_distances(feet, sender)
        assert hearers(d2, reach_cells(msg)) == slow_hearers(feet, sender, msg)


@pytest.mark.parametrize("reach", sorted(set(REACH_CELLS.values()) - {EVERYONE}))
def test_squared_distances_decide_as_norms_for_every_integer_square(reach):
    # every integer squared distance a world box can hold near the reach: beyond, both say no
    d2 = np.arange(0, 40 * 40 * 3, dtype=np.int64)
    by_norm = np.sqrt(d2.astype(np.float64)) <= reach
    assert (by_norm == (d2.astype(np.float64) <= reach * reach)).all()
    assert reach == int(reach)


def test_the_kept_feet_are_the_feet_the_metamodules_stand_on(monkeypatch, cloud_tables):
    """EventWorld._feet, kept up to date by _moved, against the array rebuilt from every
    controller, at every broadcast of a whole assembly."""
    from planner.io.templates import load_template
    from planner.recipes.solver import solve_recipe
    from planner.worlds.assemble import run_assembly
    from planner.worlds.base import EventWorld

    kept = EventWorld._feet
    checked = [0]

    def checking(self):
        feet = kept(self)
        assert (feet == np.array([c.state.cell for c in self.ctl], dtype=np.int64)).all()
        checked[0] += 1
        return feet

    monkeypatch.setattr(EventWorld, "_feet", checking)
    recipe = solve_recipe(load_template("cube16").cells, "SRZ", time_limit_s=30.0)
    result = run_assembly(recipe, "reserve", seed=3)
    assert result.success and checked[0] > 100
