"""Table I's collision count: one per pair of metamodules that met, not one per retry."""

from __future__ import annotations

import pytest

from planner.worlds.collisions import colliding_pairs, pair_collisions


def _bump(t: float, mover: int, other: int) -> dict:
    # the lattice world's collision_log entry
    return {"time": t, "metamodules": [mover, other], "cells": [[0, 0, 0]]}


def test_one_pair_retrying_over_several_steps_is_one_collision():
    # 2 steps into 0 five times over 4 s, then 0 steps into 2 (the same pair, either way round)
    log = [_bump(10.0 + k, 2, 0) for k in range(5)] + [_bump(15.0, 0, 2)]
    assert pair_collisions(log) == 1
    assert colliding_pairs(log) == [(0, 2)]


def test_two_pairs_are_two_collisions():
    log = [_bump(1.0, 1, 3), _bump(2.0, 1, 3), _bump(2.5, 2, 1), _bump(3.0, 3, 1)]
    assert pair_collisions(log) == 2
    assert colliding_pairs(log) == [(1, 2), (1, 3)]


def test_no_bumps_no_collisions_and_a_bad_entry_is_named():
    assert pair_collisions([]) == 0
    with pytest.raises(ValueError, match=r"between two metamodules, got \[4, 4\]"):
        pair_collisions([_bump(1.0, 4, 4)])
