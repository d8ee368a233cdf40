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
OPTIONAL = (
    "segment_s",
    "search",
    "steering_s",
    "law",
    "phase_bias_rad",
    "directions",
    "controller",
)
CONTROLLERS = ("predictive", "feedback")
"""The navigators a gait file may name (steering.controller)."""
LAW_FIELDS = ("kind", "gain", "heading_offset_rad")


def _num(v: Any, field: str, lo: float, hi: float) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise ValueError(f"{field}: must be a finite number")
    if not lo <= v <= hi:
        raise ValueError(f"{field}: must be in [{lo:g}, {hi:g}], got {v!r}")
    return float(v)


def _keys(obj: dict, required: tuple, optional: tuple, where: str) -> None:
    """ValueError naming ``where`` for a key of ``obj`` not known, or a required one missing."""
    unknown = sorted(str(k) for k in obj if k not in required + optional)
    if unknown:
        raise ValueError(f"{where}: unknown key {unknown[0][:40]!r}")
    for k in required:
        if k not in obj:
            raise ValueError(f"{where}: missing {k!r}")


def check_axis_parts(steering: dict[str, Any], part_names: list[str]) -> None:
    """ValueError naming the field if the heading axis of ``steering`` (its law's or its walking
    directions') names a part the robot, of parts ``part_names``, does not have."""
    for where, obj in (("law", steering.get("law")), ("directions", steering.get("directions"))):
        for name in (obj or {}).get("axis_parts", []):
            if name not in part_names:
                raise ValueError(
                    f"steering.{where}.axis_parts: {str(name)[:40]!r} is not a part of the robot "
                    f"(its parts: {', '.join(part_names[:4])}, ...)"
                )


def read_steerable(path: str) -> dict[str, Any]:
    """The steerable gait file at ``path``, checked for its robot; ValueError naming the file
    and the problem."""
    import json
    from pathlib import Path

    from sim.locomotion.robots import get_robot

    try:
        record = json.loads(Path(path).read_text())
        robot = get_robot(str(record["robot"]))
        check_axis_parts(check_steering(record, robot.n_joints, len(robot.edges)), robot.part_names)
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f"{path}: {exc}") from None
    return record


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
    _keys(st, REQUIRED, OPTIONAL, "steering")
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
    if "controller" in st and st["controller"] not in CONTROLLERS:
        raise ValueError(
            f"steering.controller: must be one of {', '.join(CONTROLLERS)}, got "
            f"{str(st['controller'])[:40]!r}"
        )
    if "law" in st:
        _check_law(st["law"])
    if "directions" in st:
        _check_directions(st["directions"], n_joints, n_edges)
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
    unknown = sorted(
        str(k) for k in law if k not in (*LAW_FIELDS, "search", "source", "axis_parts", "window_s")
    )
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
    if "axis_parts" in law:
        axis = law["axis_parts"]
        if (
            not isinstance(axis, list)
            or len(axis) != 2
            or not all(isinstance(a, str) for a in axis)
        ):
            raise ValueError("steering.law.axis_parts: must be two part names")
    if "window_s" in law:
        _num(law["window_s"], "steering.law.window_s", 0.02, 60.0)
    if "search" in law and not isinstance(law["search"], dict):
        raise ValueError("steering.law.search: must be an object")


DIRECTION_FIELDS = ("u", "course_offset_rad", "speed_m_s", "turn_rate_rad_s")
DIRECTION_OPTIONAL = ("origin", "spread_rad")
DIRECTIONS_KEYS = ("axis_parts", "gaits", "measured", "searches", "directions_s")


def _check_directions(dirs: Any, n_joints: int, n_edges: int | None) -> None:
    """steering.directions: the walking directions (sim.locomotion.steering.direction_set)."""
    if not isinstance(dirs, dict):
        raise ValueError("steering.directions: must be an object")
    unknown = sorted(str(k) for k in dirs if k not in DIRECTIONS_KEYS)
    if unknown:
        raise ValueError(f"steering.directions: unknown key {unknown[0][:40]!r}")
    axis = dirs.get("axis_parts")
    if not isinstance(axis, list) or len(axis) != 2 or not all(isinstance(a, str) for a in axis):
        raise ValueError("steering.directions.axis_parts: must be two part names")
    gaits = dirs.get("gaits")
    if not isinstance(gaits, list) or not 1 <= len(gaits) <= 64:
        raise ValueError("steering.directions.gaits: must be a list of 1 to 64 gaits")
    for i, g in enumerate(gaits):
        where = f"steering.directions.gaits[{i}]"
        if not isinstance(g, dict):
            raise ValueError(f"{where}: must be an object")
        _keys(g, DIRECTION_FIELDS, DIRECTION_OPTIONAL, where)
        u = g["u"]
        size = 2 * n_joints + (n_edges or 0)
        if not isinstance(u, list) or (n_edges is not None and len(u) != size) or len(u) > 1000:
            count = f"{size} " if n_edges is not None else ""
            raise ValueError(f"{where}.u: must be a list of {count}numbers")
        for k, x in enumerate(u):
            _num(x, f"{where}.u[{k}]", -1e6, 1e6)
        for amp in u[:n_joints]:
            if not 0.0 <= amp <= 1.0:
                raise ValueError(f"{where}.u: amplitudes (the first {n_joints}) must be in [0, 1]")
        _num(g["course_offset_rad"], f"{where}.course_offset_rad", -2 * math.pi, 2 * math.pi)
        _num(g["speed_m_s"], f"{where}.speed_m_s", 0.0, 10.0)
        _num(g["turn_rate_rad_s"], f"{where}.turn_rate_rad_s", -100.0, 100.0)


def straight_speed(steering: dict[str, Any]) -> float:
    """The best straight-line speed a steerable gait file knows (m/s): its map's turn 0,
    speed 1 entry, the speed of the base gait it was searched from when the closed-loop
    search changed the base (steering.law.search.base_from), or its fastest walking direction
    (steering.directions), whichever is fastest."""
    speed = next(
        float(e["speed_m_s"]) for e in steering["map"] if e["turn"] == 0 and e["speed"] == 1
    )
    before = steering.get("law", {}).get("search", {}).get("base_from", {})
    walks = [float(g["speed_m_s"]) for g in steering.get("directions", {}).get("gaits", [])]
    return max(speed, float(before.get("straight_m_s", 0.0)), *walks)
