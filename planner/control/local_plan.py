"""Close to a seed, the last steps planned exactly, and the turns (foot kept) that open a step
closer (docs/assembly.md, "What the controller does", 6). Every strategy uses them: the
approach map counts poses, not configurations, and without an exact plan metamodules circle
the seed and the comparison of strategies says nothing."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from planner.control.cells import Pose, cell_tuples, pose_of
from planner.control.knowledge import Knowledge
from planner.control.messages import Cell, Move
from planner.control.transitions import foot_move, step_move, turned
from planner.navigation.moves import MetamoduleState, Moves, generate_moves
from planner.navigation.seeds import fold_plan

TURN_TRIES = 40
"""Turns tried, besides those the map holds, for a turn that opens a step closer (count)."""


class WayIn(NamedTuple):
    """The first transition of a way into a seed and the cells the whole way sweeps."""

    moves: Moves
    first: int
    """Which of ``moves`` is the first transition."""
    turned: bool
    """The first transition is a turn (foot kept), not a step."""
    cells: set[Cell]
    """Cells of its steps and of the fold's first transition."""


def closer(moves: Moves, steps: dict[Pose, int], d: int) -> list[int]:
    """Indices of ``moves`` that land on a pose the map ``steps`` puts closer than ``d``,
    closest first."""
    out = []
    for k in range(len(moves)):
        a = moves.state(k)
        dk = steps.get((a.fixed_end, a.rot, a.cell))
        if dk is not None and dk < d:
            out.append((dk, k))
    return [k for _, k in sorted(out)]


class _Search:
    """One depth-first search down the approach map to a fold-ready arrival, within a budget
    of move generations, each configuration tried once."""

    def __init__(self, k: Knowledge, steps: dict, poses: dict, cache: dict) -> None:
        self.k, self.steps, self.poses, self.cache = k, steps, poses, cache
        self.budget = k.params.local_nodes
        self.seen: set = set()

    def way(self, q: MetamoduleState, d: int) -> list | None:
        """The clouds of a way from ``q`` (``d`` map steps out) in, the fold's first one last."""
        if d == 0:
            plan = fold_plan(q, self.k.view, self.poses[(q.fixed_end, q.rot)], self.cache)
            if plan is None:
                return None
            if plan.moves is None:
                return []
            return [plan.moves.cloud(plan.index)]
        if self.budget <= 0:
            return None
        self.budget -= 1
        moves = generate_moves(q, self.k.view)
        for k in closer(moves, self.steps, d):
            a = moves.state(k)
            key = (a.fixed_end, a.rot, a.cell, a.config)
            if key in self.seen:
                continue
            self.seen.add(key)
            rest = self.way(a, self.steps[key[:3]])
            if rest is not None:
                return [moves.cloud(k), *rest]
        return None

    def from_moves(self, moves: Moves, d: int) -> tuple[int, list] | None:
        """The first of ``moves`` closer than ``d`` with a way in after it, and that way."""
        for k in closer(moves, self.steps, d):
            a = moves.state(k)
            rest = self.way(a, self.steps[(a.fixed_end, a.rot, a.cell)])
            if rest is not None:
                return k, rest
        return None


def _swept(first: np.ndarray, rest: list) -> set[Cell]:
    return set().union(*(set(cell_tuples(c)) for c in [first, *rest]))


class LocalPlanner:
    """The exact plans and turns of one metamodule near a seed."""

    def __init__(self, knowledge: Knowledge) -> None:
        self.k = knowledge

    def plan(
        self, steps: dict, poses: dict, cache: dict, chain_here: tuple, confirm: bool
    ) -> Move | None:
        """The first transition of a sequence of at most ControllerParams.local_steps steps,
        each to a pose the approach map puts closer, ending in a fold-ready arrival; a turn
        (foot kept) first if no sequence starts from the present configuration. None when
        none is found within ControllerParams.local_nodes move generations."""
        may_turn = self.k.turns < self.k.params.max_turns
        found = self.search(steps, poses, cache, chain_here, may_turn)
        return None if found is None else self.first_move(found, confirm)

    def first_move(self, found: WayIn, confirm: bool) -> Move:
        """The first transition of a way found by ``search``."""
        if found.turned:
            self.k.turns += 1
            return foot_move(self.k.state, found.moves, found.first, fold=False, confirm=confirm)
        return step_move(found.moves, found.first, self.k.force.copy(), confirm)

    def search(
        self,
        steps: dict,
        poses: dict,
        cache: dict,
        chain_here: tuple,
        turn: bool,
        shuffle: bool = True,
    ) -> WayIn | None:
        """A way in from here in the present view, or None. Turns the map does not hold are
        tried in a seeded random order when ``shuffle``, else in the generator's order (the
        same way each time: a MakeWay asked again asks for the same cells)."""
        k = self.k
        search = _Search(k, steps, poses, cache)
        here_d = steps[pose_of(k.state)]
        moves = generate_moves(k.state, k.view)
        found = search.from_moves(moves, here_d)
        if found is not None:
            return WayIn(moves, found[0], False, _swept(moves.cloud(found[0]), found[1]))
        if not turn:
            return None
        turns = generate_moves(k.state, k.view, require_landing=False)
        known = np.isin(turns.target, np.array(chain_here, dtype=np.int64))
        rest = np.flatnonzero(~known)
        tries = (k.rng.permutation(rest) if shuffle else rest)[: k.params.local_turns]
        for i in np.concatenate([np.flatnonzero(known), tries]).astype(int):
            nxt = generate_moves(turned(k.state, int(turns.target[i])), k.view)
            found = search.from_moves(nxt, here_d)
            if found is not None:
                cells = _swept(turns.cloud(i), [nxt.cloud(found[0]), *found[1]])
                return WayIn(turns, int(i), True, cells)
            if search.budget <= 0:
                break
        return None

    def chain_turn(self, chain_here: tuple, confirm: bool) -> Move | None:
        """Off the map's chain here: the quickest turn (foot kept) into a configuration the
        map holds at this pose, or None."""
        k = self.k
        turns = generate_moves(k.state, k.view, targets=np.array(chain_here), require_landing=False)
        if not len(turns):
            return None
        k.turns += 1
        return foot_move(
            k.state, turns, int(np.argmin(turns.duration_s)), fold=False, confirm=confirm
        )

    def turn_towards(
        self, target: int, steps: dict, here_d: int, poses: dict, cache: dict, confirm: bool
    ) -> Move | None:
        """On the approach map but with no step closer: turn (foot kept) into a configuration
        from which a step closer is free: first those the map found here, then others in a
        seeded random order."""
        k = self.k
        known = np.array(k.seeds.map_configs(target).get(pose_of(k.state), ()), dtype=np.int64)
        turns = generate_moves(k.state, k.view, require_landing=False)
        first = np.flatnonzero(np.isin(turns.target, known))
        rest = k.rng.permutation(np.flatnonzero(~np.isin(turns.target, known)))[:TURN_TRIES]
        for i in np.concatenate([first, rest]).astype(int):
            nxt = generate_moves(turned(k.state, int(turns.target[i])), k.view)
            for j in range(len(nxt)):
                after = nxt.state(j)
                d = steps.get((after.fixed_end, after.rot, after.cell))
                if (
                    d == 0
                    and fold_plan(after, k.view, poses[(after.fixed_end, after.rot)], cache) is None
                ):
                    continue
                if d is not None and d < here_d:
                    k.turns += 1
                    return foot_move(k.state, turns, int(i), fold=False, confirm=confirm)
        return None
