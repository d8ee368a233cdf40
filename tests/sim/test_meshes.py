"""Display meshes of the hemispheres: closed, half a rounded cube each, inside the collision ball."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from sim.meshes import MESH_DIR, export_meshes, hemisphere
from sim.model_builder import MODULE_PARTS

CELL = 0.11


@pytest.mark.parametrize("part", MODULE_PARTS)
def test_hemisphere_is_a_closed_half_of_a_rounded_cube(part):
    mesh = hemisphere(part)
    assert mesh.is_watertight and mesh.is_volume
    whole = hemisphere("A_outer").volume + hemisphere("A_inner").volume
    assert mesh.volume == pytest.approx(whole / 2, rel=1e-6)
    # sphere-like: between the inscribed cube's volume and the ball's
    assert 0.5 * CELL**3 < whole < 4 / 3 * np.pi * (0.5 * CELL) ** 3
    assert np.linalg.norm(mesh.vertices, axis=1).max() <= 0.5 * CELL * (
        1 + 1e-6
    )  # float32 vertices


def test_outer_halves_lie_toward_the_outer_vertex():
    assert (np.sign(hemisphere("A_outer").centroid) == [-1, 1, 1]).all()
    assert (np.sign(hemisphere("B_outer").centroid) == [1, 1, 1]).all()
    assert (np.sign(hemisphere("B_inner").centroid) == [-1, -1, -1]).all()


def test_glb_files_exist_and_load(tmp_path):
    for path in export_meshes(tmp_path):
        scene = trimesh.load(path)
        assert len(scene.geometry) == 1
        assert (MESH_DIR / path.name).is_file()  # the committed copies used by the studio
