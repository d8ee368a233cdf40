"""The geometry of the Room tab, in cell units (+z up): what a click's ray hits (a floor cell, a
piece's cell) and the cameras that show a room from above and in 3D. Numpy only (no viser), so
it is tested without a server."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from studio.ui.view_geometry import CANVAS_ASPECT, FOV_DEG, CameraPose, framing

Rect = tuple[int, int, int, int]
"""(i0, j0, i1, j1): floor cells i0 <= i < i1, j0 <= j < j1."""
TOP_MARGIN = 1.08
"""How much more than the floor the picture from above shows (the floor's edges in view)."""


def floor_point(origin: Sequence[float], direction: Sequence[float]) -> tuple[float, float] | None:
    """Where the ray ``origin`` + s ``direction`` (s > 0) meets the floor plane z = 0, in the
    ray's units; None when it never does (it points up or along the floor)."""
    o = np.asarray(origin, dtype=np.float64)
    d = np.asarray(direction, dtype=np.float64)
    if not (np.all(np.isfinite(o)) and np.all(np.isfinite(d))) or abs(d[2]) < 1e-12:
        return None
    s = -o[2] / d[2]
    if s <= 0:
        return None
    return float(o[0] + s * d[0]), float(o[1] + s * d[1])


def floor_cell(origin: Sequence[float], direction: Sequence[float]) -> tuple[int, int] | None:
    """The floor cell (i, j) the ray meets (rays in cells), None when it meets no floor."""
    p = floor_point(origin, direction)
    return None if p is None else (int(np.floor(p[0])), int(np.floor(p[1])))


def ray_hits(
    origin: Sequence[float], direction: Sequence[float], cells: np.ndarray | Sequence[Sequence[int]]
) -> tuple[int, float] | None:
    """(index, distance) of the cell of ``cells`` (N, 3; each the unit cube from its integer
    corner) that the ray ``origin`` + s ``direction`` enters first, distance in units of
    ``direction``'s length; None when it misses them all."""
    c = np.asarray(cells, dtype=np.float64).reshape(-1, 3)
    if not len(c):
        return None
    o = np.asarray(origin, dtype=np.float64)
    d = np.asarray(direction, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(np.abs(d) < 1e-12, np.inf, 1.0 / d)
        a = (c - o) * inv
        b = (c + 1.0 - o) * inv
    # an axis the ray runs along: inside the slab (all s) or outside it (no s)
    along = np.abs(d) < 1e-12
    inside = (o >= c) & (o <= c + 1.0)
    lo = np.where(along, np.where(inside, -np.inf, np.inf), np.minimum(a, b))
    hi = np.where(along, np.where(inside, np.inf, -np.inf), np.maximum(a, b))
    near, far = lo.max(axis=1), hi.min(axis=1)
    hit = (near <= far) & (far > 0)
    if not hit.any():
        return None
    dist = np.where(hit, np.maximum(near, 0.0), np.inf)
    k = int(np.argmin(dist))
    return k, float(dist[k])


def floor_corners(floor: Rect) -> tuple[np.ndarray, np.ndarray]:
    """The floor rectangle's lowest and highest corners (3,), cells."""
    i0, j0, i1, j1 = floor
    return np.array([i0, j0, 0.0]), np.array([i1, j1, 0.0])


def room_view(floor: Rect) -> CameraPose:
    """The room in 3D: the nearest camera from the design view's direction with the whole
    floor in its picture (view_geometry.framing)."""
    return framing(*floor_corners(floor))


def top_view(
    floor: Rect, height_cells: float = 0.0, fov_deg: float = FOV_DEG, aspect: float = CANVAS_ASPECT
) -> CameraPose:
    """The room from above: a camera over the floor's centre looking down (+y up on screen),
    high enough to have the floor (and furniture ``height_cells`` high) in its picture."""
    i0, j0, i1, j1 = floor
    cx, cy = (i0 + i1) / 2, (j0 + j1) / 2
    t = np.tan(np.radians(fov_deg) / 2)
    half = max((j1 - j0) / 2, (i1 - i0) / 2 / aspect) * TOP_MARGIN
    h = half / t + height_cells
    # a hair south of straight above: a camera looking exactly along -z has no up direction
    return CameraPose((float(cx), float(cy - 1e-3 * h), float(h)), (float(cx), float(cy), 0.0))


def box_size(lo: Sequence[int], hi: Sequence[int]) -> tuple[np.ndarray, np.ndarray]:
    """(dimensions, centre) (3,) of the cells lo..hi (inclusive corners), cells."""
    a = np.asarray(lo, dtype=np.float64)
    b = np.asarray(hi, dtype=np.float64) + 1.0
    return b - a, (a + b) / 2


def box_edges(cells: Sequence[Sequence[int]], pad: float = 0.04) -> np.ndarray:
    """(12, 2, 3) float32 segments: the edges of the box around ``cells`` (unit cubes from their
    integer corners), ``pad`` cells outside it (the outline of a selected piece)."""
    c = np.asarray(cells, dtype=np.float64).reshape(-1, 3)
    lo, hi = c.min(axis=0) - pad, c.max(axis=0) + 1.0 + pad
    corners = np.array([[(lo, hi)[a][0], (lo, hi)[b][1], (lo, hi)[d][2]] for a in (0, 1)
                        for b in (0, 1) for d in (0, 1)])  # fmt: skip
    edges = [(p, q) for p in range(8) for q in range(p + 1, 8) if bin(p ^ q).count("1") == 1]
    return np.array([[corners[p], corners[q]] for p, q in edges], dtype=np.float32)
