"""The voxel editing model of the studio: cells, undo/redo, mirror symmetry, box fill, picking.

Pure Python (numpy only for the ray cast); the viser UI and the REST API drive it, the tests
exercise it directly. Cells follow docs/conventions.md: cell (i, j, k) is the cube
[i, i+1] x [j, j+1] x [k, k+1] in cell units, +z up, furniture cells have k >= 0.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from planner.geometry.lattice import PITCH_M

Cell = tuple[int, int, int]


class EditError(ValueError):
    """An edit that cannot be applied; the design is left unchanged."""


@dataclass(frozen=True)
class Bounds:
    """The editable volume: i in [0, nx), j in [0, ny), k in [0, nz) (the connector floor)."""

    nx: int = 20
    ny: int = 20
    nz: int = 14

    def contains(self, c: Cell) -> bool:
        return 0 <= c[0] < self.nx and 0 <= c[1] < self.ny and 0 <= c[2] < self.nz


@dataclass(frozen=True)
class Symmetry:
    """Mirror about a plane normal to ``axis`` (0 = x, 1 = y).

    ``even``: the plane lies on the cell boundary x = ``centre`` (cells centre-1 and centre are
    mirror images; every mirrored design has an even width). ``odd``: the plane passes through
    the middle of cell column ``centre`` (that column is its own image; odd width).
    """

    axis: int
    centre: int
    parity: str = "even"

    def __post_init__(self) -> None:
        if self.axis not in (0, 1):
            raise EditError(f"symmetry axis must be 0 (x) or 1 (y), got {self.axis!r}")
        if self.parity not in ("even", "odd"):
            raise EditError(f"symmetry parity must be 'even' or 'odd', got {self.parity!r}")

    def mirror(self, c: Cell) -> Cell:
        out = list(c)
        a = self.axis
        out[a] = 2 * self.centre - 1 - c[a] if self.parity == "even" else 2 * self.centre - c[a]
        return (out[0], out[1], out[2])


def _cell(c: Iterable[int]) -> Cell:
    t = tuple(int(v) for v in c)
    if len(t) != 3:
        raise EditError(f"a cell has 3 integer coordinates (i, j, k), got {tuple(c)!r}")
    return (t[0], t[1], t[2])


def box_cells(a: Cell, b: Cell) -> set[Cell]:
    """Every cell of the axis-aligned box with corners ``a`` and ``b`` (inclusive)."""
    lo = [min(x, y) for x, y in zip(a, b, strict=True)]
    hi = [max(x, y) for x, y in zip(a, b, strict=True)]
    return {
        (i, j, k)
        for i in range(lo[0], hi[0] + 1)
        for j in range(lo[1], hi[1] + 1)
        for k in range(lo[2], hi[2] + 1)
    }


def size_cm(cells: Iterable[Cell]) -> tuple[float, float, float]:
    """Bounding-box size of ``cells`` in centimetres (x, y, z); zeros when empty."""
    arr = np.array(list(cells), dtype=np.int64).reshape(-1, 3)
    if len(arr) == 0:
        return (0.0, 0.0, 0.0)
    ext = arr.max(axis=0) - arr.min(axis=0) + 1
    return tuple(round(float(e) * PITCH_M * 100.0, 1) for e in ext)  # type: ignore[return-value]


def counted(n: int, noun: str) -> str:
    """``n`` and ``noun``, plural unless ``n`` is 1 ("1 cell", "4 cells")."""
    return f"{n} {noun}" if n == 1 else f"{n} {noun}s"


class VoxelEditor:
    """A design under edit: a set of cells with unlimited undo/redo and optional symmetry.

    Every mutating method either applies completely (one undo step) or raises EditError and
    changes nothing. Edits that change no cell do not add an undo step.
    """

    def __init__(self, cells: Iterable[Iterable[int]] = (), bounds: Bounds | None = None):
        self.bounds = bounds or Bounds()
        self.symmetry: Symmetry | None = None
        self._cells: frozenset[Cell] = frozenset()
        self._undo: list[frozenset[Cell]] = []
        self._redo: list[frozenset[Cell]] = []
        self.revision = 0
        """Incremented on every change of the cells (undo and redo included)."""
        initial = self._checked(cells)
        self._cells = frozenset(initial)

    # --- reading -----------------------------------------------------------------------------
    @property
    def cells(self) -> frozenset[Cell]:
        return self._cells

    def sorted_cells(self) -> list[Cell]:
        return sorted(self._cells)

    @property
    def count(self) -> int:
        return len(self._cells)

    def size_cm(self) -> tuple[float, float, float]:
        return size_cm(self._cells)

    def summary(self) -> str:
        x, y, z = self.size_cm()
        return f"{counted(self.count, 'cell')}, {x:g} x {y:g} x {z:g} cm"

    @property
    def can_undo(self) -> bool:
        return bool(self._undo)

    @property
    def can_redo(self) -> bool:
        return bool(self._redo)

    # --- editing -----------------------------------------------------------------------------
    def _checked(self, cells: Iterable[Iterable[int]]) -> set[Cell]:
        out = {_cell(c) for c in cells}
        bad = sorted(c for c in out if not self.bounds.contains(c))
        if bad:
            b = self.bounds
            raise EditError(
                f"cell {bad[0]} is outside the floor (i < {b.nx}, j < {b.ny}, 0 <= k < {b.nz})"
                + (f" and {len(bad) - 1} more" if len(bad) > 1 else "")
            )
        return out

    def _with_symmetry(self, cells: set[Cell]) -> set[Cell]:
        if self.symmetry is None:
            return cells
        return cells | {self.symmetry.mirror(c) for c in cells}

    def _commit(self, new: frozenset[Cell]) -> bool:
        if new == self._cells:
            return False
        self._undo.append(self._cells)
        self._redo.clear()
        self._cells = new
        self.revision += 1
        return True

    def add(self, cells: Iterable[Iterable[int]]) -> bool:
        """Add cells (and their mirror images); True when anything changed."""
        new = self._checked(self._with_symmetry(self._checked(cells)))
        return self._commit(self._cells | new)

    def remove(self, cells: Iterable[Iterable[int]]) -> bool:
        """Remove cells (and their mirror images); cells not in the design are ignored."""
        gone = self._with_symmetry({_cell(c) for c in cells})
        return self._commit(self._cells - gone)

    def box(self, a: Iterable[int], b: Iterable[int], remove: bool = False) -> bool:
        """Fill (or clear, with ``remove``) the box between corner cells ``a`` and ``b``."""
        cells = box_cells(_cell(a), _cell(b))
        return self.remove(cells) if remove else self.add(cells)

    def set_cells(self, cells: Iterable[Iterable[int]]) -> bool:
        """Replace the whole design (a template, an upload); one undo step."""
        return self._commit(frozenset(self._checked(cells)))

    def clear(self) -> bool:
        return self._commit(frozenset())

    def set_symmetry(self, symmetry: Symmetry | None) -> None:
        """Mirror future edits; existing cells are not changed."""
        self.symmetry = symmetry

    def undo(self) -> bool:
        if not self._undo:
            return False
        self._redo.append(self._cells)
        self._cells = self._undo.pop()
        self.revision += 1
        return True

    def redo(self) -> bool:
        if not self._redo:
            return False
        self._undo.append(self._cells)
        self._cells = self._redo.pop()
        self.revision += 1
        return True


@dataclass(frozen=True)
class Hit:
    """A ray hit: the cell whose face was hit (k = -1 for the floor) and the face's normal."""

    cell: Cell
    normal: Cell
    distance: float

    @property
    def on_floor(self) -> bool:
        return self.cell[2] < 0

    @property
    def adjacent(self) -> Cell:
        """The empty cell in front of the hit face: where a click adds a voxel."""
        return (
            self.cell[0] + self.normal[0],
            self.cell[1] + self.normal[1],
            self.cell[2] + self.normal[2],
        )


