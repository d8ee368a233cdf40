"""Collision clouds: properties against a slow dense-sampling reference (hypothesis)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planner.geometry.clouds import SELF_PAIRS, SELF_TOL, TOUCH_TOL, build_end, cloud_table
from planner.geometry.configurations import all_steps, config_table
from planner.geometry.kinematics import FOOT, HEAD, part_poses
from planner.geometry.metamodule import TYPE_NAMES, TYPES
from planner.geometry.motion import duration_s, joint_path

pytestmark = pytest.mark.usefixtures("cloud_tables")

STEPS = all_steps()
transitions = st.tuples(
    st.sampled_from(TYPE_NAMES),
    st.sampled_from((FOOT, HEAD)),
    st.integers(0, 1295),
    st.integers(0, 1295),
)


def dense_centres(type_name: str, end: int, a: int, b: int, n: int = 3001) -> np.ndarray:
    """Cube centres (n, 4, 3) relative to the fixed cube, by plain forward kinematics."""
    theta = joint_path(STEPS[a], STEPS[b], np.linspace(0.0, 1.0, n))
    return part_poses(TYPES[type_name], theta, end).cube_centres


def dense_cloud(centres: np.ndarray) -> set[tuple[int, int, int]]:
    """Cells whose interior a ball of radius 0.5 - TOUCH_TOL around any centre enters."""
    radius = 0.5 - TOUCH_TOL - 1e-6
    pts = centres.reshape(-1, 3)
    base = np.floor(pts + 0.5).astype(int)
    found = set()
    for d in np.stack(np.meshgrid(*[[-1, 0, 1]] * 3, indexing="ij"), -1).reshape(-1, 3):
        cell = base + d
        lo = cell - 0.5
        gap = np.maximum(np.maximum(lo - pts, pts - (lo + 1)), 0.0)
        hit = (gap**2).sum(axis=1) < radius**2
        found |= {tuple(c) for c in np.unique(cell[hit], axis=0).tolist()}
    return found


def as_set(cells: np.ndarray) -> set[tuple[int, int, int]]:
    return {tuple(int(v) for v in c) for c in cells}


@pytest.mark.slow
@settings(max_examples=80, deadline=None)
@given(transitions)
def test_cloud_contains_dense_reference(t):
    type_name, end, a, b = t
    cloud = as_set(cloud_table(type_name).cloud_offsets(end, a, b))
    reference = dense_cloud(dense_centres(type_name, end, a, b))
    assert reference <= cloud, f"missed cells {reference - cloud}"


@pytest.mark.slow
@settings(max_examples=80, deadline=None)
@given(transitions)
def test_cloud_contains_start_and_end_cells(t):
    type_name, end, a, b = t
    cells = config_table(type_name).cells[end]
    cloud = as_set(cloud_table(type_name).cloud_offsets(end, a, b))
    assert as_set(cells[a]) <= cloud
    assert as_set(cells[b]) <= cloud


@settings(max_examples=80, deadline=None)
@given(transitions)
def test_reverse_transition_has_same_cloud(t):
    type_name, end, a, b = t
    tab = cloud_table(type_name)
    assert as_set(tab.cloud_offsets(end, a, b)) == as_set(tab.cloud_offsets(end, b, a))
    assert tab.self_collides(end, a, b) == tab.self_collides(end, b, a)
    assert duration_s(STEPS[a], STEPS[b]) == duration_s(STEPS[b], STEPS[a])


@pytest.mark.slow
@settings(max_examples=80, deadline=None)
@given(transitions)
def test_self_collision_agrees_with_dense_reference(t):
    type_name, end, a, b = t
    c = dense_centres(type_name, end, a, b)
    gap = min(np.linalg.norm(c[:, i] - c[:, j], axis=1).min() for i, j in SELF_PAIRS)
    flagged = cloud_table(type_name).self_collides(end, a, b)
    if gap < 1.0 - SELF_TOL - 1e-3:
        assert flagged
    if gap > 1.0 - SELF_TOL + 1e-3:
        assert not flagged


def test_rest_cloud_is_exactly_the_cells():
    tab = cloud_table("SRZ")
    for a in (0, 84, 700):
        for end in (FOOT, HEAD):
            cells = as_set(config_table("SRZ").cells[end][a])
            assert as_set(tab.cloud_offsets(end, a, a)) == cells


@pytest.mark.slow
def test_same_inputs_give_same_table():
    end = HEAD
    tab = cloud_table("PER")
    indptr, cells, hit = build_end("PER", end)
    assert np.array_equal(indptr, tab.indptr[end])
    assert np.array_equal(cells, tab.cells[end])
    assert np.array_equal(hit, tab.self_hit[end])


def test_stats_are_consistent():
    s = cloud_table("SRZ").stats()
    assert s.transitions == 2 * 1296 * 1295
    assert 0 < s.rejected_self_collision < s.transitions
    assert 4 <= s.mean_cloud_cells <= s.max_cloud_cells
