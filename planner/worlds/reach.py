"""How far each broadcast reaches, in cells between fixed ends, for every world.

A message reaches the metamodules whose fixed-end cell is within its reach of the sender's
(Euclidean distance in cells); seed news reaches everyone. docs/assembly.md explains the ranges.
"""

from __future__ import annotations

import math

import numpy as np

from planner.control.force import RANGE_CELLS
from planner.control.messages import (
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

EVERYONE = math.inf
"""The reach of seed news: every other metamodule hears it."""
RESERVE_RANGE_CELLS = 9.0
"""Reservation messages reach this far: two clouds can share a cell up to ~8.7 cells apart."""
RELEASE_RANGE_CELLS = RESERVE_RANGE_CELLS + 4.0
"""A Release goes out after the move, from the new fixed end (at most ~3 cells on): it must
reach everyone who heard the Reserve."""

REACH_CELLS: dict[type, float] = {
    SeedTaken: EVERYONE,
    SeedFilled: EVERYONE,
    Leaving: EVERYONE,
    Left: EVERYONE,
    Parked: EVERYONE,
    Reserve: RESERVE_RANGE_CELLS,
    MakeWay: RESERVE_RANGE_CELLS,
    Release: RELEASE_RANGE_CELLS,
    Status: RANGE_CELLS,
}
"""Reach (cells) of each message type."""


def reach_cells(msg: Message) -> float:
    """How far ``msg`` reaches (cells); EVERYONE for seed news."""
    return REACH_CELLS[type(msg)]


def squared_distances(feet: np.ndarray, sender: int) -> np.ndarray:
    """Squared distances (cells^2, float64) from ``feet[sender]`` to every row of ``feet``
    ((N, 3) integer fixed-end cells); inf for the sender itself, who never hears itself.

    The squares of integer offsets are exact integers, and sqrt is correctly rounded and
    monotone, so ``d2 <= r * r`` decides exactly as ``norm(offset) <= r`` does for the
    integral reaches of REACH_CELLS."""
    d2 = ((feet - feet[sender]) ** 2).sum(axis=1).astype(np.float64)
    d2[sender] = np.inf
    return d2


def hearers(d2: np.ndarray, reach: float) -> list[int]:
    """Metamodules within ``reach`` cells, given the ``squared_distances`` ``d2`` (ascending)."""
    if reach == EVERYONE:
        return np.flatnonzero(d2 < np.inf).tolist()
    return np.flatnonzero(d2 <= reach * reach).tolist()


__all__ = [
    "EVERYONE",
    "RANGE_CELLS",
    "REACH_CELLS",
    "RELEASE_RANGE_CELLS",
    "RESERVE_RANGE_CELLS",
    "hearers",
    "reach_cells",
    "squared_distances",
]
