"""The robots gaits are optimised for: one module, the four metamodules, Quad6, structure files.

A Robot is a Structure (sim.model_builder) plus its CPG topology: one oscillator per actuated
joint, coupled along the morphology (consecutive actuated joints of a module, and across each bolt
the actuated joints nearest to the bolted parts). Quad6's layout is documented in
docs/locomotion.md.
"""

from __future__ import annotations

import json
import pathlib
from dataclasses import dataclass

import mujoco
import numpy as np

from planner.geometry.lattice import ROTATIONS
from planner.geometry.metamodule import TYPE_NAMES
from sim.model_builder import (
    MODULE_JOINT_SPEED,
    MODULE_PART_CUBE,
    MODULE_PARTS,
    Bolt,
    BuiltStructure,
    ModulePlacement,
    PhysicsParams,
    Structure,
    add_sensors,
    add_structure,
    metamodule_structure,
    new_spec,
)

ROBOT_NAMES: tuple[str, ...] = ("module", *TYPE_NAMES, "quad6")
"""Built-in robots; any other name is read as a structure JSON file."""


@dataclass(frozen=True)
class Robot:
    """A structure with its oscillator network."""

    name: str
    structure: Structure
    edges: tuple[tuple[int, int], ...]
    """Coupled oscillator pairs (i, j), i < j, indices into the actuated joints."""
    joint_speed: np.ndarray
    """(J,) rated speed of each actuated joint (rad/s)."""

    @property
    def n_joints(self) -> int:
        return len(self.joint_speed)

    @property
    def joint_names(self) -> list[str]:
        return self.structure.joint_names()

    @property
    def part_names(self) -> list[str]:
        """Its parts' body names, "MODULE.PART" (model_builder.MODULE_PARTS)."""
        return [f"{m.name}.{p}" for m in self.structure.modules for p in MODULE_PARTS]

    def build_spec(self, params: PhysicsParams) -> tuple[mujoco.MjSpec, BuiltStructure]:
        """A world with this robot resting just above the floor, with its sensors."""
        spec = new_spec(params)
        low = min(
            float(m.pos[2] + np.asarray(m.rot, float)[2, 0] * c)
            for m in self.structure.modules
            for c in (0, 1)
        )
        lift = params.collision_radius + 0.002 - low
        built = add_structure(spec, self.structure, params, offset=np.array([0.0, 0.0, lift]))
        add_sensors(spec, built)
        return spec, built

    def compile(self, params: PhysicsParams) -> mujoco.MjModel:
        return self.build_spec(params)[0].compile()


def _nearest_actuated(m: ModulePlacement, part: int) -> int | None:
    ks = [k for k in range(3) if m.actuated[k]]
    if not ks:
        return None
    return min(ks, key=lambda k: (abs(k + 0.5 - part), k))


def robot_from_structure(structure: Structure) -> Robot:
    """Derive the oscillator network of a structure (see module docstring)."""
    index: dict[tuple[int, int], int] = {}
    speeds = []
    for mi, m in enumerate(structure.modules):
        for k in range(3):
            if m.actuated[k]:
                index[(mi, k)] = len(speeds)
                speeds.append(float(MODULE_JOINT_SPEED[k]))
    edges: set[tuple[int, int]] = set()
    for mi, m in enumerate(structure.modules):
        ks = [index[(mi, k)] for k in range(3) if m.actuated[k]]
        edges.update(zip(ks[:-1], ks[1:], strict=True))
    for b in structure.bolts:
        ka = _nearest_actuated(structure.modules[b.a], b.part_a)
        kb = _nearest_actuated(structure.modules[b.b], b.part_b)
        if ka is not None and kb is not None:
            i, j = index[(b.a, ka)], index[(b.b, kb)]
            edges.add((min(i, j), max(i, j)))
    return Robot(
        name=structure.name,
        structure=structure,
        edges=tuple(sorted(edges)),
        joint_speed=np.array(speeds),
    )


def module_robot() -> Robot:
    """One module lying on the floor, 3 actuated joints."""
    return robot_from_structure(
        Structure("module", (ModulePlacement("M", np.eye(3), np.zeros(3)),))
    )


def metamodule_robot(type_name: str) -> Robot:
    """A metamodule of ``type_name`` lying straight (I shape) on the floor, 6 actuated joints."""
    return robot_from_structure(metamodule_structure(type_name, type_name))


def quad6_leg_rotation(end: int, side: int) -> np.ndarray:
    """Rotation of a leg module at the spine's front (end -1) or back (+1) end on side +-1 (y).

    The module's x axis points down, its hip joint (j1) axis is along +-(end, side, -1), so the
    leg's foot cube sweeps the cone through down, sideways-out and lengthwise-out (never along
    the spine), and one of its A_outer faces points at the spine.
    """
    want = np.array([end, side, -1])
    for rot in ROTATIONS:
        axis = rot @ np.array([-1, 1, 1])
        faces = [rot @ np.array(f) for f in ((-1, 0, 0), (0, 1, 0), (0, 0, 1))]
        if (
            (rot @ np.array([1, 0, 0]) == [0, 0, -1]).all()
            and (np.array_equal(axis, want) or np.array_equal(axis, -want))
            and any(np.array_equal(f, [0, -side, 0]) for f in faces)
        ):
            return rot.astype(np.float64)
    raise AssertionError("no leg rotation")  # pragma: no cover


