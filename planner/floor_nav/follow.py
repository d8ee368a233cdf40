"""Following a path of waypoints: the look-ahead point a heading controller steers toward."""

from __future__ import annotations

import math


def path_length(path: list[tuple[float, float]]) -> float:
    return sum(math.dist(a, b) for a, b in zip(path[:-1], path[1:], strict=True))


def _closest(path: list[tuple[float, float]], p: tuple[float, float]) -> tuple[int, float]:
    """(segment index, parameter in [0, 1]) of the point of ``path`` closest to ``p``."""
    best = (0, 0.0, math.inf)
    for k, (a, b) in enumerate(zip(path[:-1], path[1:], strict=True)):
        dx, dy = b[0] - a[0], b[1] - a[1]
        ll = dx * dx + dy * dy
        t = 0.0 if ll == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / ll))
        d = math.dist(p, (a[0] + t * dx, a[1] + t * dy))
        if d < best[2]:
            best = (k, t, d)
    return best[0], best[1]


def remaining_length(path: list[tuple[float, float]], p: tuple[float, float]) -> float:
    """Length of ``path`` from the point closest to ``p`` to its end (m)."""
    if len(path) < 2:
        return 0.0
    k, t = _closest(path, p)
    rest = (1 - t) * math.dist(path[k], path[k + 1])
    return rest + path_length(path[k + 1 :])


def lookahead_point(
    path: list[tuple[float, float]], p: tuple[float, float], ahead: float
) -> tuple[float, float]:
    """The point ``ahead`` m along ``path`` beyond the point closest to ``p`` (its end if the
    rest is shorter): pure pursuit's carrot."""
    if len(path) < 2:
        return path[-1]
    k, t = _closest(path, p)
    a, b = path[k], path[k + 1]
    left = ahead
    cur = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
    while True:
        seg = math.dist(cur, b)
        if seg >= left:
            f = left / seg if seg > 0 else 0.0
            return (cur[0] + f * (b[0] - cur[0]), cur[1] + f * (b[1] - cur[1]))
        left -= seg
        k += 1
        if k + 1 >= len(path):
            return path[-1]
        cur, b = b, path[k + 1]
