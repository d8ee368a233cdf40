"""How a metamodule can fold into a seed: its arrival poses and what each needs free or placed.

A metamodule reaches seed (foot cell f, foot rotation r, configuration b) by putting an end on the
seed's foot connector, letting go with the other end, and folding with the foot fixed from its
arrival configuration a to b. An arrival a is usable when

- the free end of a was on a connector: the floor (head cell at k = 0, head face down) or a cell
  of a seed placed before (``need``);
- a -> b does not make the metamodule hit itself, and a's cells and the collision cloud of a -> b
  stay at k >= 0 and miss every cell placed before (``blocked``, as a bit mask over the shape's
  cells; the seed's own cells are not placed yet and never block it).

a = b (arriving already folded) is allowed; its cloud is the seed's own cells. Masks are Python
ints, bit i for cell i of the shape, so that checking one arrival is one AND.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from planner.geometry.configurations import N_CONFIGS, config_table
from planner.geometry.kinematics import FOOT
from planner.geometry.lattice import ROTATIONS
from planner.recipes.placements import CellIndex


@dataclass(frozen=True)
class Arrivals:
    """The usable arrival configurations of one seed, best (smallest cloud) first."""

    config: tuple[int, ...]
    blocked: tuple[int, ...]
    """Bit mask of shape cells that must not be placed before the seed."""
    need: tuple[int, ...]
    """Bit mask of the shape cell the arriving head rests on (0: it rests on the floor)."""
    cells: tuple[np.ndarray, ...]
    """(4, 3) world cells of each arrival pose (for the way-in check)."""
    block_ptr: np.ndarray
    """(n + 1,) arrival i blocks on cells block_idx[block_ptr[i]:block_ptr[i + 1]]."""
    block_idx: np.ndarray
    need_cell: np.ndarray
    """(n,) the cell each arriving head rests on, -1 for the floor."""


@functools.cache
def _cloud_rows(type_name: str, b: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Clouds of every a -> b with the foot fixed, all in one array.

    Returns self_hit (1296,), offsets (M, 3) of every cloud cell (foot part's frame, relative to
    the foot cell) and seg (M,), the arrival configuration a each offset belongs to.
    """
    from planner.geometry.clouds import LOCAL_OFFSETS, cloud_table

    tab = cloud_table(type_name)
    rows = np.asarray(tab.rows(FOOT, np.arange(N_CONFIGS), np.full(N_CONFIGS, b)))
    hit = np.asarray(tab.self_hit[FOOT])[rows].astype(bool)
    hit[b] = False  # staying put is no motion
    indptr = np.asarray(tab.indptr[FOOT])
    lengths = indptr[rows + 1] - indptr[rows]
    seg = np.repeat(np.arange(N_CONFIGS), lengths)
    starts = np.repeat(indptr[rows], lengths)
    within = np.arange(len(seg)) - np.repeat(np.cumsum(lengths) - lengths, lengths)
    offsets = LOCAL_OFFSETS[np.asarray(tab.cells[FOOT])[starts + within]]
    for arr in (hit, offsets, seg):
        arr.setflags(write=False)
    return hit, offsets, seg


def bits(indices) -> int:
    """Bit mask of cell indices."""
    m = 0
    for i in indices:
        m |= 1 << int(i)
    return m


def _row_masks(mat: np.ndarray) -> list[int]:
    """Each row of a bool matrix (n, N) as an int bit mask (bit i = column i)."""
    packed = np.packbits(mat, axis=1, bitorder="little")
    return [int.from_bytes(row.tobytes(), "little") for row in packed]


def seed_arrivals(
    type_name: str,
    foot: np.ndarray,
    foot_rot: int,
    config: int,
    own: np.ndarray,
    index: CellIndex,
) -> Arrivals:
    """Usable arrivals of the seed with foot cell ``foot``, rotation ``foot_rot``, ``config``.

    ``own`` are the seed's four cell indices in the shape; ``index`` looks cells up in it.
    """
    table = config_table(type_name)
    rot = ROTATIONS[foot_rot]
    foot = np.asarray(foot, dtype=np.int64)
    n_cells = len(index.cells)
    a_cells = np.einsum("ij,cnj->cni", rot, table.cells[FOOT]) + foot  # (1296, 4, 3)
    h_face = table.free_face[FOOT] @ rot.T
    head = a_cells[:, 3]
    on_floor = (head[:, 2] == 0) & (h_face[:, 2] == -1)
    target = index.lookup(head + h_face)
    target_ok = on_floor | ((target >= 0) & ~np.isin(target, own))
    hit, offsets, seg = _cloud_rows(type_name, int(config))
    usable = target_ok & (a_cells[:, :, 2] >= 0).all(axis=1) & ~hit
    pick = usable[seg]  # only the clouds of arrivals still in the running
    seg = seg[pick]
    cloud = offsets[pick] @ rot.T + foot
    below = np.bincount(seg, weights=cloud[:, 2] < 0, minlength=N_CONFIGS) > 0
    usable &= ~below
    size = np.bincount(seg, minlength=N_CONFIGS)
    ids = np.flatnonzero(usable)
    ids = ids[np.lexsort((ids, size[ids]))]  # smallest cloud first, then lowest index
    row_of = np.full(N_CONFIGS, -1, dtype=np.int64)
    row_of[ids] = np.arange(len(ids))
    touched = np.zeros((len(ids), n_cells), dtype=bool)
    ci = index.lookup(cloud)
    r = row_of[seg]
    keep = (ci >= 0) & (r >= 0)
    touched[r[keep], ci[keep]] = True
    ai = index.lookup(a_cells[ids])
    rows, cols = np.nonzero(ai >= 0)
    touched[rows, ai[rows, cols]] = True
    touched[:, own] = False
    need = np.where(on_floor, -1, target)[ids]
    rows, cols = np.nonzero(touched)  # row-major: grouped by arrival
    ptr = np.zeros(len(ids) + 1, dtype=np.int64)
    np.cumsum(np.bincount(rows, minlength=len(ids)), out=ptr[1:])
    return Arrivals(
        tuple(int(a) for a in ids),
        tuple(_row_masks(touched)),
        tuple(0 if t < 0 else 1 << int(t) for t in need.tolist()),
        tuple(a_cells[ids]),
        ptr,
        cols.astype(np.int64),
        need.astype(np.int64),
    )
