"""Does the finished furniture stand? A simulation of it alone, with every weld a real one.

``furniture_stands`` builds the finished furniture on its own (every metamodule in its recipe
configuration, servos holding it) with every weld a real one: an end face on the floor is welded
to the world, an end face on a socket of another metamodule to the part that owns that socket.
Then it lets gravity act for a few seconds: a supported structure moves by its servo and weld
compliance only (a few mm); one with a metamodule resting on nothing falls.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from planner.geometry.configurations import config_table
from planner.geometry.kinematics import FOOT, part_poses
from planner.geometry.lattice import ROTATIONS
from planner.geometry.metamodule import PART_NAMES, TYPES
from planner.navigation.moves import MetamoduleState
from sim.assembly.docking import END_PART, mat_quat, state_body_poses, weld_data
from sim.assembly.params import AssemblyPhysics
from sim.assembly.scene import joint_names, mm_name
from sim.model_builder import add_metamodule, new_spec

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe


def recipe_states(recipe: Recipe) -> list[MetamoduleState]:
    """Each seed of ``recipe`` as a metamodule standing in its final configuration, foot fixed."""
    return [
        MetamoduleState(
            recipe.type_name, s.config, FOOT, s.foot_rot, (s.foot[0], s.foot[1], s.foot[2])
        )
        for s in recipe.seeds
    ]


@dataclass(frozen=True)
class StandsResult:
    stands: bool
    max_motion_mm: float
    """Largest distance of any part from its settled pose over the test (mm)."""
    sag_mm: float
    """Largest distance of a settled part from its lattice pose (mm)."""
    welds: tuple[str, ...]
    """The welds of the furniture, e.g. "mm0.foot-floor", "mm2.foot-mm0.M2.A_outer"."""
    duration_s: float


def _owner_part(state: MetamoduleState, cube: int, face: np.ndarray) -> int:
    """The part of ``state``'s cube ``cube`` that owns the cube face with world normal ``face``."""
    mt = TYPES[state.type_name]
    pp = part_poses(
        mt,
        config_table(state.type_name).angles[state.config],
        state.fixed_end,
        ROTATIONS[state.rot].astype(np.float64),
        np.asarray(state.cell, dtype=np.float64) + 0.5,
    )
    for p in (2 * cube, 2 * cube + 1):
        for f in mt.part_faces[p]:
            if np.allclose(pp.rot[p] @ np.array(f, dtype=np.float64), face):
                return p
    raise AssertionError(f"no part owns face {face.tolist()} of cube {cube}")  # pragma: no cover


def furniture_welds(states: list[MetamoduleState]) -> list[tuple[int, int, int | None, int]]:
    """(metamodule, end part, other metamodule or None for the floor, its part) of every end face
    that rests on the floor or on another metamodule's socket."""
    owner = {}
    for i, s in enumerate(states):
        for q, c in enumerate(s.cells().tolist()):
            owner[tuple(c)] = (i, q)
    out = []
    for i, s in enumerate(states):
        ends = (
            (s.fixed_end, np.asarray(s.cell), s.fixed_face()),
            (1 - s.fixed_end, s.free_cell(), s.free_face()),
        )
        for end, cell, face in ends:
            nb = tuple(int(v) for v in np.asarray(cell) + face)
            if nb[2] < 0:
                out.append((i, END_PART[end], None, -1))
            elif nb in owner and owner[nb][0] != i:
                j, q = owner[nb]
                out.append((i, END_PART[end], j, _owner_part(states[j], q, -np.asarray(face))))
    return out


@dataclass
class FurnitureModel:
    """The finished furniture as a spec to add to (loads), then compiled and posed."""

    spec: mujoco.MjSpec
    states: list[MetamoduleState]
    welds: list[tuple[int, int, int | None, int]]
    """``furniture_welds`` of ``states``, in the order of the spec's equalities."""
    names: tuple[str, ...]
    """Each weld's name, e.g. "mm0.foot-floor"."""


