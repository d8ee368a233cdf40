"""The virtual force field of eq. 1 and the alpha strategies of eq. 2 (paper §IV;
docs/assembly.md, "What the controller does").

Seeds attract ("sinks") and neighbours repel ("sources"), as the paper's text says; the printed
eq. 1 has the seed term's sign the other way round. Positions are fixed-end cells (cell units).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

StrategyName = Literal["greedy", "slope", "step", "slope-as-printed", "reserve"]
"""A controller strategy: the paper's three, its printed slope, and ours."""
PAPER_STRATEGIES: tuple[StrategyName, ...] = ("greedy", "slope", "step")
"""The strategies of the paper's Table I."""
OUR_STRATEGY: StrategyName = "reserve"
STRATEGIES: tuple[StrategyName, ...] = (*PAPER_STRATEGIES, "slope-as-printed", OUR_STRATEGY)

RANGE_CELLS = 8.0
"""Status messages are heard within this distance between fixed ends (cells)."""
PAUSE_CELLS = 4.0
"""Greedy: pause while a higher-priority neighbour is this close (cells)."""


def alpha(strategy: StrategyName, distance: np.ndarray) -> np.ndarray:
    """Weight of a neighbour's repelling term at ``distance`` (cells), within RANGE_CELLS.

    greedy 0; step 1; slope falls from 1 at 4 cells or less to 0 at 8 or more (the text);
    slope-as-printed is the literal 1/4 (|d| - 4), which grows instead (and attracts below 4).
    Our strategy uses the slope of the text.
    """
    d = np.asarray(distance, dtype=np.float64)
    if strategy == "greedy":
        return np.zeros_like(d)
    if strategy == "step":
        return np.ones_like(d)
    if strategy in ("slope", OUR_STRATEGY):
        return np.clip((RANGE_CELLS - d) / (RANGE_CELLS - PAUSE_CELLS), 0.0, 1.0)
    if strategy == "slope-as-printed":
        return 0.25 * (d - 4.0)
    raise ValueError(f"unknown strategy {strategy!r}; valid: {', '.join(STRATEGIES)}")


def _units(vectors: np.ndarray) -> np.ndarray:
    v = np.asarray(vectors, dtype=np.float64).reshape(-1, 3)
    n = np.linalg.norm(v, axis=1, keepdims=True)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def force_vector(
    foot: np.ndarray, seeds: np.ndarray, neighbours: np.ndarray, strategy: StrategyName
) -> np.ndarray:
    """Eq. 1: sum of unit vectors to the active ``seeds`` (k, 3) minus alpha-weighted unit
    vectors to the ``neighbours`` (n, 3) heard within range, from ``foot`` (3,)."""
    foot = np.asarray(foot, dtype=np.float64)
    v = _units(np.asarray(seeds, dtype=np.float64) - foot).sum(axis=0)
    nb = np.asarray(neighbours, dtype=np.float64).reshape(-1, 3)
    if len(nb):
        d = np.linalg.norm(nb - foot, axis=1)
        v = v - (alpha(strategy, d)[:, None] * _units(nb - foot)).sum(axis=0)
    return v
