"""Load case files, ``roombots-load`` version 1 (docs/formats.md, "Load case"; schema in
planner/io/schemas/load.schema.json).

Read and checked whole before a LoadCase is built, sizes before contents, like the shape and
recipe files: a bad file is refused with a FormatError naming the field (a JSON path such as
"bodies[0].cells[3][2]"). Whether the cells are in the piece is the load test's check (it names
the cell), since one load file may serve several designs.
"""

from __future__ import annotations

import math
from typing import Any

from planner.io.fields import VERSION, FormatError
from planner.io.fields import kind_of as _kind
from planner.io.fields import read_cell as _cell
from planner.io.fields import read_header as _header
from planner.io.fields import read_list as _list
from planner.io.fields import read_object as _obj
from planner.io.fields import read_text as _str
from planner.io.formats import load_json_file
from sim.assembly.loads import CellForce, LoadCase, PushedPlate, RestingBody

LOAD_FORMAT = "roombots-load"
LOAD_KEYS = {"format", "version", "name", "description", "forces", "bodies", "plates"}
LOAD_REQUIRED = {"format", "version", "name"}
MAX_FORCES = 2048
MAX_BODIES = 8
MAX_BODY_CELLS = 2048
MAX_FORCE_N = 10_000.0
"""Largest force component (N): a tonne's weight, ten times any furniture load."""
MAX_MASS_KG = 1_000.0
HORIZONTAL = ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0))


def _number(v, field: str, lo: float, hi: float) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float):
        raise FormatError(field, f"must be a number, got {_kind(v)}")
    x = float(v)
    if not math.isfinite(x) or not lo <= x <= hi:
        raise FormatError(field, f"must be between {lo:g} and {hi:g}, got {v!r}")
    return x


def _mass(v, field: str) -> float:
    m = _number(v, field, 0.0, MAX_MASS_KG)
    if m <= 0.0:
        raise FormatError(field, "must be more than 0")
    return m


def _cells(v, field: str, one_level: bool) -> tuple[tuple[int, int, int], ...]:
    raw = _list(v, field, 1, MAX_BODY_CELLS)
    out = [_cell(c, f"{field}[{n}]") for n, c in enumerate(raw)]
    seen: set[tuple[int, int, int]] = set()
    for n, c in enumerate(out):
        if c in seen:
            raise FormatError(f"{field}[{n}]", f"cell {list(c)} is given twice")
        seen.add(c)
        if one_level and c[2] != out[0][2]:
            raise FormatError(
                f"{field}[{n}][2]", f"a resting body lies on one level: k = {out[0][2]}, not {c[2]}"
            )
    return tuple(out)


def _force(v, field: str) -> CellForce:
    _obj(v, field, {"cell", "force_n"}, {"cell", "force_n"})
    f = _list(v["force_n"], f"{field}.force_n", 3, 3)
    fx, fy, fz = (
        _number(x, f"{field}.force_n[{a}]", -MAX_FORCE_N, MAX_FORCE_N) for a, x in enumerate(f)
    )
    return CellForce(_cell(v["cell"], f"{field}.cell"), (fx, fy, fz))


def _body(v, field: str) -> RestingBody:
    _obj(v, field, {"cells", "mass_kg"}, {"cells", "mass_kg"})
    return RestingBody(
        _cells(v["cells"], f"{field}.cells", True), _mass(v["mass_kg"], f"{field}.mass_kg")
    )


def _plate(v, field: str) -> PushedPlate:
    _obj(v, field, {"cells", "direction", "mass_kg"}, {"cells", "direction", "mass_kg"})
    d = _list(v["direction"], f"{field}.direction", 3, 3)
    if (
        not all(isinstance(x, int) and not isinstance(x, bool) for x in d)
        or tuple(d) not in HORIZONTAL
    ):
        raise FormatError(
            f"{field}.direction",
            f"must be a horizontal lattice axis such as [0, 1, 0], got {d!r}"[:120],
        )
    return PushedPlate(
        _cells(v["cells"], f"{field}.cells", False),
        (int(d[0]), int(d[1]), int(d[2])),
        _mass(v["mass_kg"], f"{field}.mass_kg"),
    )


def load_from_json(obj) -> LoadCase:
    """The LoadCase of a ``roombots-load`` v1 object; FormatError naming the field if bad."""
    o = _header(obj, LOAD_FORMAT, LOAD_KEYS, LOAD_REQUIRED)
    name = _str(o["name"], "name")
    if "description" in o:
        _str(o["description"], "description", 2000, lines=True)
    forces = _list(o.get("forces", []), "forces", 0, MAX_FORCES)
    bodies = _list(o.get("bodies", []), "bodies", 0, MAX_BODIES)
    plates = _list(o.get("plates", []), "plates", 0, MAX_BODIES)
    if not (forces or bodies or plates):
        raise FormatError("forces", "a load case needs at least one force, body or plate")
    return LoadCase(
        name,
        forces=tuple(_force(v, f"forces[{n}]") for n, v in enumerate(forces)),
        bodies=tuple(_body(v, f"bodies[{n}]") for n, v in enumerate(bodies)),
        plates=tuple(_plate(v, f"plates[{n}]") for n, v in enumerate(plates)),
    )


def load_to_json(case: LoadCase, description: str | None = None) -> dict[str, Any]:
    """The ``roombots-load`` v1 object of ``case`` (load_from_json gives it back equal)."""
    out: dict[str, Any] = {"format": LOAD_FORMAT, "version": VERSION, "name": case.name}
    if description is not None:
        out["description"] = description
    if case.forces:
        out["forces"] = [{"cell": list(f.cell), "force_n": list(f.force)} for f in case.forces]
    if case.bodies:
        out["bodies"] = [
            {"cells": [list(c) for c in b.cells], "mass_kg": b.mass_kg} for b in case.bodies
        ]
    if case.plates:
        out["plates"] = [
            {
                "cells": [list(c) for c in p.cells],
                "direction": list(p.direction),
                "mass_kg": p.mass_kg,
            }
            for p in case.plates
        ]
    return out


def load_load_file(path) -> LoadCase:
    """Read a ``roombots-load`` file (FormatError if it cannot be read or is not valid)."""
    return load_from_json(load_json_file(path))


__all__ = ["LOAD_FORMAT", "load_from_json", "load_load_file", "load_to_json"]
