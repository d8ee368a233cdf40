"""Assembling a recipe: start layouts, the world around it, and one call that runs it."""

from __future__ import annotations

import functools
import json
import pathlib

import numpy as np

from planner.control.force import STRATEGIES
from planner.geometry.configurations import config_table
from planner.geometry.kinematics import FOOT
from planner.geometry.lattice import ROTATIONS
from planner.geometry.metamodule import FOOT_FACE
from planner.navigation.moves import MetamoduleState
from planner.navigation.occupancy import OccupancyGrid
from planner.recipes.build_order import approach_order
from planner.worlds.lattice import AssemblyResult, LatticeWorld, WorldConfig

START_DISTANCE = 18
"""Default start: this many cells in -x from the goal's near edge (~20 Manhattan to seeds)."""
START_SPACING = 3
"""Cells between neighbouring metamodules at the start."""
FLOOR_MARGIN = 8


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


def default_starts(recipe, n: int | None = None, condition: int = 0) -> list[MetamoduleState]:
    """Metamodules standing straight (the paper's Fig. 5) in rows left of the goal.

    ``condition`` shifts the rows by 2 cells per step (the paper's "shifted by a few steps").
    """
    n = len(recipe.seeds) if n is None else n
    cells = np.array(recipe.cells)
    lo, hi = cells.min(axis=0), cells.max(axis=0)
    cfg, rot = standing_pose(recipe.type_name)
    per_row = 8
    mid_y = (lo[1] + hi[1]) // 2
    out = []
    for k in range(n):
        row, col = divmod(k, per_row)
        width = min(n - row * per_row, per_row)
        x = int(lo[0]) - START_DISTANCE - 2 * condition - START_SPACING * row
        y = int(mid_y) + START_SPACING * col - START_SPACING * (width - 1) // 2 + condition
        out.append(MetamoduleState(recipe.type_name, cfg, FOOT, rot, (x, y, 0)))
    return out


def world_grid(recipe, starts: list[MetamoduleState], obstacles=None, floor=None) -> OccupancyGrid:
    """The world box around goal and starts, its connector floor and obstacle cells."""
    pts = [np.array(recipe.cells)] + [s.cells() for s in starts]
    if obstacles is not None and len(obstacles):
        pts.append(np.asarray(obstacles))
    grid = OccupancyGrid.around(np.concatenate(pts), margin=FLOOR_MARGIN, height=14)
    if floor is None:
        lo, hi = grid.lo, grid.lo + grid.shape
        grid.set_floor(int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1]))
    else:
        grid.set_floor(*floor)
    if obstacles is not None and len(obstacles):
        grid.add(np.asarray(obstacles), dockable=False)
    return grid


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
            or max(abs(v) for v in foot) > 10000
        ):
            raise ValueError(f"{where}.foot must be 3 integers [i, j, k] of size <= 10000")
        cfg, rot, end = m.get("config", cfg0), m.get("rot", rot0), m.get("fixed_end", FOOT)
        for key, val, top in (("config", cfg, 1295), ("rot", rot, 23), ("fixed_end", end, 1)):
            if not isinstance(val, int) or isinstance(val, bool) or not 0 <= val <= top:
                raise ValueError(f"{where}.{key} must be an integer 0..{top}, got {val!r}")
        out.append(MetamoduleState(type_name, cfg, end, rot, tuple(foot)))
    return out


def run_assembly(
    recipe,
    strategy: str = "reserve",
    seed: int = 0,
    starts: list[MetamoduleState] | None = None,
    condition: int = 0,
    config: WorldConfig | None = None,
    obstacles=None,
    check: bool = False,
    progress=None,
    on_transition=None,
    reorder: bool = True,
) -> AssemblyResult:
    """Assemble ``recipe`` in the lattice world; same inputs and seed give the same result.

    ``on_transition(record)`` is called with every TransitionRecord as it is computed.
    ``reorder``: build in approach_order(recipe) (seeds filled in that order)."""
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown strategy {strategy!r}; valid: {', '.join(STRATEGIES)}")
    if reorder:
        recipe = approach_order(recipe)
    starts = default_starts(recipe, condition=condition) if starts is None else starts
    if len(starts) < len(recipe.seeds):
        raise ValueError(
            f"{len(recipe.seeds)} seeds need at least as many metamodules, got {len(starts)}"
        )
    grid = world_grid(recipe, starts, obstacles)
    config = WorldConfig() if config is None else config
    world = LatticeWorld(recipe, starts, strategy, grid, np.random.default_rng(seed), config, check)
    return world.run(progress, on_transition)
