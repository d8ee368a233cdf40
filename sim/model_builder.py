"""MuJoCo models (``mujoco.MjSpec``) of any structure of Roombots modules.

A structure is a set of modules, each placed on the lattice at its home pose (all joints at 0),
and rigid bolts between parts of different modules. Every module has four rigid parts
(hemispheres, chain order A_outer, A_inner, B_inner, B_outer) and three continuous hinge joints
(docs/conventions.md, planner.geometry.metamodule); a joint is either actuated by a position servo or, for
structures that use only some joints (Quad6), rigid (no MuJoCo joint at all).

Physics choices (docs/locomotion.md, "Models"): 0.35 kg per hemisphere; collision geometry one
ball of radius ``collision_radius`` cells per cube, on the cube's outer half (a ball centred on
the cube centre is invariant under the cube's own outer joint, whose axis passes through that
centre, so which half carries it does not matter); position servos limited to the hardware torque;
back-EMF passive damping (stall torque / twice the rated speed) and armature; the servo speed limit
is applied to the targets (sim.locomotion.cpg.rate_limit). Module–module contact is read from one contact
sensor (robot subtree against itself); parent–child parts never collide (MuJoCo's filter).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import mujoco
import numpy as np

from planner.geometry.lattice import PITCH_M
from planner.geometry.metamodule import MODULE_MASS_KG, SPEED_RAD_S, TORQUE_NM, TYPES

MODULE_PARTS: tuple[str, ...] = ("A_outer", "A_inner", "B_inner", "B_outer")
"""The four parts of a module in chain order; joint k connects part k and part k+1."""

MODULE_PART_CUBE = (0, 0, 1, 1)
"""Cube (0 = A, 1 = B) of each module part."""

MODULE_JOINT_POINTS = TYPES["PER"].axis_points[:3]
"""(3, 3) a point on each module joint axis, module frame (cell units)."""

MODULE_JOINT_DIRS = TYPES["PER"].axis_dirs[:3]
"""(3, 3) unit axis of each module joint, module frame."""

MODULE_JOINT_TORQUE = TORQUE_NM[:3]
"""(3,) hardware torque of each module joint (N m)."""

MODULE_JOINT_SPEED = SPEED_RAD_S[:3]
"""(3,) rated speed of each module joint (rad/s)."""


@dataclass(frozen=True)
class PhysicsParams:
    """Numbers of the physics model (SI units unless said)."""

    timestep: float = 0.02 / 3
    """Physics step (s): 3 per 0.02 s control period. Gait speeds at this step agree with
    0.004 s and 0.002 s as closely as those two agree with each other (docs/locomotion.md);
    0.0025 or less is needed only for stiff docking welds (docs/mujoco_assembly.md, "Tuning")."""
    part_mass: float = MODULE_MASS_KG / 4
    """Mass of one hemisphere (kg)."""
    collision_radius: float = 0.48
    """Collision ball radius of each cube (cells); under 0.5 so lattice neighbours don't touch."""
    friction: float = 1.0
    """Sliding friction coefficient with the floor (and between parts)."""
    kp: float = 60.0
    """Position servo stiffness (N m / rad)."""
    kv: float = 0.2
    """Position servo velocity gain (N m s / rad)."""
    armature: float = 0.02
    """Rotor inertia reflected to each joint (kg m^2)."""
    noload_factor: float = 2.0
    """No-load speed / rated speed; passive damping = stall torque / no-load speed (back-EMF)."""
    iterations: int = 20
    """Constraint solver iterations."""


@dataclass(frozen=True)
class ModulePlacement:
    """One module of a structure at its home pose, or turned from it by ``angles``."""

    name: str
    """Prefix of its bodies, joints and actuators (``<name>.<part>``)."""
    rot: np.ndarray
    """(3, 3) rotation of the module frame into the world (integer matrix); with ``angles``,
    the frame of part 0 (A_outer)."""
    pos: np.ndarray
    """(3,) centre of cube A in the world (cells)."""
    actuated: tuple[bool, bool, bool] = (True, True, True)
    """Which of the module's three joints exist (actuated); the others are rigid."""
    angles: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Joint angles (rad) the module is built at, in the hinges' sense (part k + 1 turned about
    joint k relative to part k): the model's joint positions count from this configuration
    (q = 0 there), so a structure can start exactly in a metamodule's lattice configuration."""


