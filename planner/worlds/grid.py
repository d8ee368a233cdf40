"""The world box of an assembly: the goal, the starts and obstacles, on a connector floor."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from planner.navigation.moves import MetamoduleState
from planner.navigation.occupancy import OccupancyGrid

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe

FLOOR_MARGIN = 8
"""Cells of floor around the goal, the starts and the obstacles."""
HEIGHT = 14
"""Cells of the world box above the floor."""

CellsLike = np.ndarray | Sequence[Sequence[int]]
"""(M, 3) integer cells, as an array or a list."""


def world_grid(
    recipe: Recipe,
    starts: list[MetamoduleState],
    obstacles: CellsLike | None = None,
    floor: tuple[int, int, int, int] | None = None,
    around: CellsLike | None = None,
) -> OccupancyGrid:
    """The world box around goal and starts, its connector floor and obstacle cells ``obstacles``
    (M, 3); ``floor`` (i0, j0, i1, j1) the connector floor, else the whole box; ``around``:
    more cells the box must hold (a reshape's old piece and storage slots)."""
    pts = [np.array(recipe.cells, dtype=np.int64).reshape(-1, 3)] + [s.cells() for s in starts]
    if around is not None and len(around):
        pts.append(np.asarray(around, dtype=np.int64).reshape(-1, 3))
    if obstacles is not None and len(obstacles):
        pts.append(np.asarray(obstacles))
    grid = OccupancyGrid.around(np.concatenate(pts), margin=FLOOR_MARGIN, height=HEIGHT)
    if floor is None:
        lo, hi = grid.lo, grid.lo + grid.shape
        grid.set_floor(int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1]))
    else:
        grid.set_floor(*floor)
    if obstacles is not None and len(obstacles):
        grid.add(np.asarray(obstacles), dockable=False)
    return grid


__all__ = ["FLOOR_MARGIN", "HEIGHT", "world_grid"]
