"""Permutation tests for the orderings the experiments claim (scipy is not a dependency):
exact when the permutations are few, else Monte Carlo with a seeded generator."""

from __future__ import annotations

import itertools
import math

import numpy as np

EXACT_LIMIT = 20000
"""Up to this many permutations (or sign patterns) the test enumerates them all."""
SAMPLES = 20000
"""Otherwise it draws this many."""


def sign_flip_p(differences: np.ndarray | list[float], seed: int = 0) -> float:
    """One-sided paired test that the mean of ``differences`` is above zero: the share of sign
    patterns (the null: each pair's difference is as likely either way) whose mean is at
    least the observed one. 1.0 for no pairs or all differences zero."""
    d = np.asarray(differences, dtype=np.float64)
    d = d[d != 0]
    if len(d) == 0:
        return 1.0
    observed = d.mean()
    if 2 ** len(d) <= EXACT_LIMIT:
        signs = np.array(list(itertools.product((1.0, -1.0), repeat=len(d))))
    else:
        rng = np.random.default_rng(seed)
        signs = rng.choice((1.0, -1.0), size=(SAMPLES, len(d)))
    means = (signs * d).mean(axis=1)
    return float(np.mean(means >= observed - 1e-12))


def permutation_p(a: np.ndarray | list[float], b: np.ndarray | list[float], seed: int = 0) -> float:
    """One-sided two-sample test that ``a``'s mean is above ``b``'s: the share of relabellings
    of the pooled values whose difference of means is at least the observed one."""
    x = np.asarray(a, dtype=np.float64)
    y = np.asarray(b, dtype=np.float64)
    if len(x) == 0 or len(y) == 0:
        return 1.0
    pooled = np.concatenate([x, y])
    observed = x.mean() - y.mean()
    n = len(pooled)
    if math.comb(n, len(x)) <= EXACT_LIMIT:
        idx = np.array(list(itertools.combinations(range(n), len(x))))
        mask = np.zeros((len(idx), n), dtype=bool)
        np.put_along_axis(mask, idx, True, axis=1)
    else:
        rng = np.random.default_rng(seed)
        # a random relabelling per row: the len(x) smallest of n uniform draws are "a"
        mask = np.argsort(rng.random((SAMPLES, n)), axis=1) < len(x)
    sums = (mask * pooled).sum(axis=1)
    diffs = sums / len(x) - (pooled.sum() - sums) / len(y)
    return float(np.mean(diffs >= observed - 1e-12))


__all__ = ["permutation_p", "sign_flip_p"]