@dataclass(frozen=True)
class Bolt:
    """A rigid connection between part ``part_a`` of module ``a`` and ``part_b`` of module ``b``."""

    a: int
    part_a: int
    b: int
    part_b: int


@dataclass(frozen=True)
class Structure:
    """Modules and bolts; the MuJoCo tree is grown from ``root`` (module index, part index)."""

    name: str
    modules: tuple[ModulePlacement, ...]
    bolts: tuple[Bolt, ...] = ()
    root: tuple[int, int] = (0, 0)
    lift: float = 0.0
    """Extra height (cells) added to every module when the structure is placed."""

    def joint_names(self) -> list[str]:
        """Names of the actuated joints, in the order of the model's actuators."""
        return [joint_name(m.name, k) for m in self.modules for k in range(3) if m.actuated[k]]


def part_name(prefix: str, part: int) -> str:
    return f"{prefix}.{MODULE_PARTS[part]}"


def joint_name(prefix: str, k: int) -> str:
    return f"{prefix}.j{k + 1}"


def _quat(rot: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(rot, dtype=np.float64).ravel())
    return q


def _axis_rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    x, y, z = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)


def part_world_pose(m: ModulePlacement, part: int) -> tuple[np.ndarray, np.ndarray]:
    """Rotation (3, 3) and cube centre (3,) in cells of one part of a module, at its home pose
    turned by ``m.angles`` (each joint about its axis through its point, module frame)."""
    rot = np.asarray(m.rot, dtype=np.float64)
    turn, shift = np.eye(3), np.zeros(3)  # part k's pose relative to the home pose
    for k in range(part):  # joint k lies between parts k and k + 1, fixed in part k's frame
        r = _axis_rotation(MODULE_JOINT_DIRS[k], float(m.angles[k]))
        shift = shift + turn @ (MODULE_JOINT_POINTS[k] - r @ MODULE_JOINT_POINTS[k])
        turn = turn @ r
    local = turn @ np.array([MODULE_PART_CUBE[part], 0.0, 0.0]) + shift
    return rot @ turn, np.asarray(m.pos, dtype=np.float64) + rot @ local


def _set_inertial(body: mujoco.MjsBody, mass: float, radius_m: float) -> None:
    body.explicitinertial = True
    body.mass = mass
    body.ipos = [0.0, 0.0, 0.0]
    body.inertia = [0.4 * mass * radius_m**2] * 3


