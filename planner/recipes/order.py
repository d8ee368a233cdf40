"""Order the seeds of a cover so that every stage is supported and every seed can be folded into.

Rules for seed s to be placed next (the placed set P grows one seed at a time):

1. support: s's foot rests on the floor or on a cell of a seed in P (so every stage is connected
   to the floor through feet);
2. fold-in: s has an arrival (planner.recipes.arrivals) whose head rests on the floor or on P and whose
   pose and a -> b collision cloud miss P;
3. way in: that arrival pose lies in free space connected to the open space around the structure
   (a flood fill over the free cells of the structure's bounding box grown by a margin, from the
   box's sides and top). This is cheap and guarantees only that the pose is not sealed in a
   cavity; the walk there is the reconfiguration controller's job;
4. bottom up: no placed seed has a cell above one of s's cells in the same column (x, y). A
   seed under an overhang is reached only through a tunnel one cell high, so it can pass the
   flood fill of rule 3 and still have no approach from the floor (docs/assembly.md, "At
   scale: rooms of furniture").

Placing a seed gives others support and heads a place to rest, but it can only take arrivals and
ways in away. So the search is depth first and prefers the seed whose cells seal no other seed
(take away all its remaining arrivals), then the seed with the fewest arrivals left, then the
lowest index; it backtracks as soon as some unplaced seed has no arrival left, and is bounded by
a node budget and the deadline.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from planner.recipes.arrivals import Arrivals
from planner.recipes.wayin import OpenSpace, WayIn


@dataclass(frozen=True)
class OrderResult:
    order: tuple[int, ...]
    """Seed indices in build order (empty when no order was found)."""
    arrival: tuple[int, ...]
    """Arrival configuration chosen for each seed of ``order``."""
    stuck: tuple[int, ...]
    """When no order was found: seeds left unplaced at the deepest point of the search."""
    timed_out: bool


class _ArrivalTable:
    """Every arrival of every seed in flat arrays, with a count of placed cells blocking each."""

    def __init__(self, n_cells: int, arrivals: list[Arrivals]) -> None:
        sizes = np.array([len(a.config) for a in arrivals], dtype=np.int64)
        self.base = np.concatenate([[0], np.cumsum(sizes)])
        self.seed_of = np.repeat(np.arange(len(arrivals)), sizes)
        self.need = np.concatenate([a.need_cell for a in arrivals] + [np.empty(0, np.int64)])
        flat_ids = [
            np.repeat(self.base[s] + np.arange(len(a.config)), np.diff(a.block_ptr))
            for s, a in enumerate(arrivals)
        ]
        ids = np.concatenate(flat_ids + [np.empty(0, np.int64)])
        cells = np.concatenate([a.block_idx for a in arrivals] + [np.empty(0, np.int64)])
        order = np.argsort(cells, kind="stable")
        self.hit_ids = ids[order]
        self.hit_ptr = np.searchsorted(cells[order], np.arange(n_cells + 1))
        self.count = np.zeros(len(self.seed_of), dtype=np.int64)

    def hits(self, cell: int) -> np.ndarray:
        """Flat ids of the arrivals that need ``cell`` free."""
        return self.hit_ids[self.hit_ptr[cell] : self.hit_ptr[cell + 1]]


def order_seeds(
    cells: np.ndarray,
    seed_cells: np.ndarray,
    support: np.ndarray,
    arrivals: list[Arrivals],
    deadline: float,
    max_nodes: int | None = None,
) -> OrderResult:
    """A build order of the seeds (``seed_cells`` (S, 4) cell indices, ``support`` (S,) cell
    index or -1 for the floor), or the seeds it got stuck on."""
    search = _OrderSearch(cells, seed_cells, support, arrivals, deadline, max_nodes)
    if search.dfs():
        return OrderResult(
            order=tuple(search.done), arrival=tuple(search.chosen), stuck=(), timed_out=False
        )
    return OrderResult(order=(), arrival=(), stuck=search.best_stuck[1], timed_out=search.timed_out)


def _overhangs(cells: np.ndarray, seed_cells: np.ndarray) -> np.ndarray:
    """over[s, t]: seed t has a cell above a cell of seed s in the same column (rule 4)."""
    n_seeds = len(seed_cells)
    v = np.asarray(cells, dtype=np.int64)
    over = np.zeros((n_seeds, n_seeds), dtype=bool)
    for s_i, row in enumerate(seed_cells.tolist()):
        for t_i, other in enumerate(seed_cells.tolist()):
            if s_i != t_i:
                a, b = v[row], v[other]
                same = (a[:, None, :2] == b[None, :, :2]).all(axis=2)
                over[s_i, t_i] = (same & (b[None, :, 2] > a[:, None, 2])).any()
    return over


class _OrderSearch:
    """order_seeds' depth-first search: the seeds placed so far (``done``, with the arrival
    ``chosen`` for each), the cells they hold and the deepest dead end seen."""

    def __init__(
        self,
        cells: np.ndarray,
        seed_cells: np.ndarray,
        support: np.ndarray,
        arrivals: list[Arrivals],
        deadline: float,
        max_nodes: int | None,
    ) -> None:
        n_seeds = self.n_seeds = len(seed_cells)
        n_cells = self.n_cells = len(cells)
        self.seed_cells = seed_cells
        self.arrivals = arrivals
        self.deadline = deadline
        owner = np.full(n_cells, -1, dtype=np.int64)
        for s, row in enumerate(seed_cells):
            owner[row] = s
        self.parent = np.array(
            [owner[c] if c >= 0 else -1 for c in support.tolist()], dtype=np.int64
        )
        self.over = _overhangs(cells, seed_cells)
        self.space = OpenSpace(np.asarray(cells, dtype=np.int64))
        self.table = table = _ArrivalTable(n_cells, arrivals)
        self.seed_hits = [
            np.concatenate([table.hits(c) for c in row]) for row in seed_cells.tolist()
        ]
        self.max_nodes = max_nodes if max_nodes is not None else 20 * n_seeds + 50
        self.placed = np.zeros(n_cells + 1, dtype=bool)
        self.placed[-1] = True  # need == -1 (the floor) always holds
        self.done_seed = np.zeros(n_seeds + 1, dtype=bool)
        self.done_seed[-1] = True  # parent == -1 (the floor) is always there
        self.best_stuck: tuple[int, tuple[int, ...]] = (n_seeds + 1, tuple(range(n_seeds)))
        """The deepest dead end seen: (seeds left, the seeds that could not go on there)."""
        self.nodes = 0
        self.timed_out = False
        self.done: list[int] = []
        self.chosen: list[int] = []

    def place(self, s: int, sign: int) -> None:
        table = self.table
        for c in self.seed_cells[s].tolist():
            table.count[table.hits(c)] += sign
        self.placed[self.seed_cells[s]] = sign > 0
        self.done_seed[s] = sign > 0

    def note_stuck(self, rest: np.ndarray, stuck: np.ndarray) -> None:
        """A dead end with the seeds ``rest`` left, ``stuck`` of them unable to go on."""
        if int(rest.sum()) < self.best_stuck[0]:
            self.best_stuck = (int(rest.sum()), tuple(np.flatnonzero(stuck).tolist()))

    def ranked(
        self,
        ready_ids: np.ndarray,
        rest: np.ndarray,
        alive: np.ndarray,
        n_alive: np.ndarray,
        n_valid: np.ndarray,
    ) -> list[int]:
        """The ready seeds, those that seal fewest others first, then those with the fewest
        arrivals left, then by index."""
        table, n_seeds = self.table, self.n_seeds
        ready = []
        for s in ready_ids.tolist():
            # seeds whose every remaining arrival needs one of s's cells free: s would seal them
            h = self.seed_hits[s]
            h = h[alive[h]]
            per_q = np.bincount(table.seed_of[h], minlength=n_seeds)
            sealed = rest & ((per_q == n_alive) | self.over[:, s])
            sealed[s] = False
            ready.append((int(sealed.sum()), int(n_valid[s]), s))
        ready.sort()
        return [s for _, _, s in ready]

    def way(self, s: int, valid: np.ndarray, way_in: WayIn) -> int | None:
        """The first of seed s's valid arrivals whose pose has a way in, or None."""
        lo, hi = self.table.base[s], self.table.base[s + 1]
        return next(
            (
                int(i)
                for i in np.flatnonzero(valid[lo:hi])
                if way_in.reachable(self.arrivals[s].cells[i])
            ),
            None,
        )

    def dfs(self) -> bool:
        n_seeds, table = self.n_seeds, self.table
        if len(self.done) == n_seeds:
            return True
        self.nodes += 1
        if self.nodes > self.max_nodes or time.perf_counter() > self.deadline:
            self.timed_out = time.perf_counter() > self.deadline
            return False
        rest = ~self.done_seed[:n_seeds]
        alive = table.count == 0
        n_alive = np.bincount(table.seed_of, weights=alive, minlength=n_seeds)
        overhung = (self.over & self.done_seed[:n_seeds][None, :]).any(axis=1)
        dead = rest & ((n_alive == 0) | overhung)
        if dead.any():
            self.note_stuck(rest, dead)
            return False
        valid = alive & self.placed[table.need]
        n_valid = np.bincount(table.seed_of, weights=valid, minlength=n_seeds)
        ready_ids = np.flatnonzero(rest & self.done_seed[self.parent] & (n_valid > 0))
        if not len(ready_ids):
            self.note_stuck(rest, rest)
            return False
        ready = self.ranked(ready_ids, rest, alive, n_alive, n_valid)
        way_in = WayIn(self.space, self.placed[: self.n_cells])
        for s in ready:
            way = self.way(s, valid, way_in)
            if way is None:
                continue
            self.done.append(s)
            self.chosen.append(self.arrivals[s].config[way])
            self.place(s, +1)
            if self.dfs():
                return True
            self.place(s, -1)
            self.done.pop()
            self.chosen.pop()
            if self.nodes > self.max_nodes or self.timed_out:
                return False
        return False
