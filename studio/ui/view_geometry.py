"""The geometry the studio's views draw, in cell units (one unit = one 110 mm cell, +z up): camera
poses, floor lines, foot-trace ribbons, where a design sits on the floor. Numpy only (no viser),
so it is tested without a server."""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from studio.core.editor import Bounds, Cell

VIEW_DIRECTION = np.array([5.0, -9.0, 7.5])
"""From the design's centre toward the camera of the design view (in front, to the right,
above), cells."""
FOV_DEG = 75.0
"""Vertical field of view of viser's default camera (degrees)."""
CANVAS_ASPECT = 0.9
"""Width / height of the canvas: the docked panel leaves a 960x640 window a canvas of about 0.9."""


class CameraPose(NamedTuple):
    position: tuple[float, float, float]
    """Where the camera is (cells)."""
    look_at: tuple[float, float, float]
    """The point it looks at (cells)."""


class Mesh(NamedTuple):
    vertices: np.ndarray
    """(V, 3) float32 vertex positions (cells)."""
    faces: np.ndarray
    """(F, 3) uint32 vertex indices of each triangle."""


class FloorRect(NamedTuple):
    lo: np.ndarray
    """(3,) lowest corner (cells, whole numbers)."""
    hi: np.ndarray
    """(3,) highest corner (cells, whole numbers)."""


def _pose(position: np.ndarray, look_at: np.ndarray) -> CameraPose:
    return CameraPose(
        tuple(float(v) for v in position),  # type: ignore[arg-type]
        tuple(float(v) for v in look_at),  # type: ignore[arg-type]
    )


def design_view(bounds: Bounds) -> CameraPose:
    """The camera of the design view: the floor's centre seen along ``VIEW_DIRECTION``."""
    cx, cy = bounds.nx / 2, bounds.ny / 2
    return _pose(np.array([cx, cy, 0.0]) + VIEW_DIRECTION, np.array([cx, cy, 1.0]))


def in_view(
    pose: CameraPose, pts: np.ndarray, fov_deg: float = FOV_DEG, aspect: float = CANVAS_ASPECT
) -> bool:
    """True when every point of ``pts`` (P, 3) is in front of the camera and inside its picture
    (vertical field of view ``fov_deg``, picture ``aspect`` = width / height)."""
    pos, at = np.asarray(pose.position, dtype=float), np.asarray(pose.look_at, dtype=float)
    f = (at - pos) / np.linalg.norm(at - pos)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    v = np.asarray(pts, dtype=float) - pos
    depth = v @ f
    t = np.tan(np.radians(fov_deg) / 2)
    return bool(
        np.all(depth > 0)
        and np.all(np.abs(v @ r / depth) <= aspect * t)
        and np.all(np.abs(v @ u / depth) <= t)
    )


