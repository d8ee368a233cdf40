"""A load case in the MuJoCo model: the bodies that rest or push on the piece, and the forces.

A resting body (a seated person) is a thin box with a free joint just above the tops of its
cells' collision balls, its weight cancelled by an upward applied force that falls to zero over
the ramp: it rests on the piece by contact wherever contact puts it. A pushed plate (a back on a
backrest) slides along one lattice axis (its own weight goes to the world through the slide) and
is pushed into the piece's balls by an applied force rising over the ramp. Cell forces are
applied at the centre of the cell's cube (its outer hemisphere, whose centre of mass it is).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco
import numpy as np

from planner.geometry.lattice import PITCH_M
from planner.navigation.moves import MetamoduleState
from sim.assembly.loads import G, LoadCase, ramp
from sim.model_builder import PhysicsParams

BALL_PART = (0, 3, 4, 7)
"""The part (PART_NAMES index) of each cube 0..3 of a metamodule that carries its ball."""

GAP_M = 0.002
"""Clearance between a load body and the piece when placed (m)."""

SLAB_M = 0.01
"""Half thickness of a load body (m)."""

INSET_CELLS = 0.1
"""A load body stops this far inside its cells' outline, clear of the neighbours' balls."""


def cell_bodies(states: list[MetamoduleState]) -> dict[tuple[int, int, int], int]:
    """Each cell of the piece -> index (8 per metamodule, PART_NAMES order) of its ball part."""
    out = {}
    for i, s in enumerate(states):
        for q, c in enumerate(s.cells().tolist()):
            out[(int(c[0]), int(c[1]), int(c[2]))] = 8 * i + BALL_PART[q]
    return out


@dataclass
class LoadBodies:
    """The load case's bodies and forces in one model; ``bind`` after compiling."""

    case: LoadCase
    by_cell: dict[tuple[int, int, int], int]
    resting: list[str] = field(default_factory=list)
    plates: list[str] = field(default_factory=list)
    force_body: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    force: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    resting_id: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    resting_weight: np.ndarray = field(default_factory=lambda: np.zeros(0))
    plate_id: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=int))
    plate_push: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))

    def bind(self, model: mujoco.MjModel, part_bodies: np.ndarray) -> None:
        """Resolve body ids in ``model``; ``part_bodies`` as ``pose_furniture`` returns them."""
        try:
            self.force_body = np.array(
                [part_bodies[self.by_cell[c.cell]] for c in self.case.forces], dtype=int
            )
        except KeyError as exc:
            raise ValueError(
                f"load {self.case.name}: cell {list(exc.args[0])} is not in the piece"
            ) from None
        self.force = np.array([c.force for c in self.case.forces], dtype=np.float64).reshape(-1, 3)
        self.resting_id = np.array([model.body(n).id for n in self.resting], dtype=int)
        self.resting_weight = np.array([G * b.mass_kg for b in self.case.bodies])
        self.plate_id = np.array([model.body(n).id for n in self.plates], dtype=int)
        self.plate_push = np.array(
            [G * p.mass_kg * np.asarray(p.direction, dtype=np.float64) for p in self.case.plates]
        ).reshape(-1, 3)

    def place(self, model: mujoco.MjModel, data: mujoco.MjData, part_bodies: np.ndarray) -> None:
        """Bring each load body to within ``GAP_M`` of the settled piece (a long seat sags
        several cm under its own weight, and a body dropped that far would hit it)."""
        radius = PhysicsParams().collision_radius * PITCH_M
        for name, b in zip(self.resting, self.case.bodies, strict=True):
            ids = [part_bodies[self.by_cell[c]] for c in b.cells]
            top = float(data.xpos[ids, 2].max()) + radius + GAP_M + SLAB_M
            adr = model.jnt_qposadr[model.body_jntadr[model.body(name).id]]
            data.qpos[adr + 2] = top
            data.qvel[model.jnt_dofadr[model.body_jntadr[model.body(name).id]] :][:6] = 0.0
        for name, p in zip(self.plates, self.case.plates, strict=True):
            d = np.asarray(p.direction, dtype=np.float64)
            ids = [part_bodies[self.by_cell[c]] for c in p.cells]
            front = float((data.xpos[ids] @ d).min()) - radius - GAP_M - SLAB_M
            bid = model.body(name).id
            jid = model.body_jntadr[bid]
            data.qpos[model.jnt_qposadr[jid]] = front - float(model.body_pos[bid] @ d)
            data.qvel[model.jnt_dofadr[jid]] = 0.0
        mujoco.mj_forward(model, data)


