"""What a metamodule knows of the space around it: blocked cells, dockable cells, floor connectors.

A dense grid over a bounding box (cell units): the world. Cells outside the box are blocked (the
world's bounds act as walls) and offer no connector; every cell below the floor is outside.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable
from typing import Literal, NamedTuple, overload

import numpy as np

PAD = 4
"""Blocked, undockable border cells around the box: look-ups clip onto it, and every cell
within PAD of a cell in the box lies in the padded arrays (``near`` needs no clipping)."""


class Near(NamedTuple):
    """OccupancyGrid.near's answer, per cell around a fixed cell."""

    blocked: np.ndarray
    """Whether the cell is blocked."""
    dock: np.ndarray
    """Whether it offers a connector face to a neighbour."""
    floor: np.ndarray
    """Whether it sits on a floor connector plate."""


class NearBlocked(NamedTuple):
    """OccupancyGrid.near's answer when connectors were not asked for."""

    blocked: np.ndarray
    dock: None
    floor: None


class OccupancyGrid:
    """Blocked and dockable cells plus the connector floor, on a box [lo, lo + shape)."""

    def __init__(self, lo: tuple[int, int, int], shape: tuple[int, int, int]) -> None:
        self.lo = np.asarray(lo, dtype=np.int64)
        self.shape = np.asarray(shape, dtype=np.int64)
        if (self.shape <= 0).any():
            raise ValueError(f"grid shape must be positive, got {tuple(shape)}")
        # a blocked, undockable border of PAD cells lets lookups clip instead of testing bounds
        padded = tuple(int(v) for v in self.shape + 2 * PAD)
        self._count = np.ones(padded, dtype=np.int16)
        self._dock = np.zeros(padded, dtype=np.int16)
        inner = tuple(slice(PAD, PAD + int(n)) for n in self.shape)
        self.count = self._count[inner]
        """How many things block each cell (so that overlapping blockers can be removed)."""
        self._count[inner] = 0
        self.dockable = self._dock[inner]
        """How many blockers of each cell offer connector faces (structure, walls with plates)."""
        self._strides = np.array([padded[1] * padded[2], padded[2], 1], dtype=np.int64)
        self._hi = np.array(padded, dtype=np.int64) - 1
        self._floor = np.zeros(padded[:2], dtype=bool)
        self.floor = self._floor[inner[:2]]
        """Floor cells (i, j) with a connector plate on top (the structured area)."""
        self._strides2 = np.array([padded[1], 1], dtype=np.int64)
        # for ``near``: flat views and Python-int bounds (a few scalar operations per call)
        self._near: dict = {}
        self._count_flat = self._count.reshape(-1)
        self._dock_flat = self._dock.reshape(-1)
        self._floor_flat = self._floor.reshape(-1)
        self._lo_t = tuple(int(v) for v in self.lo)
        self._hi_t = tuple(int(v) for v in self._hi)
        self._st_t = (int(self._strides[0]), int(self._strides[1]))
        self._st2 = int(padded[1])

    @classmethod
    def around(cls, cells: np.ndarray, margin: int = 6, height: int = 12) -> OccupancyGrid:
        """A grid covering ``cells`` (N, 3) with ``margin`` cells around and ``height`` above."""
        c = np.asarray(cells, dtype=np.int64).reshape(-1, 3)
        lo = c.min(axis=0) - margin
        hi = c.max(axis=0) + margin + 1
        lo[2] = 0
        hi[2] = max(int(hi[2]), height)
        return cls(tuple(lo), tuple(hi - lo))

    def set_floor(self, i0: int, j0: int, i1: int, j1: int) -> None:
        """Put connector plates on floor cells i0 <= i < i1, j0 <= j < j1."""
        a = np.clip(np.array([i0, j0]) - self.lo[:2], 0, self.shape[:2])
        b = np.clip(np.array([i1, j1]) - self.lo[:2], 0, self.shape[:2])
        self.floor[a[0] : b[0], a[1] : b[1]] = True

    def _local(self, cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        loc = np.asarray(cells, dtype=np.int64) - self.lo
        inside = np.asarray((loc.astype(np.uint64) < self.shape.astype(np.uint64)).all(axis=-1))
        return loc, inside

    def inside(self, cells: np.ndarray) -> np.ndarray:
        """Whether each cell (..., 3) lies in the world box."""
        return self._local(cells)[1]

    def _flat(self, cells: np.ndarray) -> np.ndarray:
        """Index into the padded arrays; cells outside the box land on the border."""
        loc = np.clip(np.asarray(cells, dtype=np.int64) - self.lo + PAD, 0, self._hi)
        return loc @ self._strides

    @overload
    def near(
        self,
        cell: Iterable[int],
        offsets: np.ndarray,
        key: Hashable,
        connectors: Literal[True] = True,
    ) -> Near: ...

    @overload
    def near(
        self, cell: Iterable[int], offsets: np.ndarray, key: Hashable, connectors: bool
    ) -> Near | NearBlocked: ...

    def near(
        self, cell: Iterable[int], offsets: np.ndarray, key: Hashable, connectors: bool = True
    ) -> Near | NearBlocked:
        """(blocked, dock, floor_connector) of the cells ``cell + offsets`` (N, 3), for many
        calls with the same offsets (named by ``key``, hashable): their flat indices are kept,
        and a cell within PAD of the box needs no clipping. ``connectors=False``: dock and
        floor_connector are None."""
        near = self._near.get(key)
        if near is None:
            off = np.array(offsets, dtype=np.int64)
            off.setflags(write=False)
            reach = int(np.abs(off).max()) if len(off) else 0
            near = (off @ self._strides, off[:, :2] @ self._strides2, off[:, 2].copy(), off, reach)
            self._near[key] = near
        flat, flat2, dz, off, reach = near
        x, y, z = (int(v) for v in cell)
        i, j, k = x - self._lo_t[0] + PAD, y - self._lo_t[1] + PAD, z - self._lo_t[2] + PAD
        h = self._hi_t
        if (
            reach <= PAD
            and reach <= min(i, j, k)
            and i + reach <= h[0]
            and j + reach <= h[1]
            and k + reach <= h[2]
        ):
            s0, s1 = self._st_t
            f = flat + (i * s0 + j * s1 + k)
            blocked = self._count_flat[f] > 0
            if not connectors:
                return NearBlocked(blocked=blocked, dock=None, floor=None)
            floor = (dz == -z) & self._floor_flat[flat2 + (i * self._st2 + j)]
            return Near(blocked=blocked, dock=self._dock_flat[f] > 0, floor=floor)
        cells = off + (x, y, z)
        if not connectors:
            return NearBlocked(blocked=self.blocked(cells), dock=None, floor=None)
        return Near(
            blocked=self.blocked(cells), dock=self.dock(cells), floor=self.floor_connector(cells)
        )

    def add(self, cells: np.ndarray, dockable: bool = True, sign: int = 1) -> None:
        """Block ``cells`` (N, 3) (sign -1 unblocks them); they must lie in the grid."""
        loc, inside = self._local(np.asarray(cells).reshape(-1, 3))
        if not inside.all():
            bad = np.asarray(cells).reshape(-1, 3)[~inside][0].tolist()
            raise ValueError(f"cell {bad} is outside the world grid")
        # ufunc.at on the contiguous padded arrays: a third faster than on the inner view
        flat = (loc + PAD) @ self._strides
        np.add.at(self._count_flat, flat, sign)
        if dockable:
            np.add.at(self._dock_flat, flat, sign)

    def remove(self, cells: np.ndarray, dockable: bool = True) -> None:
        """Undo add(cells, dockable)."""
        self.add(cells, dockable, sign=-1)

    def blocked(self, cells: np.ndarray) -> np.ndarray:
        """Whether each cell (..., 3) is blocked (always, outside the world box)."""
        return self._count.reshape(-1)[self._flat(cells)] > 0

    def dock(self, cells: np.ndarray) -> np.ndarray:
        """Whether each cell (..., 3) offers a connector face to a neighbour."""
        return self._dock.reshape(-1)[self._flat(cells)] > 0

    def floor_connector(self, cells: np.ndarray) -> np.ndarray:
        """Whether each cell (..., 3) at k = 0 sits on a floor connector plate."""
        c = np.asarray(cells, dtype=np.int64)
        loc = c[..., :2] - self.lo[:2]
        inside = ((loc >= 0) & (loc < self.shape[:2])).all(axis=-1) & (c[..., 2] == 0)
        out = np.zeros(c.shape[:-1], dtype=bool)
        li = loc[inside]
        out[inside] = self.floor[li[:, 0], li[:, 1]]
        return out

    def is_connector(self, cells: np.ndarray, faces: np.ndarray) -> np.ndarray:
        """Whether an end face at ``cells`` pointing along ``faces`` (..., 3) can latch."""
        faces = np.asarray(faces)
        down = (faces == (0, 0, -1)).all(axis=-1)
        return self.dock(np.asarray(cells) + faces) | (down & self.floor_connector(cells))
