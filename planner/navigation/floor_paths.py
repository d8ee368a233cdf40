"""Way-finding on the connector floor around the structure built so far (our strategy).

Off a seed's approach map a metamodule of ours heads for a waypoint a few cells on towards the
seed and scores its steps by the open-floor step table (planner.navigation.floor_steps). That table knows
nothing of the structure: with a built piece of furniture between the metamodule and the seed,
the straight waypoint lies behind it and the metamodule swings in front of it for ever
(docs/assembly.md, "At scale: rooms of furniture"). Here the waypoint follows the floor around the
structure instead: a breadth-first distance field over the floor cells (x, y) that the
structure leaves free up to two cells high, grown by one cell so that paths keep a body's
width from it, from the seed's cells outward. The field is a pure function of the structure
and the seed, shared by every metamodule (each could compute it from the seeds it has heard
filled).
"""

from __future__ import annotations

import functools

import numpy as np

STEPS_4 = ((1, 0), (-1, 0), (0, 1), (0, -1))


def blocked_floor(shape: tuple[int, int], cells_local: np.ndarray, grow: int = 1) -> np.ndarray:
    """(X, Y) bool: floor cells under a structure cell at height 0 or 1 (``cells_local``
    (K, 3) in grid coordinates), grown by ``grow`` cells (Chebyshev)."""
    mask = np.zeros(shape, dtype=bool)
    c = np.asarray(cells_local, dtype=np.int64).reshape(-1, 3)
    c = c[(c[:, 2] <= 1) & (c[:, 0] >= 0) & (c[:, 1] >= 0)]
    c = c[(c[:, 0] < shape[0]) & (c[:, 1] < shape[1])]
    mask[c[:, 0], c[:, 1]] = True
    out = mask.copy()
    for dx in range(-grow, grow + 1):
        for dy in range(-grow, grow + 1):
            shifted = np.zeros_like(mask)
            xs = slice(max(dx, 0), shape[0] + min(dx, 0))
            xd = slice(max(-dx, 0), shape[0] + min(-dx, 0))
            ys = slice(max(dy, 0), shape[1] + min(dy, 0))
            yd = slice(max(-dy, 0), shape[1] + min(-dy, 0))
            shifted[xs, ys] = mask[xd, yd]
            out |= shifted
    return out


@functools.lru_cache(maxsize=128)
def floor_field(blocked: bytes, shape: tuple[int, int], goals: tuple) -> np.ndarray:
    """(X, Y) int32 4-connected steps over free floor cells to the nearest of ``goals``
    ((x, y) grid coordinates, free or not), -1 where unreachable. ``blocked``: the bytes of a
    bool (X, Y) array (hashable, so that the metamodules share one field).

    A breadth-first search from the goals in compiled code (scipy's csgraph on the grid's
    steps into free cells): a room's floor is tens of thousands of cells, searched once per
    seed."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    mask = np.frombuffer(blocked, dtype=bool).reshape(shape)
    field = np.full(shape, -1, dtype=np.int32)
    nx, ny = shape
    start = sorted({(int(x), int(y)) for x, y in goals if 0 <= x < nx and 0 <= y < ny})
    if not start:
        return field
    ids = np.arange(nx * ny).reshape(shape)
    leaves = ~mask  # a step leaves a free cell or a goal, and goes into a free cell
    leaves[tuple(np.array(start).T)] = True
    src, dst = [], []
    for dx, dy in STEPS_4:
        a = ids[max(-dx, 0) : nx - max(dx, 0), max(-dy, 0) : ny - max(dy, 0)]
        b = ids[max(dx, 0) : nx + min(dx, 0), max(dy, 0) : ny + min(dy, 0)]
        ok = leaves.reshape(-1)[a] & ~mask.reshape(-1)[b]
        src.append(a[ok])
        dst.append(b[ok])
    i, j = np.concatenate(src), np.concatenate(dst)
    graph = coo_matrix((np.ones(len(i)), (i, j)), shape=(nx * ny, nx * ny)).tocsr()
    d = dijkstra(
        graph, directed=True, unweighted=True, indices=[x * ny + y for x, y in start], min_only=True
    )
    reached = np.isfinite(d)
    field.reshape(-1)[reached] = d[reached].astype(np.int32)
    return field


def line_blocked(mask: np.ndarray, a: np.ndarray, b: np.ndarray) -> bool:
    """Whether the straight segment a -> b ((x, y) grid coordinates) crosses a blocked cell
    of ``mask`` after leaving a's own cell."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    n = int(np.ceil(2 * np.abs(b - a).max())) + 1
    pts = np.rint(a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)).astype(np.int64)
    pts = pts[(pts != np.rint(a).astype(np.int64)).any(axis=1)]
    inside = (pts >= 0).all(axis=1) & (pts < np.asarray(mask.shape)).all(axis=1)
    pts = pts[inside]
    return bool(mask[pts[:, 0], pts[:, 1]].any())


def field_waypoint(field: np.ndarray, start, goal, n_steps: int) -> tuple[int, int] | None:
    """The cell ``n_steps`` down ``field`` from ``start`` (ties: the neighbour nearer to
    ``goal``), or None when start and its neighbours are off the field."""
    x, y = int(start[0]), int(start[1])
    shape = field.shape

    def value(p) -> int:
        return int(field[p]) if 0 <= p[0] < shape[0] and 0 <= p[1] < shape[1] else -1

    p = (x, y)
    if value(p) < 0:
        near = [(value(q), q) for q in ((x + dx, y + dy) for dx, dy in STEPS_4) if value(q) >= 0]
        if not near:
            return None
        p = min(near)[1]
    g = np.asarray(goal, float)
    for _ in range(n_steps):
        d = value(p)
        if d <= 0:
            break
        down = [q for q in ((p[0] + dx, p[1] + dy) for dx, dy in STEPS_4) if 0 <= value(q) < d]
        p = min(down, key=lambda q: (float(np.hypot(*(np.asarray(q) - g))), q))
    return p
