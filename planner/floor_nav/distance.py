"""Distance to a goal along the free floor: the cost-to-go a predictive controller ranks by.

The field is a shortest-path search from the goal's cell over the free cells of a FloorMap, in
16 directions (the 8 neighbours and the 8 knight's moves: an 8-direction grid overstates a
straight line's length by up to 8 %, this one by under 3 %), no step cutting a blocked cell.
Inside blocked cells (within the robot's radius of a box or the edge) it is the nearest free
cell's value plus ``BLOCKED_SLOPE`` x the distance to that cell: uphill, so that a prediction
that ends against an obstacle ranks below one that ends beside it. Values between cell centres
are interpolated bilinearly.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from planner.floor_nav.grid import FloorMap

BLOCKED_SLOPE = 2.0
"""Metres of cost per metre into the blocked cells."""
UNREACHABLE_M = 10.0
"""Free cells with no path to the goal cost this much more than the farthest reachable one."""

GOAL_CELLS = 2
"""The goal node reaches the free cells up to this many cells from its own."""

_STEPS = tuple(
    (dx, dy)
    for dx in range(-2, 3)
    for dy in range(-2, 3)
    if (dx, dy) != (0, 0) and math.gcd(abs(dx), abs(dy)) == 1
)


@dataclass(frozen=True)
class DistanceField:
    """The floor distance (m) to one goal at every cell centre of a map."""

    fmap: FloorMap
    goal: tuple[float, float]
    """(m)."""
    values: np.ndarray
    """(nx, ny) m."""

    def at(self, xy: np.ndarray) -> np.ndarray:
        """(N,) distances (m) at points ``xy`` (N, 2) m: the straight distance from a point
        that sees the goal across free cells, else the field's, bilinear between cell centres
        (clamped to the map)."""
        xy = np.atleast_2d(np.asarray(xy, dtype=np.float64))
        straight = np.linalg.norm(xy - np.asarray(self.goal), axis=1)
        return np.where(self._sees_goal(xy), straight, self._grid(xy))

    def _sees_goal(self, xy: np.ndarray) -> np.ndarray:
        """(N,) bool: the segment to the goal crosses free cells only (sampled at half a cell)."""
        n = max(2, int(np.ceil(float(np.max(np.abs(self.values.shape))) * 2.0)))
        s = np.linspace(0.0, 1.0, n)
        g = np.asarray(self.goal)
        pts = xy[:, None, :] + s[None, :, None] * (g - xy)[:, None, :]
        x0, y0 = self.fmap.obstacles.bounds[:2]
        r = self.fmap.resolution
        nx, ny = self.values.shape
        i = np.clip(np.floor((pts[..., 0] - x0) / r).astype(int), 0, nx - 1)
        j = np.clip(np.floor((pts[..., 1] - y0) / r).astype(int), 0, ny - 1)
        return np.logical_not(np.any(self.fmap.blocked[i, j], axis=1))

    def _grid(self, xy: np.ndarray) -> np.ndarray:
        x0, y0 = self.fmap.obstacles.bounds[:2]
        r = self.fmap.resolution
        nx, ny = self.values.shape
        u = np.clip((xy[:, 0] - x0) / r - 0.5, 0.0, nx - 1.0)
        v = np.clip((xy[:, 1] - y0) / r - 0.5, 0.0, ny - 1.0)
        i = np.minimum(np.floor(u).astype(int), max(nx - 2, 0))
        j = np.minimum(np.floor(v).astype(int), max(ny - 2, 0))
        fu, fv = u - i, v - j
        i1, j1 = np.minimum(i + 1, nx - 1), np.minimum(j + 1, ny - 1)
        f = self.values
        return (
            f[i, j] * (1 - fu) * (1 - fv)
            + f[i1, j] * fu * (1 - fv)
            + f[i, j1] * (1 - fu) * fv
            + f[i1, j1] * fu * fv
        )


def _step_ok(free: np.ndarray, dx: int, dy: int) -> np.ndarray:
    """(nx, ny) bool: the step (dx, dy) from each cell stays on the map and crosses no blocked
    cell (its end and, for a diagonal or knight's move, the cells it passes beside)."""
    nx, ny = free.shape
    ok = np.zeros((nx, ny), bool)
    xs = slice(max(-dx, 0), nx - max(dx, 0))
    ys = slice(max(-dy, 0), ny - max(dy, 0))
    ok[xs, ys] = free[xs, ys]
    sx, sy = int(np.sign(dx)), int(np.sign(dy))
    if abs(dx) == 2:
        beside = [(dx, dy), (sx, 0), (sx, dy)]
    elif abs(dy) == 2:
        beside = [(dx, dy), (0, sy), (dx, sy)]
    elif dx and dy:
        beside = [(dx, dy), (dx, 0), (0, dy)]
    else:
        beside = [(dx, dy)]
    for bx, by in beside:
        shifted = np.zeros((nx, ny), bool)
        shifted[xs, ys] = free[
            max(-dx, 0) + bx : nx - max(dx, 0) + bx, max(-dy, 0) + by : ny - max(dy, 0) + by
        ]
        ok &= shifted
    return ok


def distance_field(fmap: FloorMap, goal: tuple[float, float]) -> DistanceField:
    """The field of ``goal`` (m, a place the robot can stand: FloorMap.check_target)."""
    from scipy.ndimage import distance_transform_edt
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    fmap.check_target(*goal)
    free = ~fmap.blocked
    nx, ny = free.shape
    ids = np.arange(nx * ny).reshape(nx, ny)
    src, dst, w = [], [], []
    for dx, dy in _STEPS:
        ok = _step_ok(free, dx, dy)
        a = ids[ok]
        src.append(a)
        dst.append(a + dx * ny + dy)
        w.append(np.full(len(a), math.hypot(dx, dy) * fmap.resolution))
    # the goal is a node of its own, joined to the free cells round it by their straight
    # distances, so that the field is exact near it rather than measured from a cell centre
    gi, gj = fmap.cell(*goal)
    near = [
        (i, j)
        for i in range(gi - GOAL_CELLS, gi + GOAL_CELLS + 1)
        for j in range(gj - GOAL_CELLS, gj + GOAL_CELLS + 1)
        if 0 <= i < nx and 0 <= j < ny and free[i, j]
    ]
    src.append(np.full(len(near), nx * ny))
    dst.append(np.array([i * ny + j for i, j in near], dtype=np.int64))
    w.append(np.array([math.dist(goal, fmap.centre(c)) for c in near]))
    n = nx * ny + 1
    graph = coo_matrix(
        (np.concatenate(w), (np.concatenate(src), np.concatenate(dst))), shape=(n, n)
    ).tocsr()
    d = dijkstra(graph, directed=True, indices=nx * ny)[: nx * ny].reshape(nx, ny)
    reach = np.isfinite(d) & free
    top = float(d[reach].max()) if reach.any() else 0.0
    d[free & ~reach] = top + UNREACHABLE_M
    if (~free).any():
        if free.any():
            dist, near_free = distance_transform_edt(~free, return_indices=True)  # type: ignore[misc]
            fi, fj = near_free
            d[~free] = d[fi, fj][~free] + BLOCKED_SLOPE * dist[~free] * fmap.resolution
        else:
            d[:] = UNREACHABLE_M
    return DistanceField(fmap, (float(goal[0]), float(goal[1])), d)
