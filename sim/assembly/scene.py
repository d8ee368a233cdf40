"""The MuJoCo scene of a physical assembly: N metamodules, docking welds, connector floor, obstacles.

Every metamodule is the model builder's 8 rigid parts and 6 servoed joints under a free joint
(sim.model_builder.add_metamodule). Docking (docs/mujoco_assembly.md): each metamodule has one weld
per end (foot M1.A_outer, head M2.B_outer) to the world body, declared inactive; the world
switches it with ``data.eq_active`` and writes the connector's pose into ``model.eq_data`` when
the end latches. One weld per end is enough because everything an end can latch on (a floor
plate, a socket of a placed metamodule, itself held by its own weld) does not move.

Collision geometry is the builder's ball per cube, on the cube's outer part. Parts of one
metamodule never collide with each other (lattice transitions are free of self-collision by
construction, planner.geometry.clouds), so only metamodule-metamodule, metamodule-floor and
metamodule-obstacle contacts are computed.

With ``AssemblyPhysics.sleep`` the scene enables MuJoCo's sleeping islands and lets every
metamodule's tree sleep (a tree with servos may not by default); the world keeps a mover awake
(sim.assembly.hardware).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import mujoco
import numpy as np

from planner.geometry.lattice import PITCH_M
from planner.geometry.metamodule import PART_NAMES, TYPE_NAMES
from sim.assembly.floor import add_checker, add_plates
from sim.assembly.params import AssemblyPhysics
from sim.model_builder import PhysicsParams, add_metamodule, new_spec

BALL_PARTS = (0, 3, 4, 7)
"""Parts that carry a collision ball (the outer halves)."""
FLOOR_OWNER = -1
OBSTACLE_OWNER = -2
VISUAL_OWNER = -3
"""Owner of a geom that collides with nothing (plates, the checker)."""


def mm_name(i: int) -> str:
    return f"mm{i}"


def joint_names(i: int) -> list[str]:
    """Names of metamodule ``i``'s joints 1..6 (and of their servos)."""
    return [f"{mm_name(i)}.M{1 + k // 3}.j{k % 3 + 1}" for k in range(6)]


@dataclass
class Scene:
    """A compiled assembly model and the indices the world needs."""

    model: mujoco.MjModel
    type_name: str
    part_body: np.ndarray
    """(N, 8) body id of each part, chain order (planner.geometry.metamodule.PART_NAMES)."""
    free_qadr: np.ndarray
    """(N,) qpos address of each metamodule's free joint (pose of part 0)."""
    joint_qadr: np.ndarray
    """(N, 6) qpos address of joints 1..6."""
    joint_dofadr: np.ndarray
    """(N, 6) dof address of joints 1..6."""
    act: np.ndarray
    """(N, 6) actuator id of each joint's servo."""
    weld: np.ndarray
    """(N, 2) equality id of the foot and head welds."""
    geom_owner: np.ndarray
    """(ngeom,) metamodule of each geom, FLOOR_OWNER, OBSTACLE_OWNER or VISUAL_OWNER."""
    tree: np.ndarray
    """(N,) kinematic tree of each metamodule (its sleep unit)."""
    free_dofadr: np.ndarray
    """(N,) dof address of each metamodule's free joint (a write there wakes its tree)."""

    @property
    def n(self) -> int:
        return len(self.part_body)

    def part_names(self) -> list[str]:
        """``mm<i>.<part>`` for every part, metamodule-major, as in the frames."""
        return [f"{mm_name(i)}.{p}" for i in range(self.n) for p in PART_NAMES]


def build_scene(
    type_name: str,
    n: int,
    physics: AssemblyPhysics | None = None,
    plate_cells: np.ndarray | None = None,
    obstacles: np.ndarray | None = None,
    floor_box: tuple[int, int, int, int] | None = None,
) -> Scene:
    """Compile the scene of ``n`` metamodules of ``type_name`` (posed later by the world).

    ``plate_cells`` (K, 2) floor cells (i, j) that get a visible connector plate box;
    ``floor_box`` (i0, j0, i1, j1) the connector floor, drawn as one checker-textured plane
    (sim.assembly.floor); ``obstacles`` (M, 3) cells filled by a fixed box each.
    """
    if type_name not in TYPE_NAMES:
        raise ValueError(f"unknown metamodule type {type_name!r}; valid: {', '.join(TYPE_NAMES)}")
    if n < 1:
        raise ValueError(f"need at least one metamodule, got n={n}")
    physics = AssemblyPhysics() if physics is None else physics
    params = physics.model_params()
    spec = new_spec(params)
    if physics.sleep:
        spec.option.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)
        spec.option.sleep_tolerance = physics.sleep_tolerance
    if plate_cells is not None:
        add_plates(spec, np.asarray(plate_cells).reshape(-1, 2))
    if floor_box is not None:
        add_checker(spec, *floor_box)
    if obstacles is not None:
        _add_obstacles(spec, np.asarray(obstacles).reshape(-1, 3))
    for i in range(n):
        _add_metamodule(spec, i, type_name, physics, params)
    return _indexed(spec.compile(), type_name, n)


