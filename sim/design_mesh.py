"""The built furniture as one watertight mesh (manifold3d union), for GLB and STL export.

Every cell is a module cube as the display meshes draw it (sim.meshes.cell_body: a ball flat
where the connector plates sit); two face-adjacent cells are joined by a connector, a short
cylinder through both plates, so the furniture is one solid as the modules hold together. Cells
come in groups (a recipe's seeds); each group's triangles carry its colour, connectors between
two groups a neutral grey, so a GLB shows the metamodules in the colours the studio gives them.
"""

from __future__ import annotations

import io
from collections.abc import Sequence
from dataclasses import dataclass

import manifold3d as m3d
import numpy as np
import trimesh
from trimesh.visual import ColorVisuals

from planner.geometry.lattice import PITCH_M
from sim.meshes import cell_body

Cell = tuple[int, int, int]
RGB = tuple[int, int, int]

JOINT_COLOUR: RGB = (120, 120, 120)
"""Colour of a connector between two groups (it belongs to neither)."""

CONNECTOR_RADIUS = 0.15
"""Connector radius (cells): inside the flat plate of a body (radius 0.196 with gap 0.04)."""

_AXES = ((1, 0, 0), (0, 1, 0), (0, 0, 1))


@dataclass(frozen=True)
class DesignMesh:
    """The furniture's solid: ``vertices`` (metres, each position once), ``faces`` and each
    face's ``face_colours`` (RGB)."""

    vertices: np.ndarray
    faces: np.ndarray
    face_colours: np.ndarray

    def solid(self) -> trimesh.Trimesh:
        """The geometry alone (no colours), one vertex per position."""
        return trimesh.Trimesh(self.vertices, self.faces, process=False)

    def coloured(self) -> trimesh.Trimesh:
        """The geometry with vertex colours; a vertex on the seam of two colours appears once
        per colour, so the colours stay exact in a GLB."""
        verts: list[np.ndarray] = []
        faces: list[np.ndarray] = []
        colours: list[np.ndarray] = []
        base = 0
        for colour in np.unique(self.face_colours, axis=0):
            sel = self.faces[np.all(self.face_colours == colour, axis=1)]
            used, remap = np.unique(sel, return_inverse=True)
            verts.append(self.vertices[used])
            faces.append(remap.reshape(-1, 3) + base)
            colours.append(np.tile([*colour, 255], (len(used), 1)))
            base += len(used)
        tm = trimesh.Trimesh(np.vstack(verts), np.vstack(faces), process=False)
        assert isinstance(tm.visual, ColorVisuals)  # a new mesh's visual
        tm.visual.vertex_colors = np.vstack(colours).astype(np.uint8)
        return tm


def _connector(a: Cell, b: Cell, segments: int) -> m3d.Manifold:
    axis = int(np.flatnonzero(np.subtract(b, a))[0])
    cyl = m3d.Manifold.cylinder(1.0, CONNECTOR_RADIUS, CONNECTOR_RADIUS, segments, True)
    if axis == 0:
        cyl = cyl.rotate([0.0, 90.0, 0.0])
    elif axis == 1:
        cyl = cyl.rotate([90.0, 0.0, 0.0])
    mid = (np.asarray(a, dtype=float) + np.asarray(b, dtype=float)) / 2 + 0.5
    return cyl.translate(mid.tolist())


def design_mesh(
    groups: Sequence[Sequence[Sequence[int]]],
    colours: Sequence[RGB],
    segments: int = 24,
) -> DesignMesh:
    """The union of the cells of ``groups`` (group ``g`` in ``colours[g]``), joined by connectors.

    Cell [i, j, k] is centred at (i + 0.5, j + 0.5, k + 0.5) cells, so the floor is z = 0; the
    result is in metres. ``segments``: circle resolution of the balls and connectors."""
    if len(colours) < len(groups):
        raise ValueError(f"{len(groups)} groups need as many colours, got {len(colours)}")
    owner: dict[Cell, int] = {}
    for g, cells in enumerate(groups):
        for c in cells:
            cell = (int(c[0]), int(c[1]), int(c[2]))
            if cell in owner:
                raise ValueError(f"cell {list(cell)} is in groups {owner[cell]} and {g}")
            owner[cell] = g
    if not owner:
        raise ValueError("no cells to mesh")
    body = cell_body(segments=segments)
    parts: list[list[m3d.Manifold]] = [[] for _ in groups]
    joints: list[m3d.Manifold] = []
    for cell, g in owner.items():
        parts[g].append(body.translate([v + 0.5 for v in cell]))
        for axis in _AXES:
            nb = (cell[0] + axis[0], cell[1] + axis[1], cell[2] + axis[2])
            if nb in owner:
                joint = _connector(cell, nb, segments)
                (parts[g] if owner[nb] == g else joints).append(joint)
    solids: list[m3d.Manifold] = []
    colour_of: dict[int, RGB] = {}
    for g, pieces in enumerate(parts):
        if pieces:
            solid = m3d.Manifold.batch_boolean(pieces, m3d.OpType.Add).as_original()
            colour_of[solid.original_id()] = tuple(colours[g])  # type: ignore[assignment]
            solids.append(solid)
    if joints:
        solid = m3d.Manifold.batch_boolean(joints, m3d.OpType.Add).as_original()
        colour_of[solid.original_id()] = JOINT_COLOUR
        solids.append(solid)
    whole = m3d.Manifold.batch_boolean(solids, m3d.OpType.Add)
    mesh = whole.to_mesh()
    faces = np.asarray(mesh.tri_verts, dtype=np.int64)
    face_colours = np.zeros((len(faces), 3), dtype=np.uint8)
    runs = np.asarray(mesh.run_index, dtype=np.int64) // 3
    for r, original in enumerate(np.asarray(mesh.run_original_id)):
        face_colours[runs[r] : runs[r + 1]] = colour_of[int(original)]
    vertices = np.asarray(mesh.vert_properties, dtype=float)[:, :3] * PITCH_M
    return DesignMesh(vertices, faces, face_colours)


def glb_bytes(mesh: DesignMesh, name: str = "design") -> bytes:
    """``mesh`` as a binary glTF (metres, +z up as in the studio), vertex colours kept."""
    scene = trimesh.Scene()
    scene.add_geometry(mesh.coloured(), geom_name=name, node_name=name)
    out = scene.export(file_type="glb")
    assert isinstance(out, bytes)  # glb is binary
    return out


def stl_bytes(mesh: DesignMesh) -> bytes:
    """``mesh`` as a binary STL in millimetres (what slicers assume), no colours."""
    solid = mesh.solid()
    solid.apply_scale(1000.0)
    buf = io.BytesIO()
    solid.export(buf, file_type="stl")
    return buf.getvalue()


__all__ = ["JOINT_COLOUR", "DesignMesh", "design_mesh", "glb_bytes", "stl_bytes"]
