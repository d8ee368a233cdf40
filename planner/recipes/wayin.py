"""The way-in check of a seed's arrival pose: is it connected to the open space around?

A flood fill over the free cells of the structure's bounding box grown by MARGIN cells (the floor,
k < 0, is solid), from the box's sides and top. Cheap, and it guarantees only that the arrival
pose is not sealed in a cavity; finding the walk there is the reconfiguration controller's job.
"""

from __future__ import annotations

import numpy as np

MARGIN = 4
"""Free space kept around the structure's bounding box for the way-in flood fill."""


class OpenSpace:
    """Flood fill of the free cells reachable from outside the structure's box."""

    def __init__(self, cells: np.ndarray) -> None:
        self.origin = cells.min(axis=0) - MARGIN
        self.origin[2] = 0  # nothing below the floor
        dims = cells.max(axis=0) - self.origin + MARGIN + 1
        self.shape = tuple(int(d) for d in dims)
        self.local = cells - self.origin

    def solid(self, placed: np.ndarray) -> np.ndarray:
        """Bool grid of the placed cells."""
        grid = np.zeros(self.shape, dtype=bool)
        lp = self.local[placed]
        grid[lp[:, 0], lp[:, 1], lp[:, 2]] = True
        return grid

    def open_cells(self, solid: np.ndarray) -> np.ndarray:
        """Bool grid: free cells connected to the box's sides or top."""
        free = ~solid
        reach = np.zeros_like(free)
        reach[0], reach[-1], reach[:, 0], reach[:, -1], reach[:, :, -1] = (True,) * 5
        reach &= free
        while True:
            grown = reach.copy()
            grown[1:] |= reach[:-1]
            grown[:-1] |= reach[1:]
            grown[:, 1:] |= reach[:, :-1]
            grown[:, :-1] |= reach[:, 1:]
            grown[:, :, 1:] |= reach[:, :, :-1]
            grown[:, :, :-1] |= reach[:, :, 1:]
            grown &= free
            if (grown == reach).all():
                return reach
            reach = grown


class WayIn:
    """The way-in test for one stage, with the flood fill done only when it is needed."""

    def __init__(self, space: OpenSpace, placed: np.ndarray) -> None:
        self.space = space
        self.solid = space.solid(placed)
        self._open: np.ndarray | None = None

    def reachable(self, pose: np.ndarray) -> bool:
        """Whether the free cells ``pose`` (4, 3) touch the open space around the structure."""
        loc = pose - self.space.origin
        inside = ((loc >= 0) & (loc < self.space.shape)).all(axis=1)
        if not inside.all():
            return True  # outside the box is open space
        for i, j, k in loc.tolist():
            if not self.solid[i, j, k:].any():
                return True  # nothing above it: open to the top of the box
        if self._open is None:
            self._open = self.space.open_cells(self.solid)
        return bool(self._open[loc[:, 0], loc[:, 1], loc[:, 2]].any())
