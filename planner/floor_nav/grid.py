"""The occupancy grid of a floor map and shortest paths on it (A*, then line-of-sight smoothing).

Cells are ``resolution`` m squares; a cell is blocked when its centre lies within the robot's
``radius`` of a box (the configuration space of a disc robot) or of the map's edge. Paths run
between cell centres in 8 directions and are then shortened by dropping every waypoint whose
neighbours see each other across free cells.
"""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass

import numpy as np

from planner.floor_nav.obstacles import NavError, Obstacles

SQRT2 = math.sqrt(2.0)
STEPS = ((1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1))
MAX_CELLS = 4_000_000


@dataclass(frozen=True)
class FloorMap:
    """A map rasterised for a robot of ``radius`` m."""

    obstacles: Obstacles
    radius: float
    resolution: float
    blocked: np.ndarray
    """(nx, ny) bool: cell centre within ``radius`` of a box or the map's edge."""

    @classmethod
    def build(cls, obstacles: Obstacles, radius: float, resolution: float = 0.05) -> FloorMap:
        if not 0 < resolution <= 1.0 or radius < 0:
            raise NavError(f"grid: resolution {resolution} m or radius {radius} m out of range")
        x0, y0, x1, y1 = obstacles.bounds
        nx = max(1, int(math.ceil((x1 - x0) / resolution)))
        ny = max(1, int(math.ceil((y1 - y0) / resolution)))
        if nx * ny > MAX_CELLS:
            raise NavError(f"grid: {nx} x {ny} cells at {resolution} m is too fine for this map")
        cx = x0 + (np.arange(nx) + 0.5) * resolution
        cy = y0 + (np.arange(ny) + 0.5) * resolution
        gx, gy = np.meshgrid(cx, cy, indexing="ij")
        blocked = (gx < x0 + radius) | (gx > x1 - radius) | (gy < y0 + radius) | (gy > y1 - radius)
        for b in obstacles.boxes:
            dx = np.maximum(np.maximum(b.lo[0] - gx, gx - b.hi[0]), 0.0)
            dy = np.maximum(np.maximum(b.lo[1] - gy, gy - b.hi[1]), 0.0)
            blocked |= dx * dx + dy * dy <= radius * radius
        return cls(obstacles, float(radius), float(resolution), blocked)

    def cell(self, x: float, y: float) -> tuple[int, int]:
        x0, y0 = self.obstacles.bounds[:2]
        nx, ny = self.blocked.shape
        i = int(np.clip(math.floor((x - x0) / self.resolution), 0, nx - 1))
        j = int(np.clip(math.floor((y - y0) / self.resolution), 0, ny - 1))
        return i, j

    def centre(self, c: tuple[int, int]) -> tuple[float, float]:
        x0, y0 = self.obstacles.bounds[:2]
        return x0 + (c[0] + 0.5) * self.resolution, y0 + (c[1] + 0.5) * self.resolution

    def free(self, x: float, y: float) -> bool:
        return self.obstacles.inside(x, y) and not self.blocked[self.cell(x, y)]

    def check_target(self, x: float, y: float) -> None:
        """NavError saying why the robot cannot stand with its centre at (x, y), if it cannot."""
        obs = self.obstacles
        if not obs.inside(x, y):
            raise NavError(f"target ({x:g}, {y:g}) m is off the map (bounds_m {list(obs.bounds)})")
        k = obs.box_at(x, y)
        if k is not None:
            raise NavError(f"target ({x:g}, {y:g}) m is inside obstacle boxes[{k}]")
        if not obs.inside(x, y, self.radius):
            raise NavError(
                f"target ({x:g}, {y:g}) m is within the robot's radius {self.radius:.2f} m of "
                "the map's edge"
            )
        k = obs.box_at(x, y, self.radius)
        if k is not None or self.blocked[self.cell(x, y)]:
            raise NavError(
                f"target ({x:g}, {y:g}) m is within the robot's radius {self.radius:.2f} m of "
                f"obstacle boxes[{k if k is not None else '?'}]"
            )

    def nearest_free(self, c: tuple[int, int]) -> tuple[int, int]:
        """The free cell nearest to ``c`` (``c`` itself if free): a robot pushed against an
        obstacle plans from the closest place it could stand."""
        if not self.blocked[c]:
            return c
        free = np.argwhere(~self.blocked)
        if not len(free):
            raise NavError("map: no free cell for a robot of this size")
        k = int(np.argmin(((free - np.array(c)) ** 2).sum(axis=1)))
        return int(free[k][0]), int(free[k][1])

    def line_free(self, a: tuple[float, float], b: tuple[float, float]) -> bool:
        """Whether the segment a-b crosses only free cells (sampled at a quarter cell)."""
        n = max(2, int(math.hypot(b[0] - a[0], b[1] - a[1]) / (0.25 * self.resolution)) + 1)
        for t in np.linspace(0.0, 1.0, n):
            if self.blocked[self.cell(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))]:
                return False
        return True


def _astar(fm: FloorMap, s: tuple[int, int], g: tuple[int, int]) -> list[tuple[int, int]]:
    blocked = fm.blocked
    nx, ny = blocked.shape

    def h(c: tuple[int, int]) -> float:
        dx, dy = abs(c[0] - g[0]), abs(c[1] - g[1])
        return max(dx, dy) + (SQRT2 - 1) * min(dx, dy)

    best = {s: 0.0}
    came: dict[tuple[int, int], tuple[int, int]] = {}
    heap = [(h(s), 0.0, s)]
    while heap:
        _, cost, c = heapq.heappop(heap)
        if c == g:
            out = [c]
            while c in came:
                c = came[c]
                out.append(c)
            return out[::-1]
        if cost > best.get(c, math.inf):
            continue
        for dx, dy in STEPS:
            n = (c[0] + dx, c[1] + dy)
            if not (0 <= n[0] < nx and 0 <= n[1] < ny) or blocked[n]:
                continue
            if dx and dy and (blocked[c[0] + dx, c[1]] or blocked[c[0], c[1] + dy]):
                continue  # no corner cutting
            nc = cost + (SQRT2 if dx and dy else 1.0)
            if nc < best.get(n, math.inf):
                best[n] = nc
                came[n] = c
                heapq.heappush(heap, (nc + h(n), nc, n))
    raise NavError("no path to the target: the obstacles close it off for a robot of this size")


def plan_path(
    fm: FloorMap, start: tuple[float, float], goal: tuple[float, float]
) -> list[tuple[float, float]]:
    """Waypoints (m) from ``start`` to ``goal``: the grid's shortest path, smoothed; the goal
    must be a place the robot can stand (FloorMap.check_target), the start may be blocked (the
    path then begins at the nearest free cell)."""
    fm.check_target(*goal)
    s = fm.nearest_free(fm.cell(*start))
    g = fm.cell(*goal)
    cells = _astar(fm, s, g)
    pts = [(float(start[0]), float(start[1]))]
    pts += [fm.centre(c) for c in cells[1:-1]]
    pts.append((float(goal[0]), float(goal[1])))
    out = [pts[0]]
    k = 0
    while k < len(pts) - 1:
        j = len(pts) - 1
        while j > k + 1 and not fm.line_free(pts[k], pts[j]):
            j -= 1
        out.append(pts[j])
        k = j
    return out
