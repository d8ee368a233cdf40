"""Metamodules drawn with the hemisphere meshes, as batched meshes (one node per part kind).

Poses come from planner.kinematics (cell units): part p of metamodule n has orientation
``rot[n, p]`` (the home frame carried by the part) and cube centre ``pos[n, p]``. The meshes of
sim.meshes are in the module frame of their part, so M2's parts are turned by the type's
``m2_rotation`` on top. Updating poses sends one message per part kind, whatever the count.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import trimesh
import viser
import viser.transforms as vtf

from planner.kinematics import FOOT, part_poses
from planner.lattice import PITCH_M, ROTATIONS
from planner.metamodule import TYPES

MESH_DIR = Path(__file__).resolve().parents[2] / "web_assets" / "meshes"

SEGMENTS = 16

PART_KINDS = ("A_outer", "A_inner", "B_inner", "B_outer")
"""Mesh of each of the 4 parts of a module; metamodule part p uses PART_KINDS[p % 4]."""


@functools.cache
def part_mesh(kind: str) -> trimesh.Trimesh:
    """The hemisphere mesh of ``kind`` in cell units (sim.meshes builds it in metres).

    Built with 16 segments (134 triangles, against 742 in the 48-segment GLB files): software
    renderers in headless browsers draw 50 metamodules smoothly only with the coarser mesh.
    Falls back to web_assets/meshes/<kind>.glb when sim/ cannot be imported.
    """
    try:
        from sim.meshes import hemisphere

        mesh = hemisphere(kind, segments=SEGMENTS)
    except ImportError:
        mesh = trimesh.load(MESH_DIR / f"{kind}.glb", force="mesh")
    mesh = mesh.copy()
    mesh.apply_scale(1.0 / PITCH_M)
    return mesh


def display_rotations(type_name: str, rot: np.ndarray) -> np.ndarray:
    """(..., 8, 3, 3) mesh orientations from part frames (M2's parts turned into M2's frame)."""
    out = np.array(rot, dtype=np.float64, copy=True)
    out[..., 4:, :, :] = out[..., 4:, :, :] @ TYPES[type_name].m2_rotation
    return out


def seed_pose(type_name: str, seed, theta: np.ndarray | None = None):
    """World part poses of a recipe seed (its lattice configuration, or joint angles ``theta``)."""
    from planner.configurations import config_table

    table = config_table(type_name)
    angles = table.angles[int(seed.config)] if theta is None else theta
    foot = np.asarray(seed.cells[0], dtype=np.float64) + 0.5
    return part_poses(TYPES[type_name], angles, FOOT, ROTATIONS[int(seed.foot_rot)], foot)


class MetamoduleView:
    """N metamodules of one type in the scene under ``name``; ``update`` moves them."""

    def __init__(self, server: viser.ViserServer, name: str, type_name: str, n: int) -> None:
        self.server = server
        self.name = name
        self.type_name = type_name
        self.n = n
        ident = np.tile(np.array([1.0, 0.0, 0.0, 0.0]), (2 * n, 1))
        far = np.zeros((2 * n, 3))
        self.handles = [
            server.scene.add_batched_meshes_trimesh(
                f"{name}/{kind}", part_mesh(kind), batched_wxyzs=ident, batched_positions=far,
                lod="off", cast_shadow=False, receive_shadow=False,
            )
            for kind in PART_KINDS
        ]

    def update(self, rot: np.ndarray, pos: np.ndarray) -> None:
        """Poses: rot (N, 8, 3, 3), pos (N, 8, 3) in cell units (kinematics.PartPoses)."""
        rot = display_rotations(self.type_name, rot)
        wxyz = vtf.SO3.from_matrix(rot.reshape(-1, 3, 3)).wxyz.reshape(self.n, 8, 4)
        with self.server.atomic():
            for k, handle in enumerate(self.handles):
                parts = [k, k + 4]  # this kind in M1 and in M2
                handle.batched_wxyzs = wxyz[:, parts].reshape(-1, 4)
                handle.batched_positions = pos[:, parts].reshape(-1, 3)

    def set_visible(self, visible: bool) -> None:
        for h in self.handles:
            h.visible = visible

    def remove(self) -> None:
        for h in self.handles:
            h.remove()


class BodyView:
    """Any set of module parts (MuJoCo bodies) drawn by mesh kind; ``update`` moves them all."""

    def __init__(self, server: viser.ViserServer, name: str, kinds: tuple[str, ...]) -> None:
        self.server = server
        self.kinds = kinds
        self.index = {k: np.array([i for i, x in enumerate(kinds) if x == k]) for k in PART_KINDS}
        self.handles = {}
        for k, idx in self.index.items():
            if len(idx) == 0:
                continue
            self.handles[k] = server.scene.add_batched_meshes_trimesh(
                f"{name}/{k}", part_mesh(k),
                batched_wxyzs=np.tile(np.array([1.0, 0.0, 0.0, 0.0]), (len(idx), 1)),
                batched_positions=np.zeros((len(idx), 3)), lod="off",
                cast_shadow=False, receive_shadow=False,
            )

    def update(self, pos: np.ndarray, wxyz: np.ndarray) -> None:
        """pos (B, 3) cells, wxyz (B, 4), in the order of ``kinds``."""
        with self.server.atomic():
            for k, handle in self.handles.items():
                idx = self.index[k]
                handle.batched_wxyzs = wxyz[idx]
                handle.batched_positions = pos[idx]

    def remove(self) -> None:
        for h in self.handles.values():
            h.remove()