def add_module_tree(
    parent: mujoco.MjsBody,
    parent_pose: tuple[np.ndarray, np.ndarray],
    module: ModulePlacement,
    entry_part: int,
    params: PhysicsParams,
    spec: mujoco.MjSpec,
) -> dict[int, tuple[mujoco.MjsBody, tuple[np.ndarray, np.ndarray]]]:
    """Add one module's four part bodies below ``parent``, entered (rigidly) at ``entry_part``.

    ``parent_pose`` is the parent body's home pose (rotation, position in cells). Walking from the
    entry part toward either end, each further part gets the hinge of the joint it crosses (axis
    reversed when walking toward A, so that joint angles keep the module's sign convention) and a
    position servo named after the joint, unless that joint is rigid. Returns part -> (body, pose).
    """
    out: dict[int, tuple[mujoco.MjsBody, tuple[np.ndarray, np.ndarray]]] = {}
    radius_m = params.collision_radius * PITCH_M

    def make(part: int, par: mujoco.MjsBody, par_pose, joint: int | None, sign: float):
        rot, centre = part_world_pose(module, part)
        prot, ppos = par_pose
        body = par.add_body(
            name=part_name(module.name, part),
            pos=(prot.T @ (centre - ppos)) * PITCH_M,
            quat=_quat(prot.T @ rot),
        )
        _set_inertial(body, params.part_mass, radius_m)
        if part in (0, 3):
            body.add_geom(
                name=f"{part_name(module.name, part)}.ball",
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[radius_m, 0, 0],
                friction=[params.friction, 0.005, 0.0001],
                rgba=[0.2, 0.45, 0.85, 1] if part == 0 else [0.9, 0.55, 0.15, 1],
            )
        if joint is not None and module.actuated[joint]:
            jname = joint_name(module.name, joint)
            local_point = MODULE_JOINT_POINTS[joint] - np.array([MODULE_PART_CUBE[part], 0, 0])
            torque = float(MODULE_JOINT_TORQUE[joint])
            body.add_joint(
                name=jname,
                type=mujoco.mjtJoint.mjJNT_HINGE,
                pos=local_point * PITCH_M,
                axis=sign * MODULE_JOINT_DIRS[joint],
                armature=params.armature,
                damping=torque / (params.noload_factor * float(MODULE_JOINT_SPEED[joint])),
            )
            act = spec.add_actuator(name=jname, target=jname)
            act.trntype = mujoco.mjtTrn.mjTRN_JOINT
            act.set_to_position(kp=params.kp, kv=params.kv)
            act.forcelimited = True
            act.forcerange = [-torque, torque]
        out[part] = (body, (rot, centre))
        return body, (rot, centre)

    entry_body, entry_pose = make(entry_part, parent, parent_pose, None, 1.0)
    body, pose = entry_body, entry_pose
    for part in range(entry_part + 1, 4):  # toward B: child is part, joint part-1, same sign
        body, pose = make(part, body, pose, part - 1, 1.0)
    body, pose = entry_body, entry_pose
    for part in range(entry_part - 1, -1, -1):  # toward A: joint `part`, reversed axis
        body, pose = make(part, body, pose, part, -1.0)
    return out


@dataclass
class BuiltStructure:
    """What ``add_structure`` made: the root body and every part's body name."""

    root_body: str
    part_bodies: dict[tuple[int, int], str] = field(default_factory=dict)


def add_structure(
    spec: mujoco.MjSpec,
    structure: Structure,
    params: PhysicsParams,
    parent: mujoco.MjsBody | None = None,
    offset: np.ndarray | None = None,
    free: bool = True,
) -> BuiltStructure:
    """Add a structure's bodies, joints and servos to ``spec`` (below ``parent``, default world).

    ``offset`` (3,) cells moves the whole structure; with ``free`` its root part gets a free joint.
    Modules are added breadth-first along the bolts from ``structure.root``.
    """
    below = spec.worldbody if parent is None else parent
    offset = np.zeros(3) if offset is None else np.asarray(offset, dtype=np.float64)
    shift = offset + np.array([0.0, 0.0, structure.lift])
    mods = [
        ModulePlacement(
            m.name,
            np.asarray(m.rot),
            np.asarray(m.pos) + shift,
            m.actuated,
            (m.angles[0], m.angles[1], m.angles[2]),
        )
        for m in structure.modules
    ]
    world_pose = (np.eye(3), np.zeros(3))
    root_m, root_p = structure.root
    built: dict[int, dict] = {}
    holder = below.add_body(name=f"{structure.name}.root", pos=[0, 0, 0])
    if free:
        holder.add_freejoint(name=f"{structure.name}.free")
    _set_inertial(holder, 1e-3, 0.01)
    built[root_m] = add_module_tree(holder, world_pose, mods[root_m], root_p, params, spec)
    queue = deque([root_m])
    adj: dict[int, list[tuple[int, int, int]]] = {}
    for b in structure.bolts:
        adj.setdefault(b.a, []).append((b.part_a, b.b, b.part_b))
        adj.setdefault(b.b, []).append((b.part_b, b.a, b.part_a))
    while queue:
        m = queue.popleft()
        for my_part, other, other_part in adj.get(m, []):
            if other in built:
                continue
            body, pose = built[m][my_part]
            built[other] = add_module_tree(body, pose, mods[other], other_part, params, spec)
            queue.append(other)
    if len(built) != len(mods):
        missing = [mods[i].name for i in range(len(mods)) if i not in built]
        raise ValueError(f"structure {structure.name!r}: modules not bolted to the rest: {missing}")
    out = BuiltStructure(root_body=holder.name)
    for mi, parts in built.items():
        for p in parts:
            out.part_bodies[(mi, p)] = part_name(mods[mi].name, p)
    return out


