"""The world box of an assembly: the goal, the starts and obstacles, on a connector floor."""

from __future__ import annotations

import numpy as np

from planner.navigation.moves import MetamoduleState
from planner.navigation.occupancy import OccupancyGrid

FLOOR_MARGIN = 8
"""Cells of floor around the goal, the starts and the obstacles."""
HEIGHT = 14
"""Cells of the world box above the floor."""


def world_grid(recipe, starts: list[MetamoduleState], obstacles=None, floor=None) -> OccupancyGrid:
    """The world box around goal and starts, its connector floor and obstacle cells."""
    pts = [np.array(recipe.cells)] + [s.cells() for s in starts]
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
