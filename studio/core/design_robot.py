"""The current design as a gait robot: its recipe's metamodules as a structure file for sim.

Every seed of the recipe is a metamodule in a lattice configuration; its two modules go where
the recipe puts them (planner.geometry.kinematics poses), and bolts join each module pair of a
metamodule (M1's B_outer to M2's A_outer, as sim.model_builder.metamodule_structure) and every two
face-adjacent cubes of different metamodules, on the hemispheres that own those faces. Each
module is written as the frame of its part A_outer (``rot``), cube A's centre (``pos``) and the
joint angles of its configuration (``angles_deg``, sim.model_builder.ModulePlacement.angles), so
the model is built exactly in the design's configuration, every part where the recipe puts it;
the joints count from there (the gait oscillates about the design's shape).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from studio.playback.poses import display_rotations, seed_pose

JOINT_DIRS = np.array([[-1.0, 1.0, 1.0], [1.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
"""Module joint axes in the module frame (j1 cube A's outer, j2 centre, j3 cube B's outer)."""
HALF_DIRS = np.array([[-1.0, 1.0, 1.0], [1.0, -1.0, -1.0], [-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]])
"""Toward which body diagonal each module part's hemisphere lies (A_outer, A_inner, B_inner,
B_outer; sim.meshes), module frame."""
FACES = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])


@dataclass(frozen=True)
class DesignStructure:
    structure: dict
    """The structure file's content (sim.locomotion.robots.structure_from_json)."""
    modules: int
    joints: int
    turned: int
    """Modules whose configuration turns at least one joint away from the home pose."""


def _joint_angle(rel: np.ndarray, axis: np.ndarray) -> float:
    """The angle (rad) of the rotation ``rel`` about ``axis``; raises if it turns about another."""
    a = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    vee = np.array([rel[2, 1] - rel[1, 2], rel[0, 2] - rel[2, 0], rel[1, 0] - rel[0, 1]])
    angle = float(np.arctan2(0.5 * vee @ a, 0.5 * (np.trace(rel) - 1.0)))
    x, y, z = a
    k = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    turn = np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * (k @ k)
    if not np.allclose(turn, rel, atol=1e-6):
        raise ValueError("a module of the recipe is not in a configuration of its joints")
    return angle


def module_angles(frames: np.ndarray) -> tuple[float, float, float]:
    """Joint angles (rad) of a module whose 4 parts have module frames ``frames`` (4, 3, 3):
    part k + 1's frame is part k's turned about joint k (sim's hinge sense)."""
    j1, j2, j3 = (_joint_angle(frames[k].T @ frames[k + 1], JOINT_DIRS[k]) for k in range(3))
    return j1, j2, j3


def design_structure(recipe, name: str = "design") -> DesignStructure:
    """The structure of a built ``recipe`` (planner.recipes.solver.Recipe)."""
    modules, bolts, turned = [], [], 0
    cube_owner: dict[tuple[int, int, int], tuple[int, int, np.ndarray, np.ndarray]] = {}
    for s, seed in enumerate(recipe.seeds):
        poses = seed_pose(recipe.type_name, seed)
        frames = display_rotations(recipe.type_name, poses.rot)  # module frames of the parts
        for k in range(2):
            parts = slice(4 * k, 4 * k + 4)
            angles = module_angles(frames[parts])
            turned += any(abs(a) > 1e-9 for a in angles)
            mi = len(modules)
            modules.append(
                {
                    "name": f"s{s + 1}.M{k + 1}",
                    "rot": np.rint(frames[4 * k]).astype(int).tolist(),
                    # cube A's centre in sim's lattice (cube centres on integers)
                    "pos": np.rint(poses.pos[4 * k] - 0.5).astype(int).tolist(),
                    "actuated": [True, True, True],
                    "angles_deg": [round(float(np.degrees(a)), 6) for a in angles],
                }
            )
            for c in (0, 1):  # cube A (parts 0, 1) and cube B (parts 2, 3) of this module
                x, y, z = (int(v) for v in np.floor(poses.pos[4 * k + 2 * c]))
                cell = (x, y, z)
                halves = np.stack([frames[4 * k + p] @ HALF_DIRS[p] for p in (2 * c, 2 * c + 1)])
                cube_owner[cell] = (s, mi, np.array([2 * c, 2 * c + 1]), halves)
        bolts.append([2 * s, 3, 2 * s + 1, 0])
    for cell, (s, mi, parts, halves) in cube_owner.items():
        for n in FACES:
            other = cube_owner.get((cell[0] + n[0], cell[1] + n[1], cell[2] + n[2]))
            if other is None or other[0] == s or other[1] < mi:
                continue  # each pair of metamodules' cubes once, from the lower module
            mine = int(parts[int(np.argmax(halves @ n))])
            theirs = int(other[2][int(np.argmax(other[3] @ -n))])
            bolts.append([mi, mine, other[1], theirs])
    structure = {"name": name, "modules": modules, "bolts": bolts}
    return DesignStructure(structure, len(modules), 3 * len(modules), turned)


def structure_dir() -> Path:
    """Where design structure files are written (gait records name them as their robot)."""
    base = os.environ.get("ROOMBOTS_STUDIO_DATA")
    if base:
        return Path(base) / "structures"
    import platformdirs

    return Path(platformdirs.user_data_dir("roombots-studio")) / "structures"


def write_structure(ds: DesignStructure) -> Path:
    """Write the structure file once per content; returns its path."""
    text = json.dumps(ds.structure, indent=1)
    digest = hashlib.sha1(text.encode()).hexdigest()[:12]
    slug = re.sub(r"[^A-Za-z0-9_-]+", "-", str(ds.structure["name"]))[:40].strip("-") or "design"
    path = structure_dir() / f"{slug}-{digest}.structure.json"
    if not path.is_file():
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp")
        tmp.write_text(text)
        tmp.replace(path)
    return path
