"""Module parts drawn with the hemisphere meshes: one batched mesh for every part in the scene.

The four hemispheres of a module (sim.meshes) are one shape turned four ways: the cube-ball cut
by the plane normal to a body diagonal, kept toward that diagonal. So a single mesh (B_outer's)
with a fixed turn per kind (``KIND_TURN``) and a colour per instance draws all of them, and a
frame of any number of metamodules is one node updated once (positions and orientations in one
atomic update), instead of one node and two messages per part kind.

Poses come from studio.playback.poses (cell units, module-frame orientations).
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import trimesh
import viser
import viser.transforms as vtf

from planner.geometry.lattice import PITCH_M
from studio.playback.poses import metamodule_kinds, metamodule_wxyz

MESH_DIR = Path(__file__).resolve().parents[2] / "web_assets" / "meshes"

SEGMENTS = 16
"""Sphere segments of the design-view mesh (134 triangles, against 742 in the GLB files)."""
STREAM_SEGMENTS = 12
"""Sphere segments of the low-poly mesh drawn while streaming and replaying (88 triangles)."""

KIND_TURN = {
    "B_outer": np.eye(3),
    "A_outer": np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
    "B_inner": np.array([[0.0, -1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]),
    "A_inner": np.diag([1.0, -1.0, -1.0]),
}
"""Rotation taking B_outer's hemisphere (toward (1, 1, 1)) onto each kind's, in the part frame:
A_outer (-1, 1, 1) is 90 deg about z, B_inner (-1, -1, -1) 180 deg about (1, -1, 0), A_inner
(1, -1, -1) 180 deg about x; each is a symmetry of the cube, so the shape is unchanged."""

KIND_COLOUR = {
    "A_outer": (52, 110, 200),
    "A_inner": (235, 235, 235),
    "B_inner": (235, 235, 235),
    "B_outer": (230, 140, 40),
}
"""The colours of sim.meshes.COLOURS (used when sim/ cannot be imported)."""


@functools.cache
def part_mesh(kind: str, segments: int = SEGMENTS) -> trimesh.Trimesh:
    """The hemisphere mesh of ``kind`` in cell units (sim.meshes builds it in metres).

    Falls back to web_assets/meshes/<kind>.glb when sim/ cannot be imported.
    """
    try:
        from sim.meshes import hemisphere

        mesh = hemisphere(kind, segments=segments)
    except ImportError:
        mesh = trimesh.load(MESH_DIR / f"{kind}.glb", force="mesh")
    assert isinstance(mesh, trimesh.Trimesh), f"{kind}.glb holds no mesh"
    mesh = mesh.copy()
    mesh.apply_scale(1.0 / PITCH_M)
    return mesh


def kind_colour(kind: str) -> tuple[int, int, int]:
    try:
        from sim.meshes import COLOURS

        return tuple(int(v) for v in COLOURS[kind][:3])  # type: ignore[return-value]
    except ImportError:
        return KIND_COLOUR[kind]


class PartsView:
    """Module parts of any kinds, one batched-mesh node; ``update`` moves them all at once.

    ``material`` "toon3" (three.js toon shading) halves a software renderer's cost per pixel
    against "standard" (physically based), measured in bench/bench_studio.py."""

    def __init__(
        self,
        server: viser.ViserServer,
        name: str,
        kinds: tuple[str, ...],
        segments: int = STREAM_SEGMENTS,
        material: str = "standard",
    ) -> None:
        self.server = server
        self.kinds = tuple(kinds)
        self.n_bodies = len(self.kinds)
        self._turn = vtf.SO3.from_matrix(np.stack([KIND_TURN[k] for k in self.kinds]))
        mesh = part_mesh("B_outer", segments)
        colours = np.array([kind_colour(k) for k in self.kinds], dtype=np.uint8)
        self.handle = server.scene.add_batched_meshes_simple(
            name,
            vertices=np.asarray(mesh.vertices, dtype=np.float32),
            faces=np.asarray(mesh.faces, dtype=np.uint32),
            batched_wxyzs=self._turn.wxyz.astype(np.float32),
            batched_positions=np.zeros((self.n_bodies, 3), np.float32),
            batched_colors=colours,
            material=material,  # type: ignore[arg-type]
            lod="off",
            cast_shadow=False,
            receive_shadow=False,
        )
        self.updates = 0
        self.changed = 0  # updates whose pose differs from the one before (new poses sent)
        self._last: tuple[np.ndarray, np.ndarray] | None = None

    def update(self, pos: np.ndarray, wxyz: np.ndarray) -> None:
        """pos (B, 3) cells and wxyz (B, 4) module-frame orientations, in the order of kinds."""
        q = (vtf.SO3(np.asarray(wxyz, dtype=np.float64).reshape(-1, 4)) @ self._turn).wxyz
        q = q.astype(np.float32)
        p = np.asarray(pos, dtype=np.float32).reshape(-1, 3)
        if self._last is None or not (
            np.array_equal(q, self._last[0]) and np.array_equal(p, self._last[1])
        ):
            self.changed += 1  # viser sends only what changed: an unchanged pose sends nothing
        self._last = (q, p)
        with self.server.atomic():
            self.handle.batched_wxyzs = q
            self.handle.batched_positions = p
        self.updates += 1

    def set_colours(self, colours: np.ndarray) -> None:
        """(B, 3) uint8 colours, in the order of kinds."""
        self.handle.batched_colors = np.asarray(colours, dtype=np.uint8).reshape(-1, 3)

    def set_visible(self, visible: bool) -> None:
        self.handle.visible = visible

    def remove(self) -> None:
        self.handle.remove()


class MetamoduleView(PartsView):
    """N metamodules of one type; ``update_poses`` takes kinematics.PartPoses arrays."""

    def __init__(self, server: viser.ViserServer, name: str, type_name: str, n: int) -> None:
        super().__init__(server, name, metamodule_kinds(n))
        self.type_name = type_name
        self.n = n

    def update_poses(self, rot: np.ndarray, pos: np.ndarray) -> None:
        """rot (N, 8, 3, 3), pos (N, 8, 3) in cell units."""
        self.update(pos.reshape(-1, 3), metamodule_wxyz(self.type_name, rot).reshape(-1, 4))


BodyView = PartsView
"""MuJoCo bodies (gait playback): the same view, by kind of each body."""