def new_spec(params: PhysicsParams, floor: bool = True) -> mujoco.MjSpec:
    """An empty world with the solver options of ``params`` and (by default) a floor at z = 0."""
    spec = mujoco.MjSpec()
    spec.option.timestep = params.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.iterations = params.iterations
    spec.option.ls_iterations = 10
    if floor:
        spec.worldbody.add_geom(
            name="floor",
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[0, 0, 0.05],
            friction=[params.friction, 0.005, 0.0001],
            rgba=[0.8, 0.8, 0.8, 1],
        )
        spec.worldbody.add_light(pos=[0, 0, 3], dir=[0, 0, -1])
    return spec


def add_metamodule(
    spec: mujoco.MjSpec,
    prefix: str,
    type_name: str,
    params: PhysicsParams,
    rot: np.ndarray | None = None,
    pos: np.ndarray | None = None,
    parent: mujoco.MjsBody | None = None,
    free: bool = True,
) -> BuiltStructure:
    """Add one physical metamodule (two modules M1, M2 bolted as ``type_name``) to ``spec``.

    Names: ``<prefix>.M1.A_outer`` ... ``<prefix>.M2.B_outer``, joints/servos ``<prefix>.M1.j1``
    ... ``<prefix>.M2.j3`` (metamodule joints 1..6). ``rot``/``pos`` place the home frame (cells).
    """
    return add_structure(
        spec, metamodule_structure(prefix, type_name, rot, pos), params, parent=parent, free=free
    )


def metamodule_structure(
    prefix: str, type_name: str, rot: np.ndarray | None = None, pos: np.ndarray | None = None
) -> Structure:
    """The Structure of one metamodule of ``type_name`` with its home frame at ``rot``, ``pos``."""
    mt = TYPES[type_name]
    rot = np.eye(3) if rot is None else np.asarray(rot, dtype=np.float64)
    pos = np.zeros(3) if pos is None else np.asarray(pos, dtype=np.float64)
    m1 = ModulePlacement(f"{prefix}.M1", rot, pos)
    m2 = ModulePlacement(f"{prefix}.M2", rot @ mt.m2_rotation, pos + rot @ np.array([2.0, 0, 0]))
    return Structure(prefix, (m1, m2), (Bolt(0, 3, 1, 0),))


def add_sensors(spec: mujoco.MjSpec, built: BuiltStructure, prefix: str = "") -> None:
    """Clock, centre of mass of the robot, and its self-contact flag, in that order (5 values)."""
    s = spec.add_sensor(name=f"{prefix}clock", type=mujoco.mjtSensor.mjSENS_CLOCK)
    s = spec.add_sensor(
        name=f"{prefix}com",
        type=mujoco.mjtSensor.mjSENS_SUBTREECOM,
        objtype=mujoco.mjtObj.mjOBJ_BODY,
        objname=built.root_body,
    )
    s = spec.add_sensor(
        name=f"{prefix}self_contact",
        type=mujoco.mjtSensor.mjSENS_CONTACT,
        objtype=mujoco.mjtObj.mjOBJ_XBODY,
        objname=built.root_body,
        reftype=mujoco.mjtObj.mjOBJ_XBODY,
        refname=built.root_body,
    )
    s.intprm = [1 << int(mujoco.mjtConDataField.mjCONDATA_FOUND), 0, 1]
