"""The furniture as one watertight mesh: every template, the seed colours in the GLB, STL."""

from __future__ import annotations

import io

import manifold3d as m3d
import numpy as np
import pytest
import trimesh

from planner.io.templates import list_templates, load_template
from planner.recipes.solver import solve_recipe
from sim.design_mesh import JOINT_COLOUR, design_mesh, glb_bytes, stl_bytes
from studio.core.palette import seed_colour

pytestmark = pytest.mark.usefixtures("cloud_tables")


@pytest.fixture(scope="module")
def recipes():
    return {n: solve_recipe(load_template(n)[1], "SRZ", 20.0, n) for n in list_templates()}


def _pieces(mesh) -> int:
    m = m3d.Manifold(m3d.Mesh(mesh.vertices.astype(np.float32), mesh.faces.astype(np.uint32)))
    return len(m.decompose())


@pytest.mark.parametrize("name", ["bench", "chair", "cube16", "shelf", "sofa", "stool", "table"])
def test_every_template_is_one_watertight_solid(recipes, name):
    recipe = recipes[name]
    mesh = design_mesh(
        [s.cells for s in recipe.seeds], [seed_colour(s.order) for s in recipe.seeds]
    )
    solid = mesh.solid()
    assert solid.is_watertight and solid.is_winding_consistent and solid.is_volume
    assert _pieces(mesh) == 1
    # a cell's body is smaller than its cube, the connectors add little
    cube = 0.11**3
    assert 0.3 * cube * len(recipe.cells) < solid.volume < cube * len(recipe.cells)
    lo, hi = solid.bounds
    assert lo[2] > 0 and lo[2] < 0.01  # stands on the floor, k = 0 at z = 0


def test_the_glb_has_every_seeds_colour_and_is_watertight_once_merged(recipes):
    recipe = recipes["chair"]
    mesh = design_mesh(
        [s.cells for s in recipe.seeds], [seed_colour(s.order) for s in recipe.seeds]
    )
    scene = trimesh.load_scene(io.BytesIO(glb_bytes(mesh, "chair")), file_type="glb")
    (geo,) = scene.geometry.values()
    colours = {tuple(int(v) for v in c[:3]) for c in np.asarray(geo.visual.vertex_colors)}
    assert colours == {seed_colour(s.order) for s in recipe.seeds} | {JOINT_COLOUR}
    merged = trimesh.Trimesh(geo.vertices, geo.faces)  # merges the colour seams by position
    assert merged.is_watertight
    # each seed's faces lie on its cells: the colour is where the seed is
    centres = np.asarray(geo.vertices) / 0.11
    for s in recipe.seeds:
        sel = np.all(np.asarray(geo.visual.vertex_colors)[:, :3] == seed_colour(s.order), axis=1)
        cells = {tuple(c) for c in np.floor(centres[sel] + 1e-9).astype(int)}
        assert cells <= {tuple(c) for c in s.cells} | _neighbours(s.cells)


def _neighbours(cells):
    return {
        (c[0] + d[0], c[1] + d[1], c[2] + d[2])
        for c in cells
        for d in ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1))
    }


def test_the_stl_is_the_same_solid_in_millimetres(recipes):
    recipe = recipes["cube16"]
    mesh = design_mesh(
        [s.cells for s in recipe.seeds], [seed_colour(s.order) for s in recipe.seeds]
    )
    stl = trimesh.load_mesh(io.BytesIO(stl_bytes(mesh)), file_type="stl")
    assert stl.is_watertight
    assert stl.volume == pytest.approx(mesh.solid().volume * 1e9, rel=1e-4)


def test_bad_groups_are_refused():
    with pytest.raises(ValueError, match="in groups 0 and 1"):
        design_mesh([[(0, 0, 0)], [(0, 0, 0)]], [(1, 2, 3), (4, 5, 6)])
    with pytest.raises(ValueError, match="colours"):
        design_mesh([[(0, 0, 0)]], [])
    with pytest.raises(ValueError, match="no cells"):
        design_mesh([], [])
