"""Folding into a taken seed, and the cells a fold sweeps (docs/assembly.md, "What the
controller does", 7): the fold may take two transitions, a turn (foot kept) and the fold."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from planner.control.cells import as_cell, cell_tuples
from planner.control.knowledge import Knowledge
from planner.control.messages import Cell, Move, Wait
from planner.control.transitions import foot_move, turned
from planner.navigation.moves import MetamoduleState, transition_cloud
from planner.navigation.seeds import FoldCache, fold_plan

if TYPE_CHECKING:
    from planner.recipes.solver import Seed

FOLD_CACHES = 64
"""fold_plan caches kept before they are all dropped (count)."""


def fold_cloud(type_name: str, seed: Seed) -> np.ndarray:
    """Cells the recipe's suggested fold into ``seed`` sweeps (its arrival configuration)."""
    start = MetamoduleState(type_name, seed.arrival, 0, seed.foot_rot, as_cell(seed.foot))
    return transition_cloud(start, seed.config)


class Folding:
    """Folds into a seed from an arrival pose on its connector."""

    def __init__(self, knowledge: Knowledge) -> None:
        self.k = knowledge
        self._caches: dict[tuple, FoldCache] = {}

    def fold(self, order: int, confirm: bool) -> Move | Wait:
        """Fold into the taken seed ``order``, turning first (foot kept) if the direct fold is
        blocked."""
        k = self.k
        targets = k.seeds.poses(order)[(k.state.fixed_end, k.state.rot)]
        plan = fold_plan(k.state, k.view, targets)
        if plan is None:
            return Wait(k.params.retry_s, f"cannot fold into seed {order}: cloud blocked")
        moves, i, final = plan
        if moves is None:  # arrived folded: done on the spot
            return Move(k.state.config, "fold", k.state.cells(), 0.0, k.state, np.zeros(3), False)
        return foot_move(k.state, moves, i, fold=final, confirm=confirm)

    def blocked_for_good(self, order: int) -> bool:
        """Whether every fold into the taken seed ``order`` from here is blocked with the
        neighbours left out (by the structure, a dead one or a cell a bump found taken)."""
        k = self.k
        targets = k.seeds.poses(order).get((k.state.fixed_end, k.state.rot))
        if targets is None:
            return True
        return not self.can_fold(targets)

    def can_fold(self, targets) -> bool:
        """Whether a fold into ``targets`` of at most two transitions is free of the structure
        (neighbours aside: they make way for a taker)."""
        with self.k.structure_only():
            return fold_plan(self.k.state, self.k.view, targets) is not None

    def fold_cells(self, order: int) -> set[Cell]:
        """Cells the fold into seed ``order`` sweeps, planned against the structure alone (no
        neighbours)."""
        k = self.k
        targets = k.seeds.poses(order)[(k.state.fixed_end, k.state.rot)]
        with k.structure_only():
            return self._plan_cells(order, targets)

    def _plan_cells(self, order: int, targets) -> set[Cell]:
        k = self.k
        seed_cells = set(cell_tuples(k.seeds.seed(order).cells))
        plan = fold_plan(k.state, k.view, targets)
        if plan is None:
            return seed_cells
        moves, i, final = plan
        if moves is None:
            return seed_cells
        cells = set(cell_tuples(moves.cloud(i)))
        if not final:
            rest = fold_plan(turned(k.state, int(moves.target[i])), k.view, targets)
            if rest is not None and rest.moves is not None:
                cells |= set(cell_tuples(rest.moves.cloud(rest.index)))
        return cells | seed_cells

    def cache(self, foot: Cell) -> FoldCache:
        """fold_plan's cache of turn-in configurations, kept across decisions while the cells
        this metamodule sees blocked around the seed ``foot`` do not change."""
        k = self.k
        near = k.blocking[np.abs(k.blocking - np.asarray(foot)).max(axis=1) <= 5]
        key = (frozenset(k.hearing.filled), frozenset(cell_tuples(near)))
        if len(self._caches) > FOLD_CACHES:
            self._caches.clear()
        return self._caches.setdefault(key, {})
