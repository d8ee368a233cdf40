"""Why a shape has no recipe, as data the studio can show: a code, a message, cells to highlight.

Codes: "invalid" (not a voxel set: bad values, duplicates, cells below the floor, too large),
"count" (cell count not a multiple of 4), "floating" (cells not connected to the floor), "type"
(this metamodule type cannot build it), "timeout" (the time limit, not infeasibility, stopped
the solver), "assembly" (planner.recipes.for_assembly found no recipe whose seeds can all be reached
from the floor).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any, Literal, get_args

import numpy as np

ErrorCode = Literal["invalid", "count", "floating", "type", "timeout", "assembly"]
CODES: tuple[ErrorCode, ...] = get_args(ErrorCode)

MAX_CELLS = 2048
"""Largest shape accepted (512 metamodules): bigger ones are refused before any work."""
MAX_COORD = 1000
"""|i|, |j| and k must stay within this many cells (110 m)."""
MAX_SPAN = 256
"""A shape may span at most this many cells (28 m) along each axis: the solver works on dense
grids around the shape's bounding box."""


class RecipeError(Exception):
    """A shape that cannot get a recipe, and what to do about it."""

    def __init__(
        self,
        code: ErrorCode,
        message: str,
        cells: Iterable[Sequence[int]] = (),
        other_types: Sequence[str] = (),
    ) -> None:
        if code not in CODES:
            raise ValueError(f"unknown recipe error code {code!r}")
        super().__init__(message)
        self.code = code
        self.message = message
        self.cells = [tuple(int(v) for v in c) for c in cells]
        """Cells (i, j, k) for the studio to highlight."""
        self.other_types = list(other_types)
        """Types that can build the shape, where that was found out."""

    def as_json(self) -> dict[str, Any]:
        return {
            "code": self.code,
            "message": self.message,
            "cells": [list(c) for c in self.cells],
            "other_types": list(self.other_types),
        }


def normalize_cells(cells) -> np.ndarray:
    """(N, 3) int64 cells in a canonical (sorted) order, or RecipeError("invalid")."""
    if isinstance(cells, set | frozenset | dict):
        cells = list(cells)
    try:
        n = len(cells)
    except TypeError:
        raise RecipeError("invalid", "cells must be a list of [i, j, k] triples") from None
    if n > MAX_CELLS:
        raise RecipeError("invalid", f"{n} cells is more than the {MAX_CELLS} a recipe allows")
    if n == 0:
        raise RecipeError("invalid", "the shape has no cells")
    arr = np.asarray(cells)
    if arr.shape != (n, 3) or arr.dtype.kind not in "iu":
        raise RecipeError("invalid", "cells must be a list of [i, j, k] integer triples")
    if np.abs(arr).max() > MAX_COORD:
        raise RecipeError("invalid", f"cell coordinates must be within +-{MAX_COORD}")
    arr = arr.astype(np.int64)
    span = arr.max(axis=0) - arr.min(axis=0) + 1
    if span.max() > MAX_SPAN:
        raise RecipeError(
            "invalid",
            f"the shape spans {int(span.max())} cells; at most "
            f"{MAX_SPAN} ({MAX_SPAN * 0.11:.0f} m) along each axis",
        )
    below = arr[arr[:, 2] < 0]
    if len(below):
        raise RecipeError("invalid", "cells below the floor (k < 0)", below.tolist())
    uniq, counts = np.unique(arr, axis=0, return_counts=True)
    if len(uniq) != n:
        raise RecipeError("invalid", "duplicated cells", uniq[counts > 1].tolist())
    return uniq  # np.unique sorts: the same set in any order gives the same recipe


def count_error(cells: np.ndarray, removable: np.ndarray) -> RecipeError | None:
    """The "count" error when len(cells) is not a multiple of 4 (suggests cells to remove)."""
    rest = len(cells) % 4
    if rest == 0:
        return None
    add = 4 - rest
    msg = (
        f"{len(cells)} cells is not a multiple of 4 (one metamodule fills 4 cells): "
        f"remove {rest} cell{'s' if rest > 1 else ''} or add {add}"
    )
    hint = cells[removable[:rest]].tolist() if len(removable) >= rest else []
    if hint:
        msg += "; the highlighted cells can go without disconnecting the rest"
    return RecipeError("count", msg, hint)


def floating_error(cells: np.ndarray, dist: np.ndarray) -> RecipeError | None:
    """The "floating" error for cells with no face-connected path to a cell on the floor."""
    lost = cells[dist < 0]
    if not len(lost):
        return None
    return RecipeError(
        "floating",
        f"{len(lost)} cell{'s are' if len(lost) > 1 else ' is'} not connected to the floor: "
        "connect them to the rest through shared faces, or remove them",
        lost.tolist(),
    )
