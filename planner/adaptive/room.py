"""A room: a connector floor, walls and obstacles, a storage area, and pieces of furniture placed
on the floor at a position and a yaw in quarter turns (docs/formats.md, "Room").

The maths here is pure: placing cells and recipes (a quarter turn about +z and a translation,
which maps lattice placements onto lattice placements), the parking slots of the storage area,
and the geometric checks of a room. Reading and writing room files is planner.io.room_format.
"""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from planner.geometry.kinematics import FOOT
from planner.geometry.lattice import ROT_COMPOSE, rotation_index
from planner.geometry.metamodule import TYPE_NAMES
from planner.navigation.moves import MetamoduleState
from planner.recipes.errors import RecipeError
from planner.recipes.for_assembly import assembly_recipe, buildable_recipe
from planner.recipes.solver import Recipe, Seed, as_cell, as_seed_cells, check_shape
from planner.worlds.starts import START_SPACING, standing_pose

Cell = tuple[int, int, int]
Rect = tuple[int, int, int, int]
"""(i0, j0, i1, j1): floor cells i0 <= i < i1, j0 <= j < j1 (half-open, like set_floor)."""

YAWS = (0, 90, 180, 270)
"""Yaws a piece may take (degrees, counter-clockwise about +z)."""
MIN_GAP = 2
"""Free floor cells (in i and in j, diagonals included) required between a piece and another
piece, a wall or obstacle, or the storage area: room for a metamodule to walk past."""

_QUARTER = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]], dtype=np.int64)
"""A quarter turn counter-clockwise about +z: (i, j, k) -> (-j, i, k)."""


class RoomError(ValueError):
    """A room that is not valid, as data the studio can show: the field (a JSON path such as
    "pieces[2].at"), the piece (its name, or None), the cells to highlight (world cells)."""

    def __init__(
        self,
        field: str,
        message: str,
        piece: str | None = None,
        cells: Iterable[Iterable[int]] = (),
    ) -> None:
        which = f"piece {piece!r}: " if piece is not None else ""
        where = f"{field}: " if field else ""
        super().__init__(f"{which}{where}{message}")
        self.field = field
        self.message = message
        self.piece = piece
        self.cells: list[Cell] = sorted(as_cell(c) for c in cells)

    def as_json(self) -> dict[str, Any]:
        return {
            "field": self.field,
            "message": self.message,
            "piece": self.piece,
            "cells": [list(c) for c in self.cells],
        }


@dataclass(frozen=True)
class CellBox:
    """The cells lo <= (i, j, k) <= hi (inclusive corners)."""

    lo: Cell
    hi: Cell

    def cells(self) -> np.ndarray:
        """(M, 3) int64 cells of the box, sorted (i, then j, then k)."""
        axes = [np.arange(a, b + 1, dtype=np.int64) for a, b in zip(self.lo, self.hi, strict=True)]
        grid = np.meshgrid(*axes, indexing="ij")
        return np.stack([g.ravel() for g in grid], axis=1).reshape(-1, 3)

    def volume(self) -> int:
        """Number of cells (0 when hi < lo along an axis)."""
        return int(np.prod([max(b - a + 1, 0) for a, b in zip(self.lo, self.hi, strict=True)]))


@dataclass(frozen=True)
class PlacedPiece:
    """A piece of furniture where the room puts it."""

    name: str
    """Unique in the room."""
    source: str
    """Where the design came from: "template:chair", "library:My chair", "inline shape",
    "inline recipe"."""
    design: dict = dataclasses.field(hash=False)
    """The piece's design object as the room file gives it (for the round trip); left out of
    the hash, so that pieces and rooms can be cache keys."""
    at: tuple[int, int]
    """(i, j) of the min corner of the placed footprint."""
    yaw: int
    """Degrees counter-clockwise about +z: 0, 90, 180 or 270."""
    cells: tuple[Cell, ...]
    """World cells after placement, sorted."""
    recipe: Recipe | None = None
    """The placed recipe (seeds moved and turned) when the design was a recipe, else None."""

    @property
    def metamodules(self) -> int:
        """Metamodules the piece takes (4 cells each)."""
        return len(self.cells) // 4


@dataclass(frozen=True)
class Room:
    name: str
    type_name: str
    """Metamodule type every piece is built of, e.g. "SRZ"."""
    floor: Rect
    """The connector floor (i0, j0, i1, j1), half-open like OccupancyGrid.set_floor."""
    walls: tuple[CellBox, ...]
    obstacles: tuple[CellBox, ...]
    storage: Rect
    """Floor rectangle (i0, j0, i1, j1), half-open, where idle metamodules park."""
    pieces: tuple[PlacedPiece, ...]

    def blocked_cells(self) -> np.ndarray:
        """(M, 3) int64 cells of the walls and obstacles, sorted, each once."""
        boxes = [b.cells() for b in (*self.walls, *self.obstacles)]
        if not boxes:
            return np.empty((0, 3), dtype=np.int64)
        return np.unique(np.concatenate(boxes), axis=0)