def framing(
    lo: np.ndarray, hi: np.ndarray, fov_deg: float = FOV_DEG, aspect: float = CANVAS_ASPECT
) -> CameraPose:
    """The nearest camera, from the design view's direction, that has the whole floor rectangle
    lo..hi (cells) in its picture, looking at the rectangle's centre; 6 cells away at least."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    centre = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.0])
    corners = np.array([[x, y, 0.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])])
    direction = VIEW_DIRECTION / np.linalg.norm(VIEW_DIRECTION)
    near, far = 1.0, 1000.0
    for _ in range(40):  # the smallest distance at which the corners are in the picture
        mid = (near + far) / 2
        if in_view(_pose(centre + direction * mid, centre), corners, fov_deg, aspect):
            far = mid
        else:
            near = mid
    return _pose(centre + direction * max(far, 6.0), centre)


def assembly_floor(
    starts: np.ndarray, goal: np.ndarray | None, bounds: Bounds, margin: int = 2
) -> FloorRect:
    """The floor rectangle under an assembly: its start cells (P, 3) and goal cells (G, 3), or
    the design floor when the goal is unknown, ``margin`` cells around them (one more on the
    high side, so that the highest cell lies inside)."""
    pts = np.asarray(starts, dtype=float).reshape(-1, 3)
    if goal is not None and len(goal):
        pts = np.concatenate([pts, np.asarray(goal, dtype=float).reshape(-1, 3)])
    else:  # a result given directly: its goal is somewhere on the design floor
        pts = np.concatenate([pts, [[0, 0, 0], [bounds.nx - 1, bounds.ny - 1, 0]]])
    return FloorRect(np.floor(pts.min(axis=0)) - margin, np.ceil(pts.max(axis=0)) + margin + 1)


def lattice_lines(
    lo: Sequence[float] | np.ndarray, hi: Sequence[float] | np.ndarray, z: float, step: int = 1
) -> np.ndarray:
    """(S, 2, 3) float32 segments of every ``step``-th cell line of the floor rectangle lo..hi
    (cells, whole numbers) at height ``z``."""
    xs, ys = np.arange(lo[0], hi[0] + 1, step), np.arange(lo[1], hi[1] + 1, step)
    segs = [[(x, lo[1], z), (x, hi[1], z)] for x in xs]
    segs += [[(lo[0], y, z), (hi[0], y, z)] for y in ys]
    return np.array(segs, dtype=np.float32)


def floor_sockets(nx: int, ny: int, z: float = 0.03) -> np.ndarray:
    """(nx ny, 3) float32 points: a connector socket in the middle of each floor cell."""
    ii, jj = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    pts = np.stack([ii.ravel() + 0.5, jj.ravel() + 0.5, np.full(ii.size, z)], axis=1)
    return pts.astype(np.float32)


def merged_path(pts: np.ndarray) -> np.ndarray:
    """The polyline ``pts`` without its inner points that lie on a straight run (fewer segments
    to draw, the same lines)."""
    pts = np.asarray(pts, dtype=np.float64)
    if len(pts) < 3:
        return pts
    d = np.diff(pts, axis=0)
    d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    turn = np.linalg.norm(np.cross(d[:-1], d[1:]), axis=1) > 1e-9
    turn |= np.einsum("ij,ij->i", d[:-1], d[1:]) < 0  # a step back is a corner too
    return pts[np.concatenate([[True], turn, [True]])]


def ribbon(pts: np.ndarray, width: float) -> Mesh:
    """A flat strip ``width`` wide along the polyline ``pts`` (S segments): 4 vertices and 2
    faces per segment, a quad lying in the floor's plane (a vertical segment's faces x), each
    reaching ``width / 2`` past its segment's ends so that corners are filled.

    A software rasteriser fills such triangles for a fraction of what screen-space line segments
    of the same look cost (the 3-pixel line traces cost 12 ms of a 40 ms frame, docs/studio.md)."""
    pts = np.asarray(pts, dtype=np.float64)
    a, b = pts[:-1], pts[1:]
    d = b - a
    d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    side = np.cross(d, [0.0, 0.0, 1.0])
    upright = np.linalg.norm(side, axis=1) < 1e-9
    side[upright] = np.cross(d[upright], [1.0, 0.0, 0.0])
    side /= np.linalg.norm(side, axis=1, keepdims=True)
    h, e = 0.5 * width * side, 0.5 * width * d
    a, b = a - e, b + e
    verts = np.stack([a - h, a + h, b + h, b - h], axis=1).reshape(-1, 3)
    k = 4 * np.arange(len(d), dtype=np.uint32)[:, None]
    faces = np.concatenate([k + np.array([0, 1, 2], np.uint32), k + np.array([0, 2, 3], np.uint32)])
    return Mesh(verts.astype(np.float32), faces)


def centred(cells: list[Cell], bounds: Bounds) -> list[Cell]:
    """``cells`` moved (in x and y, by whole cells) to the middle of the floor."""
    if not cells:
        return cells
    lo = [min(c[a] for c in cells) for a in (0, 1)]
    hi = [max(c[a] for c in cells) for a in (0, 1)]
    dx = (bounds.nx - (hi[0] - lo[0] + 1)) // 2 - lo[0]
    dy = (bounds.ny - (hi[1] - lo[1] + 1)) // 2 - lo[1]
    return [(c[0] + dx, c[1] + dy, c[2]) for c in cells]


def centring_offset(pos: np.ndarray, bounds: Bounds) -> np.ndarray:
    """(3,) the shift in x and y (cells) that puts the mean of the points ``pos`` (B, 3) on the
    middle of the floor."""
    return np.array([bounds.nx / 2, bounds.ny / 2, 0.0]) - np.r_[pos[:, :2].mean(axis=0), 0.0]


def outline(cells: Sequence[Sequence[int]]) -> np.ndarray:
    """(S, 2, 3) float32 segments: the edges of the solid that ``cells`` fill (each cell the
    unit cube from its integer corner), without the edges inside a flat face or inside the
    solid, so a piece's outline reads as its shape and not as a grid."""
    filled = {tuple(int(v) for v in c) for c in cells}
    segs = []
    seen: set[tuple[int, tuple[int, int, int]]] = set()
    for c in filled:
        for axis in range(3):
            b, d = [k for k in range(3) if k != axis]
            for db in (0, 1):
                for dd in (0, 1):
                    p = list(c)
                    p[b] += db
                    p[d] += dd
                    key = (axis, (p[0], p[1], p[2]))
                    if key in seen:
                        continue
                    seen.add(key)
                    if _on_outline(filled, axis, p):
                        q = list(p)
                        q[axis] += 1
                        segs.append([p, q])
    return np.array(segs, dtype=np.float32).reshape(-1, 2, 3)


def _on_outline(filled: set[tuple[int, ...]], axis: int, p: list[int]) -> bool:
    """Whether the unit edge from corner ``p`` along ``axis`` is a crease of the solid: the
    four cells around it are one or three filled, or two filled across a diagonal."""
    b, d = [k for k in range(3) if k != axis]
    around = []
    for db in (-1, 0):
        for dd in (-1, 0):
            c = list(p)
            c[b] += db
            c[d] += dd
            around.append(tuple(c) in filled)
    n = sum(around)
    # around is (-1,-1), (-1,0), (0,-1), (0,0): the diagonals are 0 & 3 and 1 & 2
    return n in (1, 3) or (n == 2 and around[0] == around[3])