def _add_obstacles(spec: mujoco.MjSpec, cells: np.ndarray) -> None:
    """A fixed box filling each cell of ``cells`` (M, 3)."""
    for k, c in enumerate(cells):
        spec.worldbody.add_geom(
            name=f"obstacle{k}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.48 * PITCH_M] * 3,
            pos=(np.asarray(c, dtype=np.float64) + 0.5) * PITCH_M,
            rgba=[0.45, 0.3, 0.25, 1],
        )


def _add_metamodule(
    spec: mujoco.MjSpec, i: int, type_name: str, physics: AssemblyPhysics, params: PhysicsParams
) -> None:
    """Metamodule ``i``, its two inactive end welds, and no collisions among its own balls."""
    built = add_metamodule(spec, mm_name(i), type_name, params)
    if physics.sleep:
        root = spec.body(built.root_body)
        assert root is not None
        root.sleep = mujoco.mjtSleepPolicy.mjSLEEP_ALLOWED
    for end, part in (("foot", 0), ("head", 7)):
        eq = spec.add_equality(
            name=f"{mm_name(i)}.{end}",
            type=mujoco.mjtEq.mjEQ_WELD,
            name1=f"{mm_name(i)}.{PART_NAMES[part]}",
            objtype=mujoco.mjtObj.mjOBJ_BODY,
        )
        eq.active = False
        eq.solref = list(physics.weld_solref)
        eq.solimp = list(physics.weld_solimp)
    for a, b in itertools.combinations(BALL_PARTS, 2):
        spec.add_exclude(
            bodyname1=f"{mm_name(i)}.{PART_NAMES[a]}",
            bodyname2=f"{mm_name(i)}.{PART_NAMES[b]}",
        )


def _indexed(model: mujoco.MjModel, type_name: str, n: int) -> Scene:
    """The Scene of a compiled model: the ids and addresses the world needs."""
    part_body = np.array(
        [[model.body(f"{mm_name(i)}.{p}").id for p in PART_NAMES] for i in range(n)]
    )
    jids = np.array([[model.joint(j).id for j in joint_names(i)] for i in range(n)])
    free = np.array([model.joint(f"{mm_name(i)}.free").id for i in range(n)])
    free_dof = model.jnt_dofadr[free].copy()
    return Scene(
        model,
        type_name,
        part_body,
        model.jnt_qposadr[free].copy(),
        model.jnt_qposadr[jids].copy(),
        model.jnt_dofadr[jids].copy(),
        np.array([[model.actuator(j).id for j in joint_names(i)] for i in range(n)]),
        np.array([[model.eq(f"{mm_name(i)}.{e}").id for e in ("foot", "head")] for i in range(n)]),
        _geom_owners(model, part_body),
        model.dof_treeid[free_dof].copy(),
        free_dof,
    )


def _geom_owners(model: mujoco.MjModel, part_body: np.ndarray) -> np.ndarray:
    """(ngeom,) the metamodule of each geom, FLOOR_OWNER, OBSTACLE_OWNER or VISUAL_OWNER."""
    owner = np.full(model.ngeom, VISUAL_OWNER, dtype=np.int64)
    body_mm = np.full(model.nbody, -1, dtype=np.int64)
    for i in range(len(part_body)):
        body_mm[part_body[i]] = i
    for g in range(model.ngeom):
        name = model.geom(g).name
        if name == "floor":
            owner[g] = FLOOR_OWNER
        elif name.startswith("obstacle"):
            owner[g] = OBSTACLE_OWNER
        elif body_mm[model.geom_bodyid[g]] >= 0:
            owner[g] = body_mm[model.geom_bodyid[g]]
    return owner


__all__ = [
    "BALL_PARTS",
    "FLOOR_OWNER",
    "OBSTACLE_OWNER",
    "VISUAL_OWNER",
    "Scene",
    "build_scene",
    "joint_names",
    "mm_name",
]
