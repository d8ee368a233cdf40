"""The ``steering`` object of a steerable gait file (docs/formats.md, "Steerable gait"),
checked before it is used: a bad one is refused with one line naming the field."""

from __future__ import annotations

import math
from typing import Any

STEERING_VERSION = 1
MAP_FIELDS = (
    "turn",
    "speed",
    "speed_m_s",
    "speed_spread_m_s",
    "turn_rate_rad_s",
    "turn_rate_spread_rad_s",
    "self_contact",
    "course_offset_rad",
    "course_rate_rad_s",
)
FIT_FIELDS = ("rate_at_zero_rad_s", "rate_per_turn_rad_s", "speed_m_s")
REQUIRED = ("version", "offset_bias_rad", "amplitude_asymmetry", "radius_m", "map", "fit")
OPTIONAL = ("segment_s", "search", "steering_s", "law", "phase_bias_rad")
LAW_FIELDS = ("kind", "gain", "heading_offset_rad")


def _num(v: Any, field: str, lo: float, hi: float) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise ValueError(f"{field}: must be a finite number")
    if not lo <= v <= hi:
        raise ValueError(f"{field}: must be in [{lo:g}, {hi:g}], got {v!r}")
    return float(v)


def check_steering(record: Any, n_joints: int, n_edges: int | None = None) -> dict[str, Any]:
    """``record['steering']`` if the gait file is a valid steerable gait for a robot of
    ``n_joints`` joints (and ``n_edges`` couplings, when given: the length of
    ``phase_bias_rad``), else ValueError naming the field."""
    if not isinstance(record, dict) or "steering" not in record:
        raise ValueError(
            "steering: missing: not a steerable gait file (make one with `roombots gait "
            "--steerable`, or use web_assets/gaits/<ROBOT>.json)"
        )
    st = record["steering"]
    if not isinstance(st, dict):
        raise ValueError("steering: must be an object")
    unknown = sorted(str(k) for k in st if k not in REQUIRED + OPTIONAL)
    if unknown:
        raise ValueError(f"steering: unknown key {unknown[0][:40]!r}")
    for k in REQUIRED:
        if k not in st:
            raise ValueError(f"steering: missing {k!r}")
    if st["version"] != STEERING_VERSION or isinstance(st["version"], bool):
        raise ValueError(f"steering.version: this reader knows {STEERING_VERSION}")
    for key, hi in (("offset_bias_rad", math.pi), ("amplitude_asymmetry", 1.0)):
        v = st[key]
        if not isinstance(v, list) or len(v) != n_joints:
            raise ValueError(f"steering.{key}: must be a list of {n_joints} numbers")
        for i, x in enumerate(v):
            _num(x, f"steering.{key}[{i}]", -hi, hi)
    if "phase_bias_rad" in st:
        v = st["phase_bias_rad"]
        size = "" if n_edges is None else f"{n_edges} "
        if not isinstance(v, list) or (n_edges is not None and len(v) != n_edges) or len(v) > 1000:
            raise ValueError(f"steering.phase_bias_rad: must be a list of {size}numbers")
        for i, x in enumerate(v):
            _num(x, f"steering.phase_bias_rad[{i}]", -math.pi, math.pi)
    _num(st["radius_m"], "steering.radius_m", 0.01, 10.0)
    if "segment_s" in st:
        _num(st["segment_s"], "steering.segment_s", 0.02, 5.0)
    if not isinstance(st["map"], list) or not 1 <= len(st["map"]) <= 1000:
        raise ValueError("steering.map: must be a list of 1 to 1000 entries")
    for i, e in enumerate(st["map"]):
        if not isinstance(e, dict) or set(e) != set(MAP_FIELDS):
            raise ValueError(f"steering.map[{i}]: must have exactly {', '.join(MAP_FIELDS)}")
        _num(e["turn"], f"steering.map[{i}].turn", -1.0, 1.0)
        _num(e["speed"], f"steering.map[{i}].speed", 0.0, 1.0)
        for k in (*MAP_FIELDS[2:6], *MAP_FIELDS[7:]):
            _num(e[k], f"steering.map[{i}].{k}", -100.0, 100.0)
        _num(e["self_contact"], f"steering.map[{i}].self_contact", 0, 1e6)
    if "law" in st:
        _check_law(st["law"])
    fit = st["fit"]
    if not isinstance(fit, dict) or set(fit) != set(FIT_FIELDS):
        raise ValueError(f"steering.fit: must have exactly {', '.join(FIT_FIELDS)}")
    for k in FIT_FIELDS:
        _num(fit[k], f"steering.fit.{k}", -100.0, 100.0)
    return st


def _check_law(law: Any) -> None:
    """steering.law: the heading law the directions were searched for (closed_loop)."""
    if not isinstance(law, dict):
        raise ValueError("steering.law: must be an object")
    unknown = sorted(str(k) for k in law if k not in (*LAW_FIELDS, "search", "source"))
    if unknown:
        raise ValueError(f"steering.law: unknown key {unknown[0][:40]!r}")
    for k in LAW_FIELDS:
        if k not in law:
            raise ValueError(f"steering.law: missing {k!r}")
    if law["kind"] != "proportional":
        raise ValueError("steering.law.kind: this reader knows 'proportional'")
    _num(law["gain"], "steering.law.gain", 1e-3, 100.0)
    _num(law["heading_offset_rad"], "steering.law.heading_offset_rad", -10.0, 10.0)
    if law.get("source", "body") not in ("body", "course"):
        raise ValueError("steering.law.source: must be 'body' or 'course'")
    if "search" in law and not isinstance(law["search"], dict):
        raise ValueError("steering.law.search: must be an object")


def straight_speed(steering: dict[str, Any]) -> float:
    """The best straight-line speed a steerable gait file knows (m/s): its map's turn 0,
    speed 1 entry, or the speed of the base gait it was searched from when the closed-loop
    search changed the base (steering.law.search.base_from) and that one was faster."""
    speed = next(
        float(e["speed_m_s"]) for e in steering["map"] if e["turn"] == 0 and e["speed"] == 1
    )
    before = steering.get("law", {}).get("search", {}).get("base_from", {})
    return max(speed, float(before.get("straight_m_s", 0.0)))
