"""The paper's force field (eq. 1) and its alpha strategies (eq. 2)."""

from __future__ import annotations

import numpy as np
import pytest

from planner.control import alpha, force_vector


def test_alpha_of_each_strategy():
    d = np.array([0.0, 2.0, 4.0, 6.0, 8.0, 10.0])
    assert alpha("greedy", d).tolist() == [0.0] * 6
    assert alpha("step", d).tolist() == [1.0] * 6
    assert alpha("slope", d).tolist() == [1.0, 1.0, 1.0, 0.5, 0.0, 0.0]
    assert alpha("slope-as-printed", d).tolist() == [-1.0, -0.5, 0.0, 0.5, 1.0, 1.5]
    with pytest.raises(ValueError, match="valid"):
        alpha("nope", d)  # type: ignore[arg-type]


def test_seeds_attract_and_neighbours_repel():
    foot = np.array([0, 0, 0])
    pull = force_vector(foot, np.array([[10, 0, 0]]), np.zeros((0, 3)), "step")
    assert pull.tolist() == [1.0, 0.0, 0.0]
    both = force_vector(foot, np.array([[10, 0, 0]]), np.array([[0, 3, 0]]), "step")
    np.testing.assert_allclose(both, [1.0, -1.0, 0.0])
    greedy = force_vector(foot, np.array([[10, 0, 0]]), np.array([[0, 3, 0]]), "greedy")
    np.testing.assert_allclose(greedy, [1.0, 0.0, 0.0])
