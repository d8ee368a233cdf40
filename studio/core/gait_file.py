"""The gait file (``roombots-gait/1``, docs/locomotion.md) checked before it is run.

sim.locomotion.optimize.replay trusts its record: a list or ``null`` raises from deep inside,
``duration: 1e7`` sizes arrays of hundreds of GiB, ``timestep: 0`` divides by zero, NaN in
``u`` plays a meaningless gait and exits 0. Every field the replay reads is checked here
against its type and bounds, and unknown keys are refused, so that a bad file costs one line
naming the field (BadInput), and a good one runs within a bounded time.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any

from studio.core.service import BadInput

FORMAT = "roombots-gait/1"
"""sim.locomotion.optimize.FORMAT (kept here so the check needs no MuJoCo)."""
SETTINGS = ("rotation", "hybrid-rotation", "oscillation", "hybrid")
MODES = ("locked", "oscillation", "rotation")
"""sim.locomotion.cpg.MODE_NAMES."""
MAX_DURATION = 60.0
"""Longest episode (s) of a gait file or a `roombots gait` run."""
MAX_STEPS = 20_000
"""Most physics steps per episode (duration / timestep): 30 s at the default step is 4,500."""
MAX_PARTS = 1000
"""Most joints or couplings of a gait (a robot of over 300 modules)."""

Range = tuple[float, float]
EPISODE: dict[str, Range] = {
    "duration": (0.1, MAX_DURATION),
    "settle": (0.0, 59.0),
    "control_dt": (0.005, 0.1),
    "perturb": (0.0, 0.1),
    "segment": (0.02, 60.0),
}
"""sim.locomotion.evaluate.EpisodeSpec's fields and their bounds (s, rad)."""
PHYSICS: dict[str, Range] = {
    "timestep": (0.001, 0.02),
    "part_mass": (0.01, 10.0),
    "collision_radius": (0.05, 0.5),
    "friction": (0.0, 10.0),
    "kp": (0.01, 1000.0),
    "kv": (0.0, 100.0),
    "armature": (0.0, 1.0),
    "noload_factor": (1.0, 100.0),
    "iterations": (1, 1000),
}
"""sim.model_builder.PhysicsParams's fields and their bounds (SI)."""
INT_FIELDS = {"iterations"}
KEYS = {
    "format": True,
    "robot": True,
    "mode": True,
    "joints": True,
    "couplings": True,
    "optimizer": False,
    "seed": False,
    "particles": False,
    "iterations": False,
    "evaluations": False,
    "episode": False,
    "physics": False,
    "u": False,
    "r_max": False,
    "best_fitness_cm_s": False,
    "selection": False,
    "history_cm_s": False,
    "diverged_episodes": False,
    "optimisation_s": False,
    "validated": False,
    "steering": False,
}
"""The record's keys (run_gait's, and a steerable gait's ``steering``: checked by
sim.locomotion.steering.record), True where required."""


def _kind(v: Any) -> str:
    if isinstance(v, bool):
        return "a boolean"
    return {int: "an integer", float: "a number", str: "a string", list: "a list"}.get(
        type(v), "null" if v is None else "an object" if isinstance(v, dict) else type(v).__name__
    )


def _number(v: Any, field: str, lo: float, hi: float, integer: bool = False) -> float:
    ok = isinstance(v, int) if integer else isinstance(v, int | float)
    if isinstance(v, bool) or not ok:
        raise BadInput(
            f"{field}: must be {'an integer' if integer else 'a number'}, got {_kind(v)}"
        )
    if not math.isfinite(v) or not lo <= v <= hi:
        raise BadInput(f"{field}: must be in [{lo:g}, {hi:g}], got {v!r}"[:200])
    return v


def _object(v: Any, field: str, keys: set[str] | dict[str, bool]) -> dict[str, Any]:
    if not isinstance(v, dict):
        raise BadInput(f"{field}: must be an object, got {_kind(v)}")
    unknown = sorted(str(k) for k in v if k not in keys)
    if unknown:
        shown = ", ".join(repr(k[:40]) for k in unknown[:5])
        raise BadInput(f"{field}: unknown key(s) {shown}; valid: {', '.join(keys)}"[:300])
    required = [k for k, need in keys.items() if need] if isinstance(keys, dict) else list(keys)
    missing = [k for k in required if k not in v]
    if missing:
        raise BadInput(f"{field}: missing {', '.join(missing)}")
    return v


def _list(v: Any, field: str, hi: int = MAX_PARTS) -> list[Any]:
    if not isinstance(v, list):
        raise BadInput(f"{field}: must be a list, got {_kind(v)}")
    if len(v) > hi:
        raise BadInput(f"{field}: at most {hi} entries, got {len(v)}")
    return v


