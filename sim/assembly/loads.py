"""Load cases of the furniture load test (docs/loadtest.md): what presses on the piece, and where.

A load case is frozen data: rigid bodies that rest on the piece (``RestingBody``, a seated
person), bodies pushed against it (``PushedPlate``, a back leaning on a backrest) and forces on
cells (``CellForce``, things standing on a table or a shelf, a point load). The built-ins find
their cells from the shape alone (``seat_cells``, ``backrest_cells``, ``top_cells``,
``shelf_levels``), so that they apply to any design.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

Cell = tuple[int, int, int]

G = 9.81
"""Gravity (m/s^2), as in the model (MuJoCo's default)."""

RAMP_S = 1.0
"""Every load rises linearly from 0 to its full value over this time (s)."""

HOLD_S = 5.0
"""... and is then held this long (s); what is measured is measured over the hold."""

BUILTIN_LOADS: tuple[str, ...] = ("person", "table", "shelf")
"""The built-in load cases of ``roombots loadtest --load`` (``point`` needs a cell and a force)."""


@dataclass(frozen=True)
class CellForce:
    """A force (N, world frame) at the centre of a cell's cube."""

    cell: Cell
    force: tuple[float, float, float]


@dataclass(frozen=True)
class RestingBody:
    """A rigid box of ``mass_kg`` resting by contact on the tops of ``cells`` (one z level): its
    weight rises over the ramp, and contact puts it where the piece holds it up."""

    cells: tuple[Cell, ...]
    mass_kg: float


@dataclass(frozen=True)
class PushedPlate:
    """A vertical plate on a slide along ``direction`` (a horizontal lattice axis, +-1), pushed
    by ``mass_kg`` x g against the faces of ``cells`` that look back along it."""

    cells: tuple[Cell, ...]
    direction: tuple[int, int, int]
    mass_kg: float


@dataclass(frozen=True)
class LoadCase:
    name: str
    forces: tuple[CellForce, ...] = ()
    bodies: tuple[RestingBody, ...] = ()
    plates: tuple[PushedPlate, ...] = ()

    def total_n(self) -> float:
        """The magnitude of all the load together at full value (N)."""
        f = sum(float(np.linalg.norm(c.force)) for c in self.forces)
        return f + G * sum(b.mass_kg for b in self.bodies) + G * sum(p.mass_kg for p in self.plates)


def _cells(cells) -> set[Cell]:
    return {(int(c[0]), int(c[1]), int(c[2])) for c in cells}


def top_cells(cells) -> dict[int, list[Cell]]:
    """The cells with no cell directly above them, by z level (sorted)."""
    s = _cells(cells)
    out: dict[int, list[Cell]] = {}
    for c in sorted(s):
        if (c[0], c[1], c[2] + 1) not in s:
            out.setdefault(c[2], []).append(c)
    return out


def seat_cells(cells) -> list[Cell]:
    """The seat: the z level with the most top cells (ties: the lower), and those top cells."""
    tops = top_cells(cells)
    if not tops:
        raise ValueError("load case: the shape has no cells")
    z = max(tops, key=lambda k: (len(tops[k]), -k))
    return tops[z]


def backrest_cells(cells, seat: list[Cell]) -> tuple[list[Cell], tuple[int, int, int] | None]:
    """The cells above the seat that a back leans on, and the direction of the lean (from the
    seat toward them): the horizontal lattice axis along which the cells above the seat lie
    furthest from the seat's centre. Cells above the seat that are off that side (arm rests)
    are not the backrest. (``[]``, None) when nothing rises above the seat."""
    z = seat[0][2]
    above = [c for c in _cells(cells) if c[2] > z]
    if not above:
        return [], None
    sc = np.mean(np.array(seat, dtype=np.float64)[:, :2], axis=0)
    ac = np.mean(np.array(above, dtype=np.float64)[:, :2], axis=0)
    off = ac - sc
    axis = int(np.argmax(np.abs(off)))
    if abs(off[axis]) < 0.5:
        return [], None  # arm rests on both sides only: nothing to lean back on
    sign = 1 if off[axis] > 0 else -1
    direction = (sign, 0, 0) if axis == 0 else (0, sign, 0)
    edge = max(c[axis] * sign for c in seat)  # the seat's edge toward the back
    back = sorted(c for c in above if c[axis] * sign > edge)
    lat = 1 - axis
    lo, hi = min(c[lat] for c in seat), max(c[lat] for c in seat)
    back = [c for c in back if lo <= c[lat] <= hi]
    return (back, direction) if back else ([], None)


def shelf_levels(cells, min_cells: int = 4) -> list[list[Cell]]:
    """The shelves: each z level with at least ``min_cells`` top cells (a board, not the top of
    a post), lowest first."""
    return [v for _, v in sorted(top_cells(cells).items()) if len(v) >= min_cells]


def person_load(cells, seat_kg: float = 80.0, back_kg: float = 15.0) -> LoadCase:
    """A seated person: a rigid body of ``seat_kg`` on the seat, ``back_kg`` against a backrest
    when there is one."""
    seat = seat_cells(cells)
    back, direction = backrest_cells(cells, seat)
    plates = () if direction is None else (PushedPlate(tuple(back), direction, back_kg),)
    return LoadCase("person", bodies=(RestingBody(tuple(seat), seat_kg),), plates=plates)


def spread(cells: list[Cell], mass_kg: float) -> tuple[CellForce, ...]:
    """``mass_kg`` of weight shared equally by ``cells``."""
    f = -G * mass_kg / len(cells)
    return tuple(CellForce(c, (0.0, 0.0, f)) for c in cells)


def table_load(cells, mass_kg: float = 20.0) -> LoadCase:
    """``mass_kg`` spread over the top: the top cells of the highest level."""
    tops = top_cells(cells)
    if not tops:
        raise ValueError("load case: the shape has no cells")
    return LoadCase("table", forces=spread(tops[max(tops)], mass_kg))


def shelf_load(cells, mass_kg: float = 10.0) -> LoadCase:
    """``mass_kg`` on each shelf, spread over its top cells."""
    forces: list[CellForce] = []
    for level in shelf_levels(cells):
        forces.extend(spread(level, mass_kg))
    if not forces:
        raise ValueError("load case shelf: the shape has no shelf (a level of 4 or more top cells)")
    return LoadCase("shelf", forces=tuple(forces))


def point_load(cell, force) -> LoadCase:
    """A force (N, world frame) at ``cell``."""
    c = (int(cell[0]), int(cell[1]), int(cell[2]))
    f = (float(force[0]), float(force[1]), float(force[2]))
    return LoadCase("point", forces=(CellForce(c, f),))


def builtin_load(name: Literal["person", "table", "shelf"] | str, cells) -> LoadCase:
    """The built-in load case ``name`` for the shape ``cells``."""
    if name == "person":
        return person_load(cells)
    if name == "table":
        return table_load(cells)
    if name == "shelf":
        return shelf_load(cells)
    raise ValueError(f"load: unknown load case {name!r} (one of {', '.join(BUILTIN_LOADS)})")


def ramp(t: float) -> float:
    """The fraction of the load applied at ``t`` s after the load starts."""
    return float(min(max(t / RAMP_S, 0.0), 1.0))


__all__ = [
    "BUILTIN_LOADS",
    "G",
    "HOLD_S",
    "RAMP_S",
    "CellForce",
    "LoadCase",
    "PushedPlate",
    "RestingBody",
    "backrest_cells",
    "builtin_load",
    "person_load",
    "point_load",
    "ramp",
    "seat_cells",
    "shelf_levels",
    "shelf_load",
    "spread",
    "table_load",
    "top_cells",
]