def quad6_structure() -> Structure:
    """Quad6: a two-module spine (PER-bolted) and four one-module legs hanging from its end cubes.

    Spine S1 (cubes x = 0, 1) and S2 (x = 2, 3) one cell above the feet; legs FL/FR at x = 0 and
    BL/BR at x = 3, on y = +1 (L) and y = -1 (R), each bolted by its A_outer to the spine part
    owning that side face (S1.A_outer +y, S1.A_inner -y, S2.B_outer +y, S2.B_inner -y).
    Six oscillators: the spine's two centre joints S1.j2 and S2.j2 (each twists one leg pair about
    the body stem) and each leg's hip j1 (outer joint of the leg's top cube, see
    ``quad6_leg_rotation``). All other joints are rigid.
    """
    z = 1.0
    spine1 = ModulePlacement("S1", np.eye(3), np.array([0.0, 0, z]), (False, True, False))
    spine2 = ModulePlacement("S2", np.eye(3), np.array([2.0, 0, z]), (False, True, False))
    legs = [
        ModulePlacement(
            name, quad6_leg_rotation(end, side), np.array([x, float(side), z]), (True, False, False)
        )
        for name, x, end, side in (
            ("FL", 0.0, -1, 1),
            ("FR", 0.0, -1, -1),
            ("BL", 3.0, 1, 1),
            ("BR", 3.0, 1, -1),
        )
    ]
    bolts = (
        Bolt(0, 3, 1, 0),
        Bolt(0, 0, 2, 0),
        Bolt(0, 1, 3, 0),
        Bolt(1, 3, 4, 0),
        Bolt(1, 2, 5, 0),
    )
    return Structure("quad6", (spine1, spine2, *legs), bolts)


def quad6_robot() -> Robot:
    return robot_from_structure(quad6_structure())


def structure_from_json(data: dict) -> Structure:
    """A Structure from a structure file (format in docs/locomotion.md); errors name the field."""
    if "seeds" in data and "modules" not in data:
        raise ValueError(
            "seeding recipes (with 'seeds') cannot be simulated yet: give a structure file with "
            "'modules' and 'bolts' (docs/locomotion.md)"
        )
    try:
        mods = []
        for i, m in enumerate(data["modules"]):
            rot = np.asarray(m.get("rot", np.eye(3)), dtype=np.float64)
            if rot.shape != (3, 3) or not np.allclose(rot @ rot.T, np.eye(3)):
                raise ValueError(f"modules[{i}].rot must be a 3x3 rotation")
            pos = np.asarray(m["pos"], dtype=np.float64)
            if pos.shape != (3,):
                raise ValueError(f"modules[{i}].pos must be 3 numbers")
            act = tuple(bool(a) for a in m.get("actuated", (True, True, True)))
            if len(act) != 3:
                raise ValueError(f"modules[{i}].actuated must be 3 booleans")
            deg = np.asarray(m.get("angles_deg", (0.0, 0.0, 0.0)), dtype=np.float64)
            if deg.shape != (3,) or not np.all(np.isfinite(deg)):
                raise ValueError(f"modules[{i}].angles_deg must be 3 numbers")
            rad = np.radians(deg)
            angles = (float(rad[0]), float(rad[1]), float(rad[2]))
            mods.append(ModulePlacement(str(m.get("name", f"m{i}")), rot, pos, act, angles))
        bolts = []
        for i, b in enumerate(data.get("bolts", [])):
            a, pa, bb, pb = (int(v) for v in b)
            if not (0 <= a < len(mods) and 0 <= bb < len(mods) and 0 <= pa < 4 and 0 <= pb < 4):
                raise ValueError(f"bolts[{i}] must be [module, part, module, part] in range")
            bolts.append(Bolt(a, pa, bb, pb))
    except KeyError as exc:
        raise ValueError(f"structure file: missing field {exc}") from None
    if not mods:
        raise ValueError("structure file: 'modules' is empty")
    return Structure(str(data.get("name", "structure")), tuple(mods), tuple(bolts))


def get_robot(name: str) -> Robot:
    """A built-in robot (ROBOT_NAMES, case-insensitive for metamodule types) or a structure file."""
    key = name.upper() if name.upper() in TYPE_NAMES else name.lower()
    if key == "module":
        return module_robot()
    if key in TYPE_NAMES:
        return metamodule_robot(key)
    if key == "quad6":
        return quad6_robot()
    path = pathlib.Path(name)
    if not path.is_file():
        raise ValueError(
            f"unknown robot {name!r}: use one of {', '.join(ROBOT_NAMES)} or a .json file"
        )
    robot = robot_from_structure(structure_from_json(json.loads(path.read_text())))
    return robot


def cube_centres_home(structure: Structure) -> np.ndarray:
    """(n_modules * 2, 3) home-pose cube centres (cells), module order, A then B."""
    out = []
    for m in structure.modules:
        for c in (0, 1):
            out.append(np.asarray(m.pos, float) + np.asarray(m.rot, float) @ np.array([c, 0, 0]))
    return np.array(out)


__all__ = [
    "MODULE_PART_CUBE",
    "ROBOT_NAMES",
    "Robot",
    "cube_centres_home",
    "get_robot",
    "metamodule_robot",
    "module_robot",
    "quad6_robot",
    "robot_from_structure",
    "structure_from_json",
]
