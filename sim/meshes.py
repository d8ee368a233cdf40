"""Display meshes of the four hemispheres of a module (manifold3d CSG, exported as GLB).

Each cube of a module is a sphere-like body (paper Fig. 1): a ball of radius ``ball`` cells (0.5,
the collision model of planner/ and sim/) intersected with the cube shrunk by ``gap``, so it is
round but flat where the connector plates sit. It is cut in two by the plane through its centre normal to its outer joint's axis
(the body diagonal): the outer half lies toward the module's outer vertex. Meshes are in the part
frame (origin at the cube centre, module axes), in metres, so a viewer places a mesh with the
part's body pose. Collision in MuJoCo uses balls instead (sim.model_builder), for speed.
"""

from __future__ import annotations

import pathlib

import manifold3d as m3d
import numpy as np
import trimesh
from trimesh.visual import ColorVisuals

from planner.geometry.lattice import PITCH_M
from sim.model_builder import MODULE_PARTS

MESH_DIR = pathlib.Path(__file__).resolve().parent.parent / "web_assets" / "meshes"
"""Where the GLB files live (``<part>.glb``, e.g. ``A_outer.glb``)."""

OUTER_DIAGONAL = {"A": np.array([-1.0, 1.0, 1.0]), "B": np.array([1.0, 1.0, 1.0])}
"""Outer joint axis of each cube, pointing to its outer vertex (module frame)."""

COLOURS = {
    "A_outer": (52, 110, 200, 255),
    "A_inner": (235, 235, 235, 255),
    "B_inner": (235, 235, 235, 255),
    "B_outer": (230, 140, 40, 255),
}


def cell_body(ball: float = 0.5, gap: float = 0.04, segments: int = 48) -> m3d.Manifold:
    """One cube of a module, whole: a ball of radius ``ball`` cut flat by the cube shrunk by
    ``gap`` on every side, centred at the origin, in cell units."""
    side = 1.0 - 2 * gap
    return m3d.Manifold.cube([side] * 3, center=True) ^ m3d.Manifold.sphere(ball, segments)


def hemisphere(
    part: str, ball: float = 0.5, gap: float = 0.04, segments: int = 48
) -> trimesh.Trimesh:
    """The display mesh of module part ``part`` (one of MODULE_PARTS), in metres."""
    if part not in MODULE_PARTS:
        raise ValueError(f"unknown part {part!r}; valid: {', '.join(MODULE_PARTS)}")
    body = cell_body(ball, gap, segments)
    n = OUTER_DIAGONAL[part[0]] / np.sqrt(3)
    if part.endswith("inner"):
        n = -n
    half = body.trim_by_plane(n.tolist(), 0.0)
    mesh = half.to_mesh()
    tm = trimesh.Trimesh(
        np.asarray(mesh.vert_properties)[:, :3] * PITCH_M, np.asarray(mesh.tri_verts)
    )
    assert isinstance(tm.visual, ColorVisuals)  # a new mesh's visual
    tm.visual.vertex_colors = np.tile(COLOURS[part], (len(tm.vertices), 1))
    return tm


def export_meshes(out_dir: pathlib.Path = MESH_DIR) -> list[pathlib.Path]:
    """Write ``<part>.glb`` for the four parts; returns the paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for part in MODULE_PARTS:
        path = out_dir / f"{part}.glb"
        glb = trimesh.Scene(hemisphere(part)).export(file_type="glb")
        assert isinstance(glb, bytes)  # glb is binary
        path.write_bytes(glb)
        paths.append(path)
    return paths


def mesh_path(part: str) -> pathlib.Path:
    """Path of a part's GLB, generating the meshes if they are missing."""
    path = MESH_DIR / f"{part}.glb"
    if not path.is_file():
        export_meshes()
    return path


if __name__ == "__main__":  # python -m sim.meshes
    for p in export_meshes():
        print(p)
