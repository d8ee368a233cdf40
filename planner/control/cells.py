"""Cells as the controller compares them: tuples of Python ints, and poses as map keys."""

from __future__ import annotations

import math
from typing import cast

import numpy as np
from numpy.typing import ArrayLike

from planner.control.messages import Cell
from planner.navigation.moves import MetamoduleState

Pose = tuple[int, int, Cell]
"""(fixed end, orientation, fixed-end cell): a key of an approach map."""
PoseConfig = tuple[int, int, Cell, int]
"""(fixed end, orientation, fixed-end cell, configuration)."""
DeadEnd = tuple[int, int, int, Cell, int]
"""(seed order, fixed end, orientation, fixed-end cell, configuration) with no way in."""


def cell_tuples(arr: ArrayLike) -> tuple[Cell, ...]:
    """The (n, 3) cells of ``arr`` as tuples of ints (floats truncate toward zero, as int()
    does)."""
    a = np.asarray(arr).reshape(-1, 3)
    if a.dtype.kind not in "iu":
        a = a.astype(np.int64)
    return cast(tuple[Cell, ...], tuple(map(tuple, a.tolist())))


def cell_distance(a, b) -> float:
    """Euclidean distance between two integer cells; equal to np.linalg.norm of their
    difference (the sum of squares is exact), without its overhead."""
    return math.sqrt(sum((int(x) - int(y)) ** 2 for x, y in zip(a, b, strict=True)))


def as_cell(cell) -> Cell:
    """``cell`` (any sequence of three ints) as a tuple."""
    return cast(Cell, tuple(cell))


def pose_of(state: MetamoduleState) -> Pose:
    """``state``'s key on an approach map."""
    return (state.fixed_end, state.rot, as_cell(state.cell))


def pose_config(state: MetamoduleState) -> PoseConfig:
    """``state``'s pose and configuration (what a dead end is remembered by)."""
    return (state.fixed_end, state.rot, as_cell(state.cell), state.config)
