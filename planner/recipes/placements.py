"""Lattice placements of a metamodule type, and the placements that fit inside a voxel set.

A placement is what a seed looks like on the grid: the four cells foot to head, as offsets from the
foot cell, and the outward normal of the foot end face. It comes from a configuration ``c`` and a
foot rotation ``r`` (any of the 24: the connector is four-way symmetric): cells =
ROTATIONS[r] @ config_table(type).cells[FOOT, c], foot face = ROTATIONS[r] @ FOOT_FACE. Many
(c, r) give the same cells and face; each distinct placement keeps the smallest (r, c) so that the
catalogue, and everything solved from it, is deterministic.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from planner.geometry.configurations import N_CONFIGS, config_table
from planner.geometry.kinematics import FOOT
from planner.geometry.lattice import ROTATIONS
from planner.geometry.metamodule import FOOT_FACE

DOWN = (0, 0, -1)


@dataclass(frozen=True)
class PlacementCatalogue:
    """Every distinct placement of one type with its foot cell at the origin."""

    type_name: str
    cells: np.ndarray
    """(P, 4, 3) cell offsets from the foot cell, foot first."""
    foot_face: np.ndarray
    """(P, 3) outward normal of the foot end face."""
    config: np.ndarray
    """(P,) configuration index (foot fixed) giving these cells."""
    foot_rot: np.ndarray
    """(P,) index into ROTATIONS of the foot part."""
    shape: np.ndarray
    """(P,) index into shapes.SHAPES."""


@functools.cache
def placement_catalogue(type_name: str) -> PlacementCatalogue:
    """The placements of ``type_name`` (computed once per process)."""
    table = config_table(type_name)
    cells = np.einsum("rij,cnj->rcni", ROTATIONS, table.cells[FOOT]).reshape(-1, 4, 3)
    faces = np.repeat(ROTATIONS @ FOOT_FACE, N_CONFIGS, axis=0)
    keys = np.concatenate([cells.reshape(-1, 12), faces], axis=1)
    # np.unique's first occurrence is the smallest r * N_CONFIGS + c: a canonical choice
    _, first = np.unique(keys, axis=0, return_index=True)
    first = np.sort(first)
    cells, faces = cells[first], faces[first]
    # a foot resting on its own head (possible for U shapes) holds nothing up: not a placement
    own = (cells[:, 1:] == faces[:, None, :]).all(axis=2).any(axis=1)
    keep = first[~own]
    rot, cfg = np.divmod(keep, N_CONFIGS)
    out = PlacementCatalogue(
        type_name,
        cells[~own],
        faces[~own],
        cfg,
        rot,
        table.shape[cfg],
    )
    for arr in (out.cells, out.foot_face, out.config, out.foot_rot, out.shape):
        arr.setflags(write=False)
    return out


def head_face(type_name: str, config: int, foot_rot: int) -> np.ndarray:
    """World outward normal of the head end face of configuration ``config`` (foot fixed)."""
    return ROTATIONS[foot_rot] @ config_table(type_name).free_face[FOOT, config]


class CellIndex:
    """Dense look-up from cell (i, j, k) to its index in a voxel list (-1 when not in it)."""

    def __init__(self, cells: np.ndarray, margin: int = 4) -> None:
        cells = np.asarray(cells, dtype=np.int64).reshape(-1, 3)
        self.cells = cells
        self.origin = cells.min(axis=0) - margin
        dims = cells.max(axis=0) - self.origin + margin + 1
        self.grid = np.full(tuple(int(d) for d in dims), -1, dtype=np.int64)
        local = cells - self.origin
        self.grid[local[:, 0], local[:, 1], local[:, 2]] = np.arange(len(cells))

    def lookup(self, pts: np.ndarray) -> np.ndarray:
        """Index of each cell of ``pts`` (..., 3); -1 for cells not in the set."""
        local = np.asarray(pts, dtype=np.int64) - self.origin
        dims = np.array(self.grid.shape)
        inside = ((local >= 0) & (local < dims)).all(axis=-1)
        c = np.clip(local, 0, dims - 1)
        flat = (c[..., 0] * dims[1] + c[..., 1]) * dims[2] + c[..., 2]
        return np.where(inside, self.grid.ravel().take(flat), -1)


@dataclass(frozen=True)
class Candidates:
    """Placements that lie inside a voxel set and have a possible connector under their foot."""

    entry: np.ndarray
    """(M,) index into the type's PlacementCatalogue."""
    foot: np.ndarray
    """(M, 3) foot cell."""
    cell_idx: np.ndarray
    """(M, 4) indices of the four cells in the voxel list, foot first."""
    support: np.ndarray
    """(M,) index of the cell the foot attaches to, -1 for the floor."""


def candidates(cells: np.ndarray, type_name: str, index: CellIndex | None = None) -> Candidates:
    """Every placement of ``type_name`` inside ``cells`` whose foot can be on a connector.

    The foot is on the floor (foot cell at k = 0, foot face down) or faces another cell of the
    set, which will then have to be covered by an earlier seed.
    """
    cells = np.asarray(cells, dtype=np.int64).reshape(-1, 3)
    cat = placement_catalogue(type_name)
    index = index or CellIndex(cells)
    parts = [_candidates(cells, start, cat, index) for start in range(0, len(cells), CHUNK)]
    return Candidates(*(np.concatenate([p[i] for p in parts]) for i in range(4)))


CHUNK = 128
"""Foot cells handled at once (bounds the (feet, placements, 4, 3) work arrays)."""


def _candidates(cells, start, cat, index):
    feet = cells[start : start + CHUNK]
    world = feet[:, None, None, :] + cat.cells[None]  # (n, P, 4, 3)
    idx = index.lookup(world)
    inside = (idx >= 0).all(axis=2)
    nb_idx = index.lookup(feet[:, None, :] + cat.foot_face[None])  # (n, P)
    on_floor = (feet[:, None, 2] == 0) & (cat.foot_face[None, :, 2] == -1)
    ok = inside & ((nb_idx >= 0) | on_floor)
    foot_i, entry = np.nonzero(ok)
    support = np.where(on_floor[foot_i, entry], -1, nb_idx[foot_i, entry])
    return entry, feet[foot_i], idx[foot_i, entry], support
