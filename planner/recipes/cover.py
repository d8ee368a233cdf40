"""Exact cover of a voxel set by supported placements, with OR-Tools CP-SAT.

One boolean per candidate placement (planner.recipes.placements.candidates); every cell is covered by
exactly one chosen placement. Candidates are already filtered so that each foot faces the floor
or another cell of the shape, which exact cover then fills. What is left is that support must not
loop (seed A resting on B resting on A is held up by nothing). Two ways to get that:

- ``monotone_support``: keep only placements whose four cells are all farther from the floor
  (graph distance through the shape) than the cell their foot rests on. Along a loop of
  placements the nearest cell of each would then be farther than the nearest of the next, which
  is impossible, so any cover of these is loop-free. It is a restriction, and it makes the model
  several times smaller and faster; it is tried first.
- lazy cuts on the full candidate set: solve, find the loops in the support graph (each seed has
  one parent, the seed holding its foot), forbid each loop, solve again (``support_cycles``).

A model with integer levels per cell is exact too, but much slower (docs/recipes.md).
The search runs on one worker with a fixed seed, and its phases are bounded by deterministic
work, not wall time, so the same input gives the same cover (unless the wall-clock limit stops
it).
"""

from __future__ import annotations

import time
from collections import deque
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from planner.recipes.placements import Candidates, CellIndex

CoverStatus = Literal["found", "infeasible", "timeout"]
FOUND: CoverStatus = "found"
INFEASIBLE: CoverStatus = "infeasible"
TIMEOUT: CoverStatus = "timeout"