def _text(v: Any, field: str, choices: tuple[str, ...] | None = None, hi: int = 300) -> str:
    if not isinstance(v, str) or not 0 < len(v) <= hi or not v.isprintable():
        raise BadInput(f"{field}: must be printable text of 1 to {hi} characters")
    if choices is not None and v not in choices:
        raise BadInput(f"{field}: must be one of {', '.join(choices)}, got {v!r}")
    return v


def _fields(v: Any, field: str, bounds: dict[str, Range]) -> None:
    """An object of optional bounded numbers (the episode, the physics)."""
    for key, value in _object(v, field, dict.fromkeys(bounds, False)).items():
        lo, hi = bounds[key]
        _number(value, f"{field}.{key}", lo, hi, integer=key in INT_FIELDS and field == "physics")


def check_gait(record: Any) -> dict[str, Any]:
    """``record`` (a gait file's JSON) if it is a valid, bounded gait file, else BadInput naming
    the field. Does not look at the robot; check_against_robot does, once it is known."""
    rec = _object(record, "gait file", KEYS)
    if rec["format"] != FORMAT:
        raise BadInput(f"format: must be {FORMAT!r}, got {str(rec['format'])[:40]!r}")
    _text(rec["robot"], "robot")
    _text(rec["mode"], "mode", SETTINGS)
    if "optimizer" in rec:
        _text(rec["optimizer"], "optimizer", hi=40)
    if "seed" in rec:
        _number(rec["seed"], "seed", 0, 2**32 - 1, integer=True)
    episode = rec.get("episode", {})
    physics = rec.get("physics", {})
    _fields(episode, "episode", EPISODE)
    _fields(physics, "physics", PHYSICS)
    spec = _defaults("sim.locomotion.evaluate", "EpisodeSpec") | episode
    phys = _defaults("sim.model_builder", "PhysicsParams") | physics
    if spec["settle"] >= spec["duration"]:
        raise BadInput(
            f"episode.settle ({spec['settle']:g} s) must be shorter than "
            f"episode.duration ({spec['duration']:g} s)"
        )
    steps = spec["duration"] / phys["timestep"]
    if steps > MAX_STEPS:
        raise BadInput(
            f"episode.duration / physics.timestep is {steps:.0f} physics steps, more than "
            f"the {MAX_STEPS} allowed"
        )
    for n, j in enumerate(_list(rec["joints"], "joints")):
        where = f"joints[{n}]"
        _object(j, where, {"name": False, "mode": True, "R": False, "X": False})
        if "name" in j:
            _text(j["name"], f"{where}.name", hi=120)
        _text(j["mode"], f"{where}.mode", MODES)
        for key in ("R", "X"):
            if key in j or "u" not in rec:
                _number(j.get(key), f"{where}.{key}", -1e3, 1e3)
    for n, c in enumerate(_list(rec["couplings"], "couplings")):
        where = f"couplings[{n}]"
        _object(c, where, {"i": False, "j": False, "psi": False})
        for key in ("i", "j"):
            if key in c:
                _number(c[key], f"{where}.{key}", 0, MAX_PARTS, integer=True)
        if "psi" in c or "u" not in rec:
            _number(c.get("psi"), f"{where}.psi", -1e3, 1e3)
    if "u" in rec:
        for n, v in enumerate(_list(rec["u"], "u", 3 * MAX_PARTS)):
            _number(v, f"u[{n}]", -1e3, 1e3)
    if "r_max" in rec:
        _number(rec["r_max"], "r_max", 1e-3, 10.0)
    if "validated" in rec:
        val = rec["validated"]
        if not isinstance(val, dict):
            raise BadInput(f"validated: must be an object, got {_kind(val)}")
        if "mean_cm_s" in val:
            _number(val["mean_cm_s"], "validated.mean_cm_s", -1e6, 1e6)
    return rec


def check_against_robot(record: dict[str, Any], n_joints: int, n_edges: int) -> None:
    """BadInput unless the gait has one entry per joint and coupling of its robot (and ``u``
    the length of their unit-cube vector, 2 J + E)."""
    if len(record["joints"]) != n_joints or len(record["couplings"]) != n_edges:
        raise BadInput(
            f"joints/couplings: the file has {len(record['joints'])} joints and "
            f"{len(record['couplings'])} couplings; robot {str(record['robot'])[:80]!r} has "
            f"{n_joints} and {n_edges}"
        )
    if "u" in record and len(record["u"]) != 2 * n_joints + n_edges:
        raise BadInput(
            f"u: must have 2 x {n_joints} joints + {n_edges} couplings = "
            f"{2 * n_joints + n_edges} entries, got {len(record['u'])}"
        )


def _defaults(module: str, name: str) -> dict[str, Any]:
    """The dataclass ``module.name``'s field defaults (the values a file may leave out)."""
    import importlib

    cls = getattr(importlib.import_module(module), name)
    return {f.name: f.default for f in dataclasses.fields(cls)}