def pick(
    origin: Iterable[float],
    direction: Iterable[float],
    cells: Iterable[Cell],
    bounds: Bounds,
    max_steps: int = 512,
) -> Hit | None:
    """First face hit by the ray (cell units) among ``cells`` and the floor within ``bounds``.

    Walks the grid cell by cell (Amanatides & Woo); the floor is the layer k = -1 under the
    bounds, so a floor hit returns its top face (normal +z).
    """
    o = np.asarray(list(origin), dtype=np.float64)
    d = np.asarray(list(direction), dtype=np.float64)
    n = float(np.linalg.norm(d))
    if n == 0.0 or not np.all(np.isfinite(o)) or not np.all(np.isfinite(d)):
        return None
    d = d / n
    occupied = set(cells)
    lo = np.array([0.0, 0.0, -1.0])
    hi = np.array([bounds.nx, bounds.ny, bounds.nz], dtype=np.float64)
    # clip the ray to the box holding the floor layer and the editable volume
    t0, t1, entry_axis = 0.0, np.inf, -1
    for a in range(3):
        if abs(d[a]) < 1e-12:
            if o[a] < lo[a] or o[a] > hi[a]:
                return None
            continue
        ta, tb = (lo[a] - o[a]) / d[a], (hi[a] - o[a]) / d[a]
        if min(ta, tb) > t0:
            t0, entry_axis = min(ta, tb), a
        t1 = min(t1, max(ta, tb))
    if t0 > t1:
        return None
    p = o + d * (t0 + 1e-9)
    cell = np.clip(np.floor(p).astype(np.int64), lo.astype(np.int64), hi.astype(np.int64) - 1)
    step = np.sign(d).astype(np.int64)
    next_b = cell + (step > 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_max = np.where(step != 0, (next_b - o) / d, np.inf)
        t_delta = np.where(step != 0, np.abs(1.0 / d), np.inf)
    normal = np.zeros(3, dtype=np.int64)
    if entry_axis >= 0:
        normal[entry_axis] = -step[entry_axis]
    else:  # the ray starts inside: say it hit the face facing back along the ray
        a = int(np.argmax(np.abs(d)))
        normal[a] = -step[a]
    t = t0
    for _ in range(max_steps):
        c = (int(cell[0]), int(cell[1]), int(cell[2]))
        if c[2] < 0 or c in occupied:
            if c[2] < 0:
                # floor layer: the only face a user can see from above is the top
                if d[2] >= 0:
                    return None
                t_top = (0.0 - o[2]) / d[2]
                return Hit(c, (0, 0, 1), float(t_top))
            nrm = (int(normal[0]), int(normal[1]), int(normal[2]))
            return Hit(c, nrm, float(t))
        a = int(np.argmin(t_max))
        t = float(t_max[a])
        if t > t1:
            return None
        cell[a] += step[a]
        t_max[a] += t_delta[a]
        normal[:] = 0
        normal[a] = -step[a]
    return None
