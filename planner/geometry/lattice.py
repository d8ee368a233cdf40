"""The 110 mm cubic lattice: cells, face normals and the 24 rotations of the cube.

Cell (i, j, k) is the cube [i, i+1] x [j, j+1] x [k, k+1] in cell units; +z is up and the
floor's top face is z = 0 (docs/conventions.md).
"""

from __future__ import annotations

import itertools

import numpy as np

PITCH_M = 0.110
"""Edge length of one lattice cell (m)."""

FACE_NORMALS = np.array(
    [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.int64
)
"""The six outward face normals of a cell, in a fixed order."""

DOWN = np.array([0, 0, -1], dtype=np.int64)


def _cube_rotations() -> np.ndarray:
    mats = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1, -1), repeat=3):
            m = np.zeros((3, 3), dtype=np.int64)
            for row, (col, s) in enumerate(zip(perm, signs, strict=True)):
                m[row, col] = s
            if round(np.linalg.det(m)) == 1:
                mats.append(m)
    mats.sort(key=lambda m: tuple(m.ravel()))
    # identity first, so that rotation index 0 means "not rotated"
    ident = next(i for i, m in enumerate(mats) if (m == np.eye(3, dtype=np.int64)).all())
    mats.insert(0, mats.pop(ident))
    return np.stack(mats)


ROTATIONS = _cube_rotations()
"""(24, 3, 3) integer rotation matrices of the cube group; index 0 is the identity."""

_ROT_KEYS = {tuple(m.ravel()): i for i, m in enumerate(ROTATIONS)}

ROT_COMPOSE = np.array(
    [[_ROT_KEYS[tuple((a @ b).ravel())] for b in ROTATIONS] for a in ROTATIONS], dtype=np.int64
)
"""ROT_COMPOSE[a, b] is the index of ROTATIONS[a] @ ROTATIONS[b]."""


def rotation_index(matrix: np.ndarray, tol: float = 1e-6) -> int:
    """Index into ROTATIONS of a (float) rotation matrix that is a cube symmetry.

    Raises ValueError when the matrix is not within ``tol`` of a lattice rotation.
    """
    rounded = np.rint(matrix).astype(np.int64)
    if np.abs(matrix - rounded).max() > tol:
        raise ValueError("rotation is not aligned with the lattice")
    key = tuple(rounded.ravel())
    if key not in _ROT_KEYS:
        raise ValueError("matrix is not a proper cube rotation")
    return _ROT_KEYS[key]


def cell_centre(cell: np.ndarray) -> np.ndarray:
    """Centre of cell(s) (..., 3) in cell units."""
    return np.asarray(cell, dtype=np.float64) + 0.5
