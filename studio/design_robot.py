"""The current design as a gait robot: its recipe's metamodules as a structure file for sim.

Every seed of the recipe is a metamodule in a lattice configuration; its two modules go where
the recipe puts them (planner.kinematics poses), and bolts join each module pair of a metamodule
(M1's B_outer to M2's A_outer, as sim.model_builder.metamodule_structure) and every two
face-adjacent cubes of different metamodules, on the hemispheres that own those faces. The
structure file (docs/locomotion.md) places modules at their home pose (all joints at 0), so each
module gets the lattice rotation whose joint axes match the configuration's: exactly when one
exists, else the one matching the cubes and the outer joint of cube A (``inexact`` counts those:
their cube-B outer joint turns about another body diagonal than in the design).
"""

from __future__ import annotations

import hashlib
import json
import os
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from planner.lattice import ROTATIONS

JOINT_DIRS = np.array([[-1.0, 1.0, 1.0], [1.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
"""Module joint axes in the module frame (j1 cube A's outer, j2 centre, j3 cube B's outer)."""
HALF_DIRS = np.array([[-1.0, 1.0, 1.0], [1.0, -1.0, -1.0], [-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]])
"""Toward which body diagonal each module part's hemisphere lies (A_outer, A_inner, B_inner,
B_outer; sim.meshes), module frame."""
FACES = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])


@dataclass(frozen=True)
class DesignStructure:
    structure: dict
    """The structure file's content (sim.robots.structure_from_json)."""
    modules: int
    joints: int
    inexact: int
    """Modules whose home-pose axes differ from the design's configuration (see module doc)."""


def _parallel(a: np.ndarray, b: np.ndarray) -> bool:
    return abs(abs(float(a @ b)) - float(np.linalg.norm(a) * np.linalg.norm(b))) < 1e-6


def _module_rotation(frames: np.ndarray, centres: np.ndarray) -> tuple[np.ndarray, bool]:
    """A lattice rotation for a module whose 4 parts have frames ``frames`` (4, 3, 3)."""
    ab = np.rint(centres[2] - centres[0])
    j1, j3 = frames[0] @ JOINT_DIRS[0], frames[2] @ JOINT_DIRS[2]
    fallback = None
    for rot in ROTATIONS:
        r = rot.astype(np.float64)
        if not np.array_equal(np.rint(r[:, 0]), ab) or not _parallel(r @ JOINT_DIRS[0], j1):
            continue
        if _parallel(r @ JOINT_DIRS[2], j3):
            return r, True
        fallback = r if fallback is None else fallback
    if fallback is None:  # cannot happen for a lattice configuration
        raise ValueError("a module of the recipe is not on the lattice")
    return fallback, False


def design_structure(recipe, name: str = "design") -> DesignStructure:
    """The structure of a built ``recipe`` (planner.recipes.Recipe)."""
    from studio.ui.metamodules import display_rotations, seed_pose

    modules, bolts, inexact = [], [], 0
    cube_owner: dict[tuple[int, int, int], tuple[int, int, np.ndarray, np.ndarray]] = {}
    for s, seed in enumerate(recipe.seeds):
        poses = seed_pose(recipe.type_name, seed)
        frames = display_rotations(recipe.type_name, poses.rot)  # module frames of the parts
        for k in range(2):
            parts = slice(4 * k, 4 * k + 4)
            rot, exact = _module_rotation(frames[parts], poses.pos[parts])
            inexact += not exact
            mi = len(modules)
            modules.append(
                {
                    "name": f"s{s + 1}.M{k + 1}",
                    "rot": rot.astype(int).tolist(),
                    # cube A's centre in sim's lattice (cube centres on integers)
                    "pos": np.rint(poses.pos[4 * k] - 0.5).astype(int).tolist(),
                    "actuated": [True, True, True],
                }
            )
            for c in (0, 1):  # cube A (parts 0, 1) and cube B (parts 2, 3) of this module
                cell = tuple(int(v) for v in np.floor(poses.pos[4 * k + 2 * c]))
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
    return DesignStructure(structure, len(modules), 3 * len(modules), inexact)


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
