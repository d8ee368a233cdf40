"""The look of the connector floor: plate boxes near the furniture and a checker plane.

Visual only (contype 0): the floor the metamodules stand on is the model builder's plane, and
the connectors they latch on are welds (sim.assembly.hardware), not geoms.
"""

from __future__ import annotations

import mujoco
import numpy as np

from planner.geometry.lattice import PITCH_M
from planner.navigation.occupancy import OccupancyGrid

PLATE_MARGIN = 2
"""Connector cells this far around the furniture's footprint get a plate box."""


def floor_box(grid: OccupancyGrid) -> tuple[int, int, int, int] | None:
    """Bounding box (i0, j0, i1, j1) of the grid's connector floor."""
    cells = np.argwhere(grid.floor)
    if not len(cells):
        return None
    lo, hi = cells.min(axis=0) + grid.lo[:2], cells.max(axis=0) + grid.lo[:2] + 1
    return int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1])


def plate_cells(
    grid: OccupancyGrid, furniture: np.ndarray, margin: int = PLATE_MARGIN
) -> np.ndarray:
    """(K, 2) connector cells within ``margin`` of the footprint of the cells ``furniture``
    (M, 3): the recipe's, and in a reshape the old piece's; none when it is empty."""
    furniture = np.asarray(furniture, dtype=np.int64).reshape(-1, 3)
    if not len(furniture):
        return np.zeros((0, 2), dtype=np.int64)
    foot = furniture[:, :2]
    lo, hi = foot.min(axis=0) - margin, foot.max(axis=0) + margin
    cells = np.argwhere(grid.floor) + grid.lo[:2]
    keep = ((cells >= lo) & (cells <= hi)).all(axis=1)
    return cells[keep]


def add_plates(spec: mujoco.MjSpec, cells: np.ndarray) -> None:
    """A thin plate box on each floor cell (i, j) of ``cells`` (K, 2)."""
    for k, (i, j) in enumerate(cells):
        spec.worldbody.add_geom(
            name=f"plate{k}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.42 * PITCH_M, 0.42 * PITCH_M, 0.0005],
            pos=[(i + 0.5) * PITCH_M, (j + 0.5) * PITCH_M, 0.0005],
            contype=0,
            conaffinity=0,
            group=1,
            rgba=[0.55, 0.6, 0.68, 1],
        )


def add_checker(spec: mujoco.MjSpec, i0: int, j0: int, i1: int, j1: int) -> None:
    """A plane over cells [i0, i1) x [j0, j1) whose checker squares are the cells (one plane:
    a box per cell of a large floor cost 25 % of the physics step, MuJoCo places every geom
    each step)."""
    # whole texture tiles (2 x 2 squares) from a cell corner, so squares land on cells
    w, h = 2 * ((i1 - i0 + 1) // 2), 2 * ((j1 - j0 + 1) // 2)
    spec.add_texture(
        name="connectors",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        width=64,
        height=64,
        rgb1=[0.62, 0.66, 0.72],
        rgb2=[0.5, 0.54, 0.6],
    )
    mat = spec.add_material(name="connectors", texrepeat=[w / 2, h / 2], texuniform=False)
    mat.textures[int(mujoco.mjtTextureRole.mjTEXROLE_RGB)] = "connectors"
    spec.worldbody.add_geom(
        name="connector_floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[0.5 * w * PITCH_M, 0.5 * h * PITCH_M, 0.01],
        pos=[(i0 + 0.5 * w) * PITCH_M, (j0 + 0.5 * h) * PITCH_M, 0.0002],
        material="connectors",
        contype=0,
        conaffinity=0,
        group=1,
    )


__all__ = ["PLATE_MARGIN", "add_checker", "add_plates", "floor_box", "plate_cells"]
