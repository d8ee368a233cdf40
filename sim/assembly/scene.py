"""The MuJoCo scene of a physical assembly: N metamodules, docking welds, connector floor, obstacles.

Every metamodule is the model builder's 8 rigid parts and 6 servoed joints under a free joint
(sim.model_builder.add_metamodule). Docking (DESIGN §7, issue 6): each metamodule has one weld
per end (foot M1.A_outer, head M2.B_outer) to the world body, declared inactive; the world
switches it with ``data.eq_active`` and writes the connector's pose into ``model.eq_data`` when
the end latches. One weld per end is enough because everything an end can latch on (a floor
plate, a socket of a placed metamodule, itself held by its own weld) does not move.

Collision geometry is the builder's ball per cube, on the cube's outer part. Parts of one
metamodule never collide with each other (lattice transitions are free of self-collision by
construction, planner.geometry.clouds), so only metamodule-metamodule, metamodule-floor and
metamodule-obstacle contacts are computed.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import mujoco
import numpy as np

from planner.geometry.lattice import PITCH_M
from planner.geometry.metamodule import PART_NAMES, TYPE_NAMES
from sim.assembly.params import AssemblyPhysics
from sim.model_builder import add_metamodule, new_spec

BALL_PARTS = (0, 3, 4, 7)
"""Parts that carry a collision ball (the outer halves)."""
FLOOR_OWNER = -1
OBSTACLE_OWNER = -2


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
    """(ngeom,) metamodule of each geom, FLOOR_OWNER or OBSTACLE_OWNER (-3: visual only)."""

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
    with a square per cell (a box per cell of a large floor cost 25 % of the physics step:
    MuJoCo places every geom each step); ``obstacles`` (M, 3) cells filled by a fixed box each.
    Plates and the checker are visual only (contype 0).
    """
    if type_name not in TYPE_NAMES:
        raise ValueError(f"unknown metamodule type {type_name!r}; valid: {', '.join(TYPE_NAMES)}")
    if n < 1:
        raise ValueError(f"need at least one metamodule, got n={n}")
    physics = AssemblyPhysics() if physics is None else physics
    params = physics.model_params()
    spec = new_spec(params)
    plates = np.zeros((0, 2)) if plate_cells is None else np.asarray(plate_cells).reshape(-1, 2)
    for k, (i, j) in enumerate(plates):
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
    if floor_box is not None:
        _add_checker(spec, *floor_box)
    obst = np.zeros((0, 3)) if obstacles is None else np.asarray(obstacles).reshape(-1, 3)
    for k, c in enumerate(obst):
        spec.worldbody.add_geom(
            name=f"obstacle{k}",
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[0.48 * PITCH_M] * 3,
            pos=(np.asarray(c, dtype=np.float64) + 0.5) * PITCH_M,
            rgba=[0.45, 0.3, 0.25, 1],
        )
    for i in range(n):
        add_metamodule(spec, mm_name(i), type_name, params)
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
    model = spec.compile()
    part_body = np.array(
        [[model.body(f"{mm_name(i)}.{p}").id for p in PART_NAMES] for i in range(n)]
    )
    jids = np.array([[model.joint(j).id for j in joint_names(i)] for i in range(n)])
    free = np.array([model.joint(f"{mm_name(i)}.free").id for i in range(n)])
    owner = np.full(model.ngeom, -3, dtype=np.int64)
    body_mm = np.full(model.nbody, -1, dtype=np.int64)
    for i in range(n):
        body_mm[part_body[i]] = i
    for g in range(model.ngeom):
        name = model.geom(g).name
        if name == "floor":
            owner[g] = FLOOR_OWNER
        elif name.startswith("obstacle"):
            owner[g] = OBSTACLE_OWNER
        elif body_mm[model.geom_bodyid[g]] >= 0:
            owner[g] = body_mm[model.geom_bodyid[g]]
    return Scene(
        model,
        type_name,
        part_body,
        model.jnt_qposadr[free].copy(),
        model.jnt_qposadr[jids].copy(),
        model.jnt_dofadr[jids].copy(),
        np.array([[model.actuator(j).id for j in joint_names(i)] for i in range(n)]),
        np.array([[model.eq(f"{mm_name(i)}.{e}").id for e in ("foot", "head")] for i in range(n)]),
        owner,
    )


def _add_checker(spec: mujoco.MjSpec, i0: int, j0: int, i1: int, j1: int) -> None:
    """A visual plane over cells [i0, i1) x [j0, j1) whose checker squares are the cells."""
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


__all__ = ["BALL_PARTS", "Scene", "build_scene", "joint_names", "mm_name"]
