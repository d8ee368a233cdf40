"""Where the metamodules start: the default layout (the paper's Fig. 5) and start files."""

from __future__ import annotations

import functools
import json
import pathlib
from typing import TYPE_CHECKING

import numpy as np

from planner.geometry.configurations import config_table
from planner.geometry.kinematics import FOOT
from planner.geometry.lattice import ROTATIONS
from planner.geometry.metamodule import FOOT_FACE
from planner.navigation.moves import MetamoduleState
from planner.recipes.errors import MAX_COORD

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe

START_DISTANCE = 18
"""Default start: this many cells in -x from the goal's near edge (~20 Manhattan to seeds)."""
START_SPACING = 3
"""Cells between neighbouring metamodules at the start."""
PER_ROW = 8
"""Metamodules in one row of the default start."""


@functools.cache
def standing_pose(type_name: str, shape: str = "I") -> tuple[int, int]:
    """(config, rotation) of a metamodule standing straight up on a floor plate, foot fixed."""
    table = config_table(type_name)
    up = np.array([[0, 0, 0], [0, 0, 1], [0, 0, 2], [0, 0, 3]])
    for rot in range(24):
        if not (ROTATIONS[rot] @ FOOT_FACE == (0, 0, -1)).all():
            continue
        cells = table.cells[FOOT] @ ROTATIONS[rot].T
        hit = np.flatnonzero((cells == up).all(axis=(1, 2)))
        if len(hit):
            return int(hit[0]), rot
    raise AssertionError(f"{type_name} cannot stand straight up")


def default_starts(
    recipe: Recipe, n: int | None = None, condition: int = 0
) -> list[MetamoduleState]:
    """Metamodules standing straight (the paper's Fig. 5) in rows left of the goal.

    ``condition`` shifts the rows by 2 cells per step (the paper's "shifted by a few steps").
    """
    n = len(recipe.seeds) if n is None else n
    return rows_beside(np.array(recipe.cells), recipe.type_name, n, condition)


def rows_beside(
    cells: np.ndarray, type_name: str, n: int, condition: int = 0
) -> list[MetamoduleState]:
    """``n`` metamodules standing in default_starts' rows beside the cells ``cells`` (M, 3):
    START_DISTANCE cells in -x from their near edge (also a reshape's storage strip)."""
    lo, hi = cells.min(axis=0), cells.max(axis=0)
    cfg, rot = standing_pose(type_name)
    mid_y = (lo[1] + hi[1]) // 2
    out = []
    for k in range(n):
        row, col = divmod(k, PER_ROW)
        width = min(n - row * PER_ROW, PER_ROW)
        x = int(lo[0]) - START_DISTANCE - 2 * condition - START_SPACING * row
        y = int(mid_y) + START_SPACING * col - START_SPACING * (width - 1) // 2 + condition
        out.append(MetamoduleState(type_name, cfg, FOOT, rot, (x, y, 0)))
    return out


def load_starts(path: str | pathlib.Path, type_name: str) -> list[MetamoduleState]:
    """Read a start file: {"format": "roombots-start", "version": 1, "metamodules":
    [{"foot": [i, j, 0]} or {"foot": [...], "config": c, "rot": r, "fixed_end": e}, ...]}."""
    try:
        obj = json.loads(pathlib.Path(path).read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"start file {path}: {exc}") from exc
    if not isinstance(obj, dict) or obj.get("format") != "roombots-start":
        raise ValueError('start file: "format" must be "roombots-start"')
    if obj.get("version") != 1:
        raise ValueError('start file: "version" must be 1')
    mms = obj.get("metamodules")
    if not isinstance(mms, list) or not mms or len(mms) > 1000:
        raise ValueError('start file: "metamodules" must be a list of 1 to 1000 entries')
    cfg0, rot0 = standing_pose(type_name)
    out = []
    for n, m in enumerate(mms):
        where = f"start file: metamodules[{n}]"
        if not isinstance(m, dict):
            raise ValueError(f"{where} must be an object")
        foot = m.get("foot")
        if (
            not isinstance(foot, list)
            or len(foot) != 3
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in foot)
            or max(abs(v) for v in foot) > MAX_COORD
        ):
            raise ValueError(f"{where}.foot must be 3 integers [i, j, k] of size <= {MAX_COORD}")
        cfg, rot, end = m.get("config", cfg0), m.get("rot", rot0), m.get("fixed_end", FOOT)
        for key, val, top in (("config", cfg, 1295), ("rot", rot, 23), ("fixed_end", end, 1)):
            if not isinstance(val, int) or isinstance(val, bool) or not 0 <= val <= top:
                raise ValueError(f"{where}.{key} must be an integer 0..{top}, got {val!r}")
        out.append(MetamoduleState(type_name, cfg, end, rot, tuple(foot)))
    return out


__all__ = [
    "PER_ROW",
    "START_DISTANCE",
    "START_SPACING",
    "default_starts",
    "load_starts",
    "rows_beside",
    "standing_pose",
]
