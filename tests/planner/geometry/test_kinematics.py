"""The kinematic facts of docs/conventions.md and the two forward-kinematics directions."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.geometry.configurations import N_CONFIGS, all_steps, config_index, config_table
from planner.geometry.kinematics import FOOT, HEAD, part_poses
from planner.geometry.lattice import ROTATIONS, rotation_index
from planner.geometry.metamodule import TYPE_NAMES, TYPES
from planner.geometry.repertoire import repertoire
from planner.geometry.shapes import SHAPES, classify_path

REACHED = {
    "PER": {"I", "L", "U", "3D-S"},
    "PAR": {"I", "L", "S", "3D-S"},
    "SRS": set(SHAPES),
    "SRZ": set(SHAPES),
}


def test_1296_configurations():
    assert N_CONFIGS == 1296 == 3**4 * 4**2
    steps = all_steps()
    assert len({tuple(s) for s in steps}) == 1296
    assert (config_index(steps) == np.arange(1296)).all()


@pytest.mark.parametrize("type_name", TYPE_NAMES)
def test_four_distinct_cells_in_every_configuration(type_name):
    cells = config_table(type_name).cells
    for end in (FOOT, HEAD):
        flat = cells[end]
        same = (flat[:, :, None, :] == flat[:, None, :, :]).all(-1)
        assert same.sum(axis=(1, 2)).tolist() == [4] * N_CONFIGS


@pytest.mark.parametrize("type_name", TYPE_NAMES)
def test_shapes_reached(type_name):
    counts = config_table(type_name).shape_counts()
    assert {s for s, n in counts.items() if n} == REACHED[type_name]
    assert sum(counts.values()) == 1296


def test_srz_shape_counts():
    assert config_table("SRZ").shape_counts() == {
        "I": 144, "L": 576, "S": 144, "U": 144, "3D-S": 288,
    }  # fmt: skip


@pytest.mark.parametrize("type_name", TYPE_NAMES)
def test_grid_alignment_at_every_lattice_configuration(type_name):
    mt = TYPES[type_name]
    angles = config_table(type_name).angles
    for end in (FOOT, HEAD):
        poses = part_poses(mt, angles, end)
        assert np.abs(poses.pos - np.rint(poses.pos)).max() < 1e-9
        for rot in poses.rot.reshape(-1, 3, 3)[::7]:
            rotation_index(rot)  # raises unless a cube rotation


@settings(max_examples=60, deadline=None)
@given(
    type_name=st.sampled_from(TYPE_NAMES),
    theta=st.lists(st.floats(-7, 7, allow_nan=False), min_size=6, max_size=6),
    rot=st.integers(0, 23),
    pos=st.lists(st.integers(-20, 20), min_size=3, max_size=3),
)
def test_head_fixed_gives_same_world_poses(type_name, theta, rot, pos):
    mt = TYPES[type_name]
    foot = part_poses(mt, theta, FOOT, ROTATIONS[rot], np.array(pos, float))
    head = part_poses(mt, theta, HEAD, foot.rot[7], foot.pos[7])
    np.testing.assert_allclose(head.rot, foot.rot, atol=1e-9)
    np.testing.assert_allclose(head.pos, foot.pos, atol=1e-9)


def test_home_pose_is_a_straight_line():
    poses = part_poses(TYPES["PAR"], np.zeros(6))
    np.testing.assert_allclose(poses.cube_centres, [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]])
    assert classify_path(np.rint(poses.cube_centres).astype(int)) == "I"


@pytest.mark.parametrize(
    ("path", "shape"),
    [
        ([[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]], "I"),
        ([[0, 0, 0], [0, 0, 1], [0, 0, 2], [1, 0, 2]], "L"),
        ([[0, 0, 0], [1, 0, 0], [1, 1, 0], [1, 2, 0]], "L"),
        ([[0, 0, 0], [0, 0, 1], [1, 0, 1], [1, 0, 2]], "S"),
        ([[0, 0, 0], [0, 0, 1], [1, 0, 1], [1, 0, 0]], "U"),
        ([[0, 0, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1]], "3D-S"),
    ],
)
def test_classify_path(path, shape):
    assert classify_path(np.array(path)) == shape


def test_classify_rejects_non_paths():
    with pytest.raises(ValueError):
        classify_path(np.array([[0, 0, 0], [2, 0, 0], [3, 0, 0], [4, 0, 0]]))


def test_repertoire_counts_placements():
    rep = repertoire("SRZ")
    assert rep.configurations == 1296
    assert rep.shapes == config_table("SRZ").shape_counts()
    assert rep.placements == len({tuple(c.ravel()) for c in config_table("SRZ").cells[FOOT]})
    assert sum(rep.placements_per_shape.values()) == rep.placements
