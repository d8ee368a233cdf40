"""Shape and recipe files (JSON, versioned; docs/formats.md, schemas in planner/io/schemas/).

Import validates everything before building anything, and rejects a bad file whole with a
FormatError that names the field (a JSON path such as "seeds[3].cells[1][2]") and the seed. Sizes
are checked before contents, so hostile files (a million cells, huge numbers, deep nesting) are
refused quickly. Export then import gives an equal object.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Sequence
from typing import Any, NamedTuple

from planner.geometry.lattice import PITCH_M
from planner.geometry.metamodule import TYPE_NAMES
from planner.geometry.shapes import SHAPES
from planner.io.fields import (
    VERSION,
    FormatError,
)
from planner.io.fields import kind_of as _kind
from planner.io.fields import read_cell as _cell
from planner.io.fields import read_header as _header
from planner.io.fields import read_int as _int
from planner.io.fields import read_list as _list
from planner.io.fields import read_object as _obj
from planner.io.fields import read_text as _str
from planner.io.fields import short_repr as _short
from planner.recipes.errors import MAX_CELLS
from planner.recipes.solver import Cell, Recipe, Seed
from planner.recipes.verify import verify_seeds

SHAPE_FORMAT = "roombots-shape"
RECIPE_FORMAT = "roombots-recipe"
MAX_FILE_BYTES = 4_000_000
"""Largest file read: a full MAX_CELLS recipe is about 0.5 MB."""
N_CONFIGS = 1296
N_ROTATIONS = 24

SHAPE_KEYS = {"format", "version", "name", "cells", "description"}
RECIPE_KEYS = {"format", "version", "name", "pitch_m", "type", "seeds", "solve_time_s", "solver"}
SEED_KEYS = {"order", "shape", "cells", "foot_face", "config", "foot_rot", "support", "arrival"}


# ---------------------------------------------------------------- shapes


def shape_to_json(
    name: str, cells: Iterable[Sequence[int]], description: str | None = None
) -> dict[str, Any]:
    """A shape file object for ``cells`` (kept in the given order)."""
    out: dict[str, Any] = {"format": SHAPE_FORMAT, "version": VERSION, "name": name}
    if description:
        out["description"] = description
    out["cells"] = [[int(c[0]), int(c[1]), int(c[2])] for c in cells]
    return out


class Shape(NamedTuple):
    """A shape file's content."""

    name: str
    cells: list[Cell]
    """In the file's order."""


def shape_from_json(obj) -> Shape:
    """(name, cells) of a shape file object; FormatError when anything is wrong."""
    obj = _header(obj, SHAPE_FORMAT, SHAPE_KEYS, {"format", "version", "name", "cells"})
    name = _str(obj["name"], "name")
    if "description" in obj:
        _str(obj["description"], "description", 2000, lines=True)
    raw = _list(obj["cells"], "cells", 1, MAX_CELLS)
    cells = [_cell(c, f"cells[{n}]") for n, c in enumerate(raw)]
    seen: dict[Cell, int] = {}
    for n, c in enumerate(cells):
        if c in seen:
            raise FormatError(
                f"cells[{n}]", f"cell {list(c)} is listed twice (also cells[{seen[c]}])"
            )
        seen[c] = n
    return Shape(name=name, cells=cells)


def shape_description(obj) -> str:
    """The optional description of a (valid) shape file object."""
    return obj.get("description", "") if isinstance(obj, dict) else ""


# ---------------------------------------------------------------- recipes


def recipe_to_json(recipe: Recipe) -> dict[str, Any]:
    return {
        "format": RECIPE_FORMAT,
        "version": VERSION,
        "name": recipe.name,
        "pitch_m": recipe.pitch_m,
        "type": recipe.type_name,
        "solver": recipe.solver,
        "solve_time_s": recipe.solve_time_s,
        "seeds": [
            {
                "order": s.order,
                "shape": s.shape,
                "cells": [list(c) for c in s.cells],
                "foot_face": list(s.foot_face),
                "config": s.config,
                "foot_rot": s.foot_rot,
                "support": s.support,
                "arrival": s.arrival,
            }
            for s in recipe.seeds
        ],
    }


def _seed(v, n: int) -> Seed:
    f = f"seeds[{n}]"
    _obj(v, f, SEED_KEYS, SEED_KEYS, n)
    order = _int(v["order"], f"{f}.order", 0, MAX_CELLS, n)
    if order != n:
        raise FormatError(f"{f}.order", f"must be {n} (seeds are listed in build order)", n)
    shape = v["shape"]
    if shape not in SHAPES:
        raise FormatError(
            f"{f}.shape", f"must be one of {', '.join(SHAPES)}, got {_short(shape)}", n
        )
    c0, c1, c2, c3 = (
        _cell(c, f"{f}.cells[{i}]", n)
        for i, c in enumerate(_list(v["cells"], f"{f}.cells", 4, 4, n))
    )
    face = _list(v["foot_face"], f"{f}.foot_face", 3, 3, n)
    fx, fy, fz = (_int(x, f"{f}.foot_face[{i}]", -1, 1, n) for i, x in enumerate(face))
    face_t = (fx, fy, fz)
    if sum(abs(x) for x in face_t) != 1:
        raise FormatError(f"{f}.foot_face", "must be a unit axis vector such as [0, 0, -1]", n)
    return Seed(
        order=order,
        shape=shape,
        cells=(c0, c1, c2, c3),
        foot_face=face_t,
        config=_int(v["config"], f"{f}.config", 0, N_CONFIGS - 1, n),
        foot_rot=_int(v["foot_rot"], f"{f}.foot_rot", 0, N_ROTATIONS - 1, n),
        support=_int(v["support"], f"{f}.support", -1, n - 1, n),
        arrival=_int(v["arrival"], f"{f}.arrival", 0, N_CONFIGS - 1, n),
    )