# ---------------------------------------------------------------- placement


def _turn(yaw: int) -> np.ndarray:
    if yaw not in YAWS:
        raise RoomError("yaw", f"must be 0, 90, 180 or 270 (degrees), got {yaw!r}")
    return np.linalg.matrix_power(_QUARTER, yaw // 90)


def _placement(cells: np.ndarray, at: Sequence[int], yaw: int) -> tuple[np.ndarray, np.ndarray]:
    """(M, t): cells turned by ``yaw`` and moved so that their min (i, j) is ``at`` are
    cells @ M.T + t; k is unchanged."""
    turn = _turn(yaw)
    turned = cells @ turn.T
    shift = np.array([at[0], at[1], 0], dtype=np.int64)
    shift[:2] -= turned[:, :2].min(axis=0)
    return turn, shift


def place_cells(cells: Iterable[Sequence[int]], at: Sequence[int], yaw: int) -> tuple[Cell, ...]:
    """``cells`` turned by ``yaw`` (degrees counter-clockwise about +z) and moved so that the
    min (i, j) of the result is ``at``; k unchanged. Sorted."""
    arr = np.array([as_cell(c) for c in cells], dtype=np.int64).reshape(-1, 3)
    if not len(arr):
        return ()
    turn, shift = _placement(arr, at, yaw)
    return tuple(sorted(as_cell(c) for c in arr @ turn.T + shift))


def place_recipe(recipe: Recipe, at: Sequence[int], yaw: int) -> Recipe:
    """``recipe`` moved like place_cells moves its cells: every seed's cells and foot face
    turned, its foot rotation composed with the turn; configuration, support and arrival kept
    (they are relative to the foot), so a buildable recipe stays buildable."""
    cells = np.array(recipe.cells, dtype=np.int64)
    turn, shift = _placement(cells, at, yaw)
    turn_index = rotation_index(turn)

    def moved(s: Seed) -> Seed:
        return dataclasses.replace(
            s,
            cells=as_seed_cells(np.array(s.cells) @ turn.T + shift),
            foot_face=as_cell(turn @ np.array(s.foot_face)),
            foot_rot=int(ROT_COMPOSE[turn_index, s.foot_rot]),
        )

    return dataclasses.replace(recipe, seeds=tuple(moved(s) for s in recipe.seeds))


# ---------------------------------------------------------------- storage


def storage_slots(room: Room) -> list[Cell]:
    """Every parking foot cell of the storage area, in the order storage_starts fills them.

    The storage rectangle is cut into START_SPACING x START_SPACING squares from its (i0, j0)
    corner (a remainder strip along the far edges stays unused); a metamodule stands in the
    middle of each, so neighbours are START_SPACING apart and none is at the storage's edge.
    Rows run along i (i fastest), from j0 up."""
    i0, j0, i1, j1 = room.storage
    s = START_SPACING
    return [
        (i0 + s * a + s // 2, j0 + s * b + s // 2, 0)
        for b in range(max(j1 - j0, 0) // s)
        for a in range(max(i1 - i0, 0) // s)
    ]


def storage_starts(room: Room, n: int) -> list[MetamoduleState]:
    """``n`` metamodules of the room's type standing straight up (standing_pose) on the first
    ``n`` storage slots; RoomError naming "storage" when it has fewer slots."""
    slots = storage_slots(room)
    if n > len(slots):
        raise RoomError("storage", _capacity_message(room.storage, len(slots), n))
    cfg, rot = standing_pose(room.type_name)
    return [MetamoduleState(room.type_name, cfg, FOOT, rot, c) for c in slots[:n]]


def _capacity_message(storage: Rect, fit: int, need: int) -> str:
    i0, j0, i1, j1 = storage
    return (
        f"the storage area ({i1 - i0} x {j1 - j0} cells) holds {fit} standing metamodules "
        f"({START_SPACING} x {START_SPACING} cells each), {need} are needed"
    )


# ---------------------------------------------------------------- recipes


@functools.lru_cache(maxsize=64)
def _shape_recipe(cells: tuple[Cell, ...], type_name: str, time_limit_s: float) -> Recipe:
    return assembly_recipe(list(cells), type_name, time_limit_s)


@functools.lru_cache(maxsize=64)
def _recipe_in_order(recipe: Recipe, time_limit_s: float) -> Recipe:
    return buildable_recipe(recipe, time_limit_s)[0]


def piece_recipes(room: Room, time_limit_s: float = 60.0) -> tuple[Recipe, ...]:
    """One recipe per piece, in world cells, whose seeds can all be reached from the floor in
    its order, named after the piece.

    The work is done at the origin (the piece turned, its min (i, j) at (0, 0)) and the answer
    moved to the piece's place, so that the same design at another place reuses the solver's
    and the approach maps' caches: a shape design gets assembly_recipe's recipe, a recipe
    design buildable_recipe's (itself, reordered where needed). RoomError naming the piece and
    its cells when the room's type cannot build it (the solver's message)."""
    out = []
    for n, piece in enumerate(room.pieces):
        at = piece.at
        try:
            if piece.recipe is not None:
                here = _recipe_in_order(place_recipe(piece.recipe, (0, 0), 0), time_limit_s)
            else:
                here = _shape_recipe(
                    place_cells(piece.cells, (0, 0), 0), room.type_name, time_limit_s
                )
        except RecipeError as exc:
            cells = [(i + at[0], j + at[1], k) for i, j, k in exc.cells] or piece.cells
            raise RoomError(
                f"pieces[{n}].design",
                f"{room.type_name} cannot build it: {exc.message}",
                piece.name,
                cells,
            ) from exc
        out.append(dataclasses.replace(place_recipe(here, at, 0), name=piece.name))
    return tuple(out)


# ---------------------------------------------------------------- checks


class _Plan:
    """The floor (plus MIN_GAP cells around it) as a dense (i, j) grid, for footprint tests."""

    def __init__(self, floor: Rect) -> None:
        i0, j0, i1, j1 = floor
        self.lo = np.array([i0 - MIN_GAP, j0 - MIN_GAP])
        self.shape = (i1 - i0 + 2 * MIN_GAP, j1 - j0 + 2 * MIN_GAP)

    def mask(self, cells: np.ndarray) -> np.ndarray:
        """The columns of ``cells`` (any k) on the grid; cells off it are left out."""
        out = np.zeros(self.shape, dtype=bool)
        loc = np.asarray(cells, dtype=np.int64).reshape(-1, 3)[:, :2] - self.lo
        keep = ((loc >= 0) & (loc < self.shape)).all(axis=1)
        out[loc[keep, 0], loc[keep, 1]] = True
        return out

    def rect(self, r: Rect) -> np.ndarray:
        out = np.zeros(self.shape, dtype=bool)
        a = np.clip(np.array(r[:2]) - self.lo, 0, self.shape)
        b = np.clip(np.array(r[2:]) - self.lo, 0, self.shape)
        out[a[0] : b[0], a[1] : b[1]] = True
        return out

    def hits(self, cells: np.ndarray, mask: np.ndarray) -> np.ndarray:
        """The ``cells`` whose column is in ``mask`` (cells off the grid are not)."""
        cells = np.asarray(cells, dtype=np.int64).reshape(-1, 3)
        loc = cells[:, :2] - self.lo
        keep = ((loc >= 0) & (loc < self.shape)).all(axis=1)
        hit = np.zeros(len(cells), dtype=bool)
        hit[keep] = mask[loc[keep, 0], loc[keep, 1]]
        return cells[hit]


def _near(mask: np.ndarray, gap: int = MIN_GAP) -> np.ndarray:
    """Columns within ``gap`` cells (in i and j) of ``mask``: a neighbour there leaves fewer
    than ``gap`` free cells between."""
    out = mask.copy()
    pad = np.pad(mask, gap)
    n, m = mask.shape
    for di in range(2 * gap + 1):
        for dj in range(2 * gap + 1):
            out |= pad[di : di + n, dj : dj + m]
    return out


def _keys(cells: np.ndarray) -> np.ndarray:
    """One int64 per cell (|i|, |j|, k < 2**20), for set tests on big arrays."""
    c = np.asarray(cells, dtype=np.int64).reshape(-1, 3) + (1 << 20)
    return (c[:, 0] << 42) | (c[:, 1] << 21) | c[:, 2]


def _in_rect(cells: np.ndarray, r: Rect) -> np.ndarray:
    """Whether each cell's column is in the floor rectangle ``r``."""
    i0, j0, i1, j1 = r
    return (cells[:, 0] >= i0) & (cells[:, 0] < i1) & (cells[:, 1] >= j0) & (cells[:, 1] < j1)


def _check_storage(room: Room, blocked: np.ndarray) -> None:
    i0, j0, i1, j1 = room.storage
    f0, g0, f1, g1 = room.floor
    if not (i0 < i1 and j0 < j1):
        raise RoomError("storage", "is empty (max must be greater than min in i and j)")
    if not (f0 <= i0 and g0 <= j0 and i1 <= f1 and j1 <= g1):
        raise RoomError(
            "storage",
            f"[{i0}, {j0}]..[{i1}, {j1}] is not on the floor [{f0}, {g0}]..[{f1}, {g1}]",
        )
    inside = blocked[_in_rect(blocked, room.storage)]
    if len(inside):
        raise RoomError("storage", "walls or obstacles stand in the storage area", None, inside)


def _check_header(room: Room) -> None:
    if room.type_name not in TYPE_NAMES:
        raise RoomError("type", f"must be one of {', '.join(TYPE_NAMES)}, got {room.type_name!r}")
    i0, j0, i1, j1 = room.floor
    if not (i0 < i1 and j0 < j1):
        raise RoomError("floor", "is empty (max must be greater than min in i and j)")
    seen: dict[str, int] = {}
    for n, p in enumerate(room.pieces):
        if p.name in seen:
            raise RoomError(
                f"pieces[{n}].name", f"is also the name of pieces[{seen[p.name]}]", p.name
            )
        seen[p.name] = n


@dataclass(frozen=True)
class _Surroundings:
    """What every piece is checked against: the walls and obstacles, their columns widened
    by MIN_GAP, the storage area widened by MIN_GAP."""

    plan: _Plan
    blocked: np.ndarray
    blocked_keys: np.ndarray
    near_blocked: np.ndarray
    near_storage: np.ndarray


def _surroundings(room: Room, blocked: np.ndarray) -> _Surroundings:
    plan = _Plan(room.floor)
    return _Surroundings(
        plan=plan,
        blocked=blocked,
        blocked_keys=_keys(blocked),
        near_blocked=_near(plan.mask(blocked)),
        near_storage=_near(plan.rect(room.storage)),
    )


def _check_piece(room: Room, n: int, around: _Surroundings) -> None:
    """Piece ``n`` alone: a shape that can be built at all, on the floor, clear of the walls,
    obstacles and storage by MIN_GAP cells."""
    p = room.pieces[n]
    field = f"pieces[{n}].at"
    plan = around.plan
    cells = np.array(p.cells, dtype=np.int64).reshape(-1, 3)
    try:
        check_shape(cells)
    except RecipeError as exc:
        raise RoomError(f"pieces[{n}].design", exc.message, p.name, exc.cells) from None
    off = cells[~_in_rect(cells, room.floor)]
    if len(off):
        raise RoomError(field, f"{len(off)} of its cells are off the floor", p.name, off)
    inside = cells[np.isin(_keys(cells), around.blocked_keys)]
    if len(inside):
        raise RoomError(field, "it stands in a wall or an obstacle", p.name, inside)
    close = np.concatenate(
        [
            plan.hits(cells, around.near_blocked),
            plan.hits(around.blocked, _near(plan.mask(cells))),
        ]
    )
    if len(close):
        raise RoomError(field, _gap_message("a wall or an obstacle"), p.name, close)
    inside = cells[_in_rect(cells, room.storage)]
    if len(inside):
        raise RoomError(field, "it stands in the storage area", p.name, inside)
    close = plan.hits(cells, around.near_storage)
    if len(close):
        raise RoomError(field, _gap_message("the storage area"), p.name, close)


def _gap_message(what: str) -> str:
    return (
        f"it is closer than {MIN_GAP} free cells to {what} (metamodules walk between); "
        "the highlighted cells are too close"
    )


def _check_pairs(room: Room, plan: _Plan) -> None:
    """No two pieces share a cell or come within MIN_GAP free cells of each other."""
    cells = [np.array(p.cells, dtype=np.int64).reshape(-1, 3) for p in room.pieces]
    near = [_near(plan.mask(c)) for c in cells]
    for b, pb in enumerate(room.pieces):
        for a in range(b):
            pa = room.pieces[a]
            field = f"pieces[{b}].at"
            shared = sorted(set(pa.cells) & set(pb.cells))
            if shared:
                raise RoomError(field, f"it overlaps {pa.name!r} (pieces[{a}])", pb.name, shared)
            close = np.concatenate([plan.hits(cells[b], near[a]), plan.hits(cells[a], near[b])])
            if len(close):
                raise RoomError(field, _gap_message(f"{pa.name!r} (pieces[{a}])"), pb.name, close)


def check_room(room: Room) -> None:
    """RoomError, naming the field, the piece and the cells, for the first thing wrong with the
    room's geometry (docs/formats.md, "What room import checks"): a storage area that is
    empty, off the floor or under a wall; a piece that cannot be built by any type (cell count
    not a multiple of 4, cells not connected to the floor), off the floor, in or within MIN_GAP
    cells of a wall, obstacle, the storage area or another piece; a storage area too small for
    the metamodules of every piece."""
    _check_header(room)
    blocked = room.blocked_cells()
    _check_storage(room, blocked)
    around = _surroundings(room, blocked)
    for n in range(len(room.pieces)):
        _check_piece(room, n, around)
    _check_pairs(room, around.plan)
    need = sum(p.metamodules for p in room.pieces)
    fit = len(storage_slots(room))
    if need > fit:
        raise RoomError("storage", _capacity_message(room.storage, fit, need))