def add_load_bodies(
    spec: mujoco.MjSpec,
    case: LoadCase,
    by_cell: dict[tuple[int, int, int], int],
    params: PhysicsParams | None = None,
) -> LoadBodies:
    """Add ``case``'s resting bodies and pushed plates to ``spec``."""
    params = PhysicsParams() if params is None else params
    radius = params.collision_radius
    out = LoadBodies(case, by_cell)
    for k, b in enumerate(case.bodies):
        c = np.array(b.cells, dtype=np.float64)
        _check_cells(case.name, b.cells, by_cell)
        lo, hi = c[:, :2].min(axis=0) + INSET_CELLS, c[:, :2].max(axis=0) + 1.0 - INSET_CELLS
        z = (c[0, 2] + 0.5 + radius) * PITCH_M + GAP_M + SLAB_M
        name = f"load.rest{k}"
        body = spec.worldbody.add_body(name=name, pos=[*(0.5 * (lo + hi) * PITCH_M), z])
        body.add_freejoint(name=f"{name}.free")
        body.add_geom(
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[*(0.5 * (hi - lo) * PITCH_M), SLAB_M],
            mass=b.mass_kg,
            friction=[params.friction, 0.005, 0.0001],
            rgba=[0.9, 0.2, 0.2, 0.6],
        )
        out.resting.append(name)
    for k, p in enumerate(case.plates):
        _check_cells(case.name, p.cells, by_cell)
        d = np.asarray(p.direction, dtype=np.float64)
        axis = int(np.argmax(np.abs(d)))
        lat = 1 - axis
        c = np.array(p.cells, dtype=np.float64) + 0.5
        front = float((c @ d).min()) - radius  # the nearest ball surface, along d (cells)
        centre = np.zeros(3)
        centre[axis] = (front * PITCH_M - GAP_M - SLAB_M) * d[axis]
        half = np.zeros(3)
        half[axis] = SLAB_M
        for ax in (lat, 2):
            lo, hi = c[:, ax].min() - 0.5 + INSET_CELLS, c[:, ax].max() + 0.5 - INSET_CELLS
            centre[ax] = 0.5 * (lo + hi) * PITCH_M
            half[ax] = 0.5 * (hi - lo) * PITCH_M
        name = f"load.plate{k}"
        body = spec.worldbody.add_body(name=name, pos=centre.tolist())
        body.add_joint(name=f"{name}.slide", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=d.tolist())
        body.add_geom(
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=half.tolist(),
            mass=0.5,
            friction=[params.friction, 0.005, 0.0001],
            rgba=[0.9, 0.2, 0.2, 0.6],
        )
        out.plates.append(name)
    return out


def _check_cells(name: str, cells, by_cell) -> None:
    for c in cells:
        if tuple(c) not in by_cell:
            raise ValueError(f"load {name}: cell {list(c)} is not in the piece")


def apply_loads(loads: LoadBodies, data: mujoco.MjData, t: float) -> None:
    """The applied forces of the load at ``t`` s after it starts (the ramp)."""
    r = ramp(t)
    xf = data.xfrc_applied
    xf[:] = 0.0
    if len(loads.force_body):
        np.add.at(xf[:, :3], loads.force_body, r * loads.force)
    xf[loads.resting_id, 2] = (1.0 - r) * loads.resting_weight
    xf[loads.plate_id, :3] = r * loads.plate_push


__all__ = ["BALL_PART", "LoadBodies", "add_load_bodies", "apply_loads", "cell_bodies"]
