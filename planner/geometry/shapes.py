"""Shape classification of a metamodule's four-cell path (docs/conventions.md)."""

from __future__ import annotations

import numpy as np

SHAPES: tuple[str, ...] = ("I", "L", "S", "U", "3D-S")


def classify_path(cells: np.ndarray) -> str:
    """Shape of a path of 4 face-adjacent cells c0..c3 (4, 3), foot to head.

    I: all steps equal; 3D-S: the steps use three different axes; L: d1 = d2 or d2 = d3;
    S: d1 = d3; U: d1 = -d3.
    """
    c = np.asarray(cells, dtype=np.int64)
    d = np.diff(c, axis=0)
    if c.shape != (4, 3) or not (np.abs(d).sum(axis=1) == 1).all():
        raise ValueError("a metamodule path is 4 cells, each face-adjacent to the next")
    d1, d2, d3 = (tuple(x) for x in d)
    axes = {int(np.flatnonzero(x)[0]) for x in d}
    if d1 == d2 == d3:
        return "I"
    if len(axes) == 3:
        return "3D-S"
    if d1 == d2 or d2 == d3:
        return "L"
    if d1 == d3:
        return "S"
    if tuple(-v for v in d1) == d3:
        return "U"
    raise ValueError(f"path {c.tolist()} folds back on itself")


def classify_paths(cells: np.ndarray) -> np.ndarray:
    """Vectorised classify_path over (N, 4, 3) paths; returns (N,) shape indices into SHAPES."""
    d = np.diff(np.asarray(cells, dtype=np.int64), axis=1)
    d1, d2, d3 = d[:, 0], d[:, 1], d[:, 2]
    eq12 = (d1 == d2).all(1)
    eq23 = (d2 == d3).all(1)
    eq13 = (d1 == d3).all(1)
    opp13 = (d1 == -d3).all(1)
    ax = np.abs(d).argmax(axis=2)
    three_axes = (ax[:, 0] != ax[:, 1]) & (ax[:, 1] != ax[:, 2]) & (ax[:, 0] != ax[:, 2])
    out = np.full(len(d), -1)
    out[opp13] = SHAPES.index("U")
    out[eq13] = SHAPES.index("S")
    out[eq12 | eq23] = SHAPES.index("L")
    out[three_axes] = SHAPES.index("3D-S")
    out[eq12 & eq23] = SHAPES.index("I")
    if (out < 0).any():
        raise ValueError("some paths fold back on themselves")
    return out
