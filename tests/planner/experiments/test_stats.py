"""The permutation tests behind Table I's character section."""

from __future__ import annotations

import pytest

from planner.experiments.stats import permutation_p, sign_flip_p


def test_sign_flip_exact_values():
    # 5 positive differences: only the all-plus pattern of 32 reaches the observed mean
    assert sign_flip_p([1, 2, 3, 4, 5]) == pytest.approx(1 / 32)
    # zeros carry no sign; one difference: half the patterns reach it
    assert sign_flip_p([0, 0, 2]) == pytest.approx(0.5)
    assert sign_flip_p([]) == 1.0
    assert sign_flip_p([-1, -2, -3]) == pytest.approx(1.0)


def test_sign_flip_draws_are_seeded_beyond_the_exact_limit():
    d = [1.0] * 12 + [-0.5] * 10  # 2**22 patterns: drawn
    assert sign_flip_p(d, seed=3) == sign_flip_p(d, seed=3)
    assert 0.0 < sign_flip_p(d, seed=3) < 0.05


def test_two_sample_exact_and_one_sided():
    # 3 against 3 separated completely: 1 of C(6, 3) = 20 relabellings
    assert permutation_p([4, 5, 6], [1, 2, 3]) == pytest.approx(1 / 20)
    assert permutation_p([1, 2, 3], [4, 5, 6]) == pytest.approx(1.0)
    assert permutation_p([], [1]) == 1.0