def furniture_spec(states: list[MetamoduleState], physics: AssemblyPhysics) -> FurnitureModel:
    """The spec of the furniture ``states``: its metamodules and one weld per end face that rests
    on the floor (to the world) or on another metamodule's socket (to the part that owns it)."""
    if not states:
        raise ValueError("furniture_stands: no metamodules given")
    params = physics.model_params()
    spec = new_spec(params)
    type_name = states[0].type_name
    for i in range(len(states)):
        add_metamodule(spec, mm_name(i), type_name, params)
    welds = furniture_welds(states)
    names = []
    for i, part, j, jpart in welds:
        name1 = f"{mm_name(i)}.{PART_NAMES[part]}"
        eq = spec.add_equality(
            type=mujoco.mjtEq.mjEQ_WELD, name1=name1, objtype=mujoco.mjtObj.mjOBJ_BODY
        )
        if j is not None:
            eq.name2 = f"{mm_name(j)}.{PART_NAMES[jpart]}"
        eq.solref = list(physics.weld_solref)
        eq.solimp = list(physics.weld_solimp)
        end = "foot" if part == 0 else "head"
        names.append(f"{mm_name(i)}.{end}-" + ("floor" if j is None else eq.name2))
    return FurnitureModel(spec, list(states), welds, tuple(names))


def pose_furniture(
    fm: FurnitureModel, model: mujoco.MjModel, data: mujoco.MjData
) -> tuple[np.ndarray, np.ndarray]:
    """Put the compiled furniture in its lattice pose, servos on it, welds at their poses.
    Returns the body ids of every part (8 per metamodule, PART_NAMES order) and their poses (m)."""
    poses = [state_body_poses(s) for s in fm.states]
    for k, (i, part, j, jpart) in enumerate(fm.welds):
        pos, rot = poses[i]
        if j is None:
            model.eq_data[k, :11] = weld_data(pos[part], rot[part])
        else:
            pj, rj = poses[j]
            model.eq_data[k, :11] = weld_data(pos[part], rot[part], pj[jpart], rj[jpart])
    bodies, want = [], []
    for i, s in enumerate(fm.states):
        pos, rot = poses[i]
        a = model.jnt_qposadr[model.joint(f"{mm_name(i)}.free").id]
        data.qpos[a : a + 3] = pos[0]
        data.qpos[a + 3 : a + 7] = mat_quat(rot[0])
        theta = config_table(s.type_name).angles[s.config]
        for k, jn in enumerate(joint_names(i)):
            data.qpos[model.jnt_qposadr[model.joint(jn).id]] = theta[k]
            data.ctrl[model.actuator(jn).id] = theta[k]
        bodies.extend(model.body(f"{mm_name(i)}.{p}").id for p in PART_NAMES)
        want.append(pos)
    return np.array(bodies), np.concatenate(want)


def furniture_stands(
    states: list[MetamoduleState],
    physics: AssemblyPhysics | None = None,
    duration_s: float = 5.0,
    tol_mm: float = 3.0,
    sag_tol_mm: float = 10.0,
    settle_s: float = 0.5,
) -> StandsResult:
    """Simulate the finished furniture ``states`` with all its welds on and report whether it
    stands: after ``settle_s`` (the servos and welds take up the load, a swing of a few mm) no
    part moves more than ``tol_mm`` over ``duration_s``, and none sags more than ``sag_tol_mm``
    from its lattice pose."""
    physics = AssemblyPhysics() if physics is None else physics
    fm = furniture_spec(states, physics)
    model = fm.spec.compile()
    data = mujoco.MjData(model)
    bodies, want = pose_furniture(fm, model, data)
    mujoco.mj_forward(model, data)
    for _ in range(int(round(settle_s / model.opt.timestep))):
        mujoco.mj_step(model, data)
    settled = data.xpos[bodies].copy()
    sag = float(np.linalg.norm(settled - want, axis=1).max())
    worst = 0.0
    n = int(round(duration_s / model.opt.timestep))
    for _ in range(0, n, 10):
        mujoco.mj_step(model, data, nstep=10)
        worst = max(worst, float(np.linalg.norm(data.xpos[bodies] - settled, axis=1).max()))
    worst_mm, sag_mm = 1e3 * worst, 1e3 * sag
    ok = worst_mm <= tol_mm and sag_mm <= sag_tol_mm
    return StandsResult(ok, worst_mm, sag_mm, fm.names, duration_s)


__all__ = [
    "FurnitureModel",
    "StandsResult",
    "furniture_stands",
    "furniture_spec",
    "furniture_welds",
    "pose_furniture",
    "recipe_states",
]
