"""Obstacle files, ``roombots-obstacles`` version 1 (docs/formats.md, "Obstacles").

A rectangle of floor (the map's bounds) and axis-aligned boxes standing on it, in metres. The
whole file is checked before anything is built; a bad one raises NavError naming the field.
"""

from __future__ import annotations

import json
import math
import pathlib
from dataclasses import dataclass
from typing import Any

OBSTACLES_FORMAT = "roombots-obstacles"
VERSION = 1
MAX_BOXES = 256
MAX_EXTENT_M = 50.0
"""Largest side of the map (m)."""
MAX_FILE_BYTES = 1 << 20
DEFAULT_HEIGHT_M = 0.3


class NavError(ValueError):
    """Bad navigation input (file, field, target); the message names it."""


@dataclass(frozen=True)
class Box:
    """An axis-aligned obstacle standing on the floor (m)."""

    lo: tuple[float, float]
    hi: tuple[float, float]
    height: float = DEFAULT_HEIGHT_M

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        """Whether (x, y) lies inside the box grown by ``margin`` (m)."""
        return (
            self.lo[0] - margin <= x <= self.hi[0] + margin
            and self.lo[1] - margin <= y <= self.hi[1] + margin
        )


@dataclass(frozen=True)
class Obstacles:
    """The floor map: bounds (x_min, y_min, x_max, y_max) m and the boxes on it."""

    bounds: tuple[float, float, float, float]
    boxes: tuple[Box, ...] = ()
    name: str = "floor"

    def inside(self, x: float, y: float, margin: float = 0.0) -> bool:
        """Whether (x, y) is on the map at least ``margin`` from its edges."""
        x0, y0, x1, y1 = self.bounds
        return x0 + margin <= x <= x1 - margin and y0 + margin <= y <= y1 - margin

    def box_at(self, x: float, y: float, margin: float = 0.0) -> int | None:
        """Index of the first box containing (x, y) grown by ``margin``, or None."""
        for k, b in enumerate(self.boxes):
            if b.contains(x, y, margin):
                return k
        return None


def open_floor(points: list[tuple[float, float]], margin: float = 1.5) -> Obstacles:
    """A square map without obstacles round the origin, large enough for ``points``."""
    half = max([3.0] + [max(abs(x), abs(y)) + margin for x, y in points])
    half = min(half, MAX_EXTENT_M / 2)
    return Obstacles((-half, -half, half, half), (), "open floor")


def _num(v: Any, field: str) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise NavError(f"{field}: must be a finite number, got {json.dumps(v)[:40]}")
    if abs(v) > 1e4:
        raise NavError(f"{field}: must be within +-10000 m, got {v}")
    return float(v)


def _pair(v: Any, field: str) -> tuple[float, float]:
    if not isinstance(v, list) or len(v) != 2:
        raise NavError(f"{field}: must be [x, y] in metres")
    return _num(v[0], f"{field}[0]"), _num(v[1], f"{field}[1]")


def _keys(v: Any, field: str, required: set[str], optional: set[str]) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise NavError(f"{field}: must be an object")
    unknown = sorted(str(k) for k in v if k not in required | optional)
    if unknown:
        raise NavError(f"{field}: unknown key {unknown[0][:40]!r}")
    missing = sorted(required - set(v))
    if missing:
        raise NavError(f"{field}: missing {missing[0]!r}")
    return v


def obstacles_from_json(data: Any) -> Obstacles:
    """The map of an obstacle file's JSON object; NavError naming the field if it is bad."""
    d = _keys(data, "obstacles file", {"format", "version", "bounds_m"}, {"name", "boxes"})
    if d["format"] != OBSTACLES_FORMAT:
        raise NavError(f"format: must be {OBSTACLES_FORMAT!r}, got {str(d['format'])[:40]!r}")
    if d["version"] != VERSION or isinstance(d["version"], bool):
        raise NavError(f"version: this reader knows version {VERSION}, got {d['version']!r}")
    name = d.get("name", "floor")
    if not isinstance(name, str) or not 0 < len(name) <= 200:
        raise NavError("name: must be text of 1 to 200 characters")
    b = d["bounds_m"]
    if not isinstance(b, list) or len(b) != 4:
        raise NavError("bounds_m: must be [x_min, y_min, x_max, y_max] in metres")
    x0, y0, x1, y1 = (_num(v, f"bounds_m[{i}]") for i, v in enumerate(b))
    if not (x0 < x1 and y0 < y1):
        raise NavError("bounds_m: x_min < x_max and y_min < y_max are needed")
    if x1 - x0 > MAX_EXTENT_M or y1 - y0 > MAX_EXTENT_M:
        raise NavError(f"bounds_m: each side at most {MAX_EXTENT_M:g} m")
    raw = d.get("boxes", [])
    if not isinstance(raw, list):
        raise NavError("boxes: must be a list")
    if len(raw) > MAX_BOXES:
        raise NavError(f"boxes: at most {MAX_BOXES}, got {len(raw)}")
    boxes = []
    for k, r in enumerate(raw):
        f = f"boxes[{k}]"
        _keys(r, f, {"min_m", "max_m"}, {"height_m"})
        lo, hi = _pair(r["min_m"], f"{f}.min_m"), _pair(r["max_m"], f"{f}.max_m")
        if not (lo[0] < hi[0] and lo[1] < hi[1]):
            raise NavError(f"{f}: min_m must be below max_m in x and y")
        h = _num(r.get("height_m", DEFAULT_HEIGHT_M), f"{f}.height_m")
        if not 0.01 <= h <= 3.0:
            raise NavError(f"{f}.height_m: must be in [0.01, 3] m, got {h}")
        boxes.append(Box(lo, hi, h))
    return Obstacles((x0, y0, x1, y1), tuple(boxes), name)


def obstacles_to_json(obs: Obstacles) -> dict[str, Any]:
    return {
        "format": OBSTACLES_FORMAT,
        "version": VERSION,
        "name": obs.name,
        "bounds_m": list(obs.bounds),
        "boxes": [
            {"min_m": list(b.lo), "max_m": list(b.hi), "height_m": b.height} for b in obs.boxes
        ],
    }


def load_obstacles(path: str | pathlib.Path) -> Obstacles:
    """Read an obstacle file; NavError (naming the file) if it cannot be read or is bad."""
    p = pathlib.Path(path)
    try:
        if p.stat().st_size > MAX_FILE_BYTES:
            raise NavError(f"{p}: larger than {MAX_FILE_BYTES} bytes")
        data = json.loads(p.read_text(encoding="utf-8"), parse_constant=_no_constant)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise NavError(f"{p}: cannot read an obstacles file ({exc})") from None
    except NavError:
        raise
    return obstacles_from_json(data)


def _no_constant(name: str) -> float:
    raise NavError(f"{name} is not allowed in an obstacles file")