NEIGHBOURS = np.array(
    [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.int64
)


@dataclass(frozen=True)
class CoverResult:
    status: CoverStatus
    """FOUND, INFEASIBLE (proved: no cover exists) or TIMEOUT (the limit stopped the search)."""
    chosen: tuple[int, ...]
    """Indices of the chosen candidates, ascending (when FOUND)."""
    wall_s: float


def floor_distance(cells: np.ndarray, index: CellIndex) -> np.ndarray:
    """Face-adjacent steps from each cell to a k = 0 cell inside the set (-1: not connected)."""
    n = len(cells)
    dist = np.full(n, -1, dtype=np.int64)
    nb = index.lookup(cells[:, None, :] + NEIGHBOURS[None])  # (n, 6)
    queue = deque(int(i) for i in np.flatnonzero(cells[:, 2] == 0))
    dist[list(queue)] = 0
    while queue:
        i = queue.popleft()
        for j in nb[i].tolist():
            if j >= 0 and dist[j] < 0:
                dist[j] = dist[i] + 1
                queue.append(j)
    return dist


def monotone_support(cand: Candidates, dist: np.ndarray) -> np.ndarray:
    """Mask of candidates whose cells are all farther from the floor than their foot's support."""
    support_d = np.where(cand.support < 0, -1, dist[np.maximum(cand.support, 0)])
    return dist[cand.cell_idx].min(axis=1) > support_d


def support_cycles(cand: Candidates, chosen: Sequence[int], n_cells: int) -> list[list[int]]:
    """Loops in the support graph of the chosen placements (each a list of candidate indices)."""
    owner = np.full(n_cells, -1, dtype=np.int64)
    for p in chosen:
        owner[cand.cell_idx[p]] = p
    parent = {p: (int(owner[cand.support[p]]) if cand.support[p] >= 0 else -1) for p in chosen}
    state: dict[int, int] = {}  # 1 on the current walk, 2 finished
    cycles = []
    for start in chosen:
        walk = []
        p = start
        while p >= 0 and p not in state:
            state[p] = 1
            walk.append(p)
            p = parent[p]
        if p >= 0 and state[p] == 1:
            cycles.append(walk[walk.index(p) :])
        for q in walk:
            state[q] = 2
    return cycles


class CoverModel:
    """A CP-SAT model of one exact-cover problem; nogoods can be added between solves."""

    def __init__(self, n_cells: int, cand: Candidates, keep: np.ndarray | None = None) -> None:
        from ortools.sat.python import cp_model  # lazy: unpickling a recipe needs no solver

        self.n_cells = n_cells
        self.cand = cand
        self.ids = np.flatnonzero(keep) if keep is not None else np.arange(len(cand.entry))
        m = cp_model.CpModel()
        self.model = m
        self.x = {int(p): m.new_bool_var(f"p{p}") for p in self.ids}
        covering: list[list[int]] = [[] for _ in range(n_cells)]
        for p in self.ids.tolist():
            for c in cand.cell_idx[p].tolist():
                covering[c].append(p)
        self.covering = covering
        self.preferred = False
        self.kept_vars: dict[int, Any] = {}
        """keep_most's variables: placement -> its metamodule is kept (a CP-SAT literal)."""
        for c in range(n_cells):
            m.add_exactly_one([self.x[p] for p in covering[c]])

    def uncoverable(self) -> list[int]:
        """Cells no candidate of this model covers."""
        return [c for c in range(self.n_cells) if not self.covering[c]]

    def add_nogood(self, chosen: Sequence[int]) -> None:
        """Forbid choosing all of ``chosen`` together again."""
        self.model.add_bool_or([self.x[p].Not() for p in chosen])

    def prefer(self, placements: Sequence[int]) -> None:
        """Look for the cover that keeps most of ``placements`` (a repair of an earlier cover:
        planner.recipes.for_assembly), within PREFER_PHASES' work budget."""
        keep = [self.x[p] for p in placements if p in self.x]
        self.preferred = bool(keep)
        if keep:
            self.model.maximize(sum(keep))

    def reward(self, weights: Mapping[int, int]) -> None:
        """Look for the cover with the largest total weight of its placements (the strength
        model: planner.recipes.strength), within PREFER_PHASES' work budget."""
        terms = [(w, self.x[p]) for p, w in weights.items() if p in self.x and w]
        self.preferred = bool(terms)
        if terms:
            self.model.maximize(sum(w * x for w, x in terms))

    def keep_most(self, supported_by: Mapping[int, int]) -> None:
        """Look for the cover that keeps most of a standing structure's metamodules where they
        are (a reshape: planner.adaptive.reshape): ``supported_by`` maps each placement a
        standing metamodule holds to the placement its foot rests on (-1: the floor). A
        metamodule is kept only with its placement chosen and its support kept (it must not
        be left hanging when the one under it goes); the kept ones are ``kept_vars``."""
        m = self.model
        self.kept_vars = {p: m.new_bool_var(f"k{p}") for p in supported_by if p in self.x}
        for p, k in self.kept_vars.items():
            m.add_implication(k, self.x[p])
            q = supported_by[p]
            if q >= 0:
                if q in self.kept_vars:
                    m.add_implication(k, self.kept_vars[q])
                else:
                    m.add(k == 0)
        self.preferred = bool(self.kept_vars)
        if self.kept_vars:
            m.maximize(sum(self.kept_vars.values()))

    def solve(self, time_limit_s: float) -> CoverResult:
        from ortools.sat.python import cp_model

        t0 = time.perf_counter()
        if self.uncoverable():
            return CoverResult(status=INFEASIBLE, chosen=(), wall_s=time.perf_counter() - t0)
        for params, work in PREFER_PHASES if self.preferred else PHASES:
            left = time_limit_s - (time.perf_counter() - t0)
            if left <= 0:
                break
            solver = cp_model.CpSolver()
            solver.parameters.max_time_in_seconds = float(left)
            if work is not None:
                solver.parameters.max_deterministic_time = work
            solver.parameters.num_workers = 1
            solver.parameters.random_seed = 0
            for key, value in params.items():
                setattr(solver.parameters, key, value)
            status = solver.solve(self.model)
            if status in (cp_model.OPTIMAL, cp_model.FEASIBLE):
                chosen = tuple(p for p in self.ids.tolist() if solver.boolean_value(self.x[p]))
                return CoverResult(status=FOUND, chosen=chosen, wall_s=time.perf_counter() - t0)
            if status == cp_model.INFEASIBLE:
                return CoverResult(status=INFEASIBLE, chosen=(), wall_s=time.perf_counter() - t0)
        return CoverResult(status=TIMEOUT, chosen=(), wall_s=time.perf_counter() - t0)


PHASES: tuple[tuple[dict, float | None], ...] = (
    ({"linearization_level": 2}, 0.1),
    ({}, None),
)
"""CP-SAT runs per solve: (parameters, deterministic work budget or None for the rest of the
time). With the LP relaxation at level 2 CP-SAT proves most impossible shapes at once (a 64-cell
blob: 0.1 s instead of 4 s), but it is 2-3x slower at finding covers of big shapes, which the
default parameters do best; so a short LP run comes first. The budget is CP-SAT's deterministic
time, not wall time, so which phase answers does not depend on the machine's load."""

PREFER_PHASES: tuple[tuple[dict, float | None], ...] = (PHASES[0], ({}, 20.0))
"""The phases with an objective (CoverModel.prefer): the last one bounded too, since CP-SAT
would otherwise spend the rest of the time proving the best cover best."""


def max_partial_cover(
    n_cells: int, cand: Candidates, keep: np.ndarray, time_limit_s: float
) -> np.ndarray | None:
    """Cells left uncovered by a largest supported partial cover with the ``keep`` candidates
    (loop-free: pass a monotone_support mask), or None when the limit ran out first."""
    from ortools.sat.python import cp_model

    m = cp_model.CpModel()
    ids = np.flatnonzero(keep).tolist()
    x = {p: m.new_bool_var("") for p in ids}
    covering: list[list[int]] = [[] for _ in range(n_cells)]
    for p in ids:
        for c in cand.cell_idx[p].tolist():
            covering[c].append(p)
    for c in range(n_cells):
        if covering[c]:
            m.add_at_most_one([x[p] for p in covering[c]])
    for p in ids:
        s = int(cand.support[p])
        if s >= 0:
            m.add_bool_or([x[q] for q in covering[s]]).only_enforce_if(x[p])
    m.maximize(sum(x.values()))
    solver = cp_model.CpSolver()
    solver.parameters.max_time_in_seconds = max(0.01, float(time_limit_s))
    solver.parameters.num_workers = 1
    solver.parameters.random_seed = 0
    status = solver.solve(m)
    if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        return None
    covered = np.zeros(n_cells, dtype=bool)
    for p in ids:
        if solver.boolean_value(x[p]):
            covered[cand.cell_idx[p]] = True
    return np.flatnonzero(~covered)