def recipe_from_json(obj, shape_cells: Sequence | None = None) -> Recipe:
    """The Recipe of a recipe file object, checked to be buildable; FormatError otherwise.

    ``shape_cells``, when given, must be exactly the cells the recipe covers.
    """
    obj = _header(
        obj, RECIPE_FORMAT, RECIPE_KEYS, {"format", "version", "name", "pitch_m", "type", "seeds"}
    )
    name = _str(obj["name"], "name")
    pitch = obj["pitch_m"]
    if not isinstance(pitch, (int, float)) or isinstance(pitch, bool) or not math.isfinite(pitch):
        raise FormatError("pitch_m", f"must be a number, got {_kind(pitch)}")
    if abs(pitch - PITCH_M) > 1e-9:
        raise FormatError("pitch_m", f"must be {PITCH_M} (the Roombots grid), got {_short(pitch)}")
    type_name = obj["type"]
    if type_name not in TYPE_NAMES:
        raise FormatError(
            "type", f"must be one of {', '.join(TYPE_NAMES)}, got {_short(type_name)}"
        )
    solve_time = obj.get("solve_time_s", 0.0)
    if (
        not isinstance(solve_time, (int, float))
        or isinstance(solve_time, bool)
        or not math.isfinite(solve_time)
        or not 0 <= solve_time <= 1e6
    ):
        raise FormatError("solve_time_s", "must be a number of seconds >= 0")
    solver = _str(obj["solver"], "solver", 100) if "solver" in obj else "cp-sat"
    raw = _list(obj["seeds"], "seeds", 1, MAX_CELLS // 4)
    seeds = tuple(_seed(v, n) for n, v in enumerate(raw))
    problems = verify_seeds(type_name, seeds, shape_cells)
    if problems:
        p = problems[0]
        raise FormatError(p.field, p.message, p.seed)
    return Recipe(
        name=name,
        type_name=type_name,
        pitch_m=float(pitch),
        seeds=seeds,
        solve_time_s=float(solve_time),
        solver=solver,
    )


# ---------------------------------------------------------------- files


def _reject_constant(name: str):
    raise ValueError(f"{name} is not allowed")


def load_json_file(path) -> object:
    """Parse a JSON file, refusing big files, NaN/Infinity and absurd nesting (FormatError)."""
    try:
        size = os.path.getsize(path)
    except OSError as exc:
        raise FormatError("", f"cannot read {path}: {exc.strerror or exc}") from None
    if size > MAX_FILE_BYTES:
        raise FormatError("", f"file is {size} bytes, more than the {MAX_FILE_BYTES} allowed")
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except (OSError, UnicodeDecodeError) as exc:
        raise FormatError("", f"cannot read {path}: {exc}") from None
    return loads(text)


def loads(text: str) -> object:
    """json.loads with the same refusals as load_json_file."""
    if len(text) > MAX_FILE_BYTES:
        raise FormatError("", f"text is longer than the {MAX_FILE_BYTES} characters allowed")
    try:
        return json.loads(text, parse_constant=_reject_constant)
    except json.JSONDecodeError as exc:
        raise FormatError(
            "", f"not valid JSON: {exc.msg} at line {exc.lineno} column {exc.colno}"
        ) from None
    except (ValueError, RecursionError) as exc:
        raise FormatError("", f"not acceptable JSON: {exc}") from None


def load_shape_file(path) -> Shape:
    return shape_from_json(load_json_file(path))


def load_recipe_file(path, shape_cells: Sequence | None = None) -> Recipe:
    return recipe_from_json(load_json_file(path), shape_cells)


def dump_json(obj: dict[str, Any]) -> str:
    """Compact but readable file text: one cell or seed per line."""
    if obj.get("format") == SHAPE_FORMAT:
        head = {k: v for k, v in obj.items() if k != "cells"}
        body = ",\n".join("    " + json.dumps(c) for c in obj["cells"])
        return json.dumps(head, indent=2)[:-2] + ',\n  "cells": [\n' + body + "\n  ]\n}\n"
    head = {k: v for k, v in obj.items() if k != "seeds"}
    body = ",\n".join("    " + json.dumps(s) for s in obj["seeds"])
    return json.dumps(head, indent=2)[:-2] + ',\n  "seeds": [\n' + body + "\n  ]\n}\n"


def save_json_file(path, obj: dict[str, Any]) -> None:
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(dump_json(obj))
