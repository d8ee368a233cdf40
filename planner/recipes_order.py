"""Order the seeds of a cover so that every stage is supported and every seed can be folded into.

Rules for seed s to be placed next (the placed set P grows one seed at a time):

1. support: s's foot rests on the floor or on a cell of a seed in P (so every stage is connected
   to the floor through feet);
2. fold-in: s has an arrival (recipes_arrivals) whose head rests on the floor or on P and whose
   pose and a -> b collision cloud miss P;
3. way in: that arrival pose lies in free space connected to the open space around the structure
   (a flood fill over the free cells of the structure's bounding box grown by a margin, from the
   box's sides and top). This is cheap and guarantees only that the pose is not sealed in a
   cavity; the walk there is the reconfiguration controller's job.

Placing a seed never helps rule 3 and only hurts rule 2's "miss P" part, so the search is a
depth-first search that prefers the seed whose placement seals no other seed's last arrivals and
that has the fewest arrivals left itself, and it backtracks when some unplaced seed has no
arrival left. It is bounded by a deadline.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from planner.recipes_arrivals import Arrivals, bits

MARGIN = 4
"""Free space kept around the structure's bounding box for the way-in flood fill."""


@dataclass(frozen=True)
class OrderResult:
    order: tuple[int, ...]
    """Seed indices in build order (empty when no order was found)."""
    arrival: tuple[int, ...]
    """Arrival configuration chosen for each seed of ``order``."""
    stuck: tuple[int, ...]
    """When no order was found: seeds left unplaced at the deepest point of the search."""
    timed_out: bool


class OpenSpace:
    """Flood fill of the free cells reachable from outside the structure's box."""

    def __init__(self, cells: np.ndarray) -> None:
        self.origin = cells.min(axis=0) - MARGIN
        self.origin[2] = 0  # nothing below the floor
        dims = cells.max(axis=0) - self.origin + MARGIN + 1
        self.shape = tuple(int(d) for d in dims)
        self.local = cells - self.origin

    def solid(self, placed: np.ndarray) -> np.ndarray:
        """Bool grid of the placed cells."""
        grid = np.zeros(self.shape, dtype=bool)
        lp = self.local[placed]
        grid[lp[:, 0], lp[:, 1], lp[:, 2]] = True
        return grid

    def open_cells(self, solid: np.ndarray) -> np.ndarray:
        """Bool grid: free cells connected to the box's sides or top."""
        free = ~solid
        reach = np.zeros_like(free)
        reach[0], reach[-1], reach[:, 0], reach[:, -1], reach[:, :, -1] = (True,) * 5
        reach &= free
        while True:
            grown = reach.copy()
            grown[1:] |= reach[:-1]
            grown[:-1] |= reach[1:]
            grown[:, 1:] |= reach[:, :-1]
            grown[:, :-1] |= reach[:, 1:]
            grown[:, :, 1:] |= reach[:, :, :-1]
            grown[:, :, :-1] |= reach[:, :, 1:]
            grown &= free
            if (grown == reach).all():
                return reach
            reach = grown


class WayIn:
    """The way-in test for one stage, with the flood fill done only when it is needed."""

    def __init__(self, space: OpenSpace, placed: np.ndarray) -> None:
        self.space = space
        self.solid = space.solid(placed)
        self._open: np.ndarray | None = None

    def reachable(self, pose: np.ndarray) -> bool:
        """Whether the free cells ``pose`` (4, 3) touch the open space around the structure."""
        loc = pose - self.space.origin
        inside = ((loc >= 0) & (loc < self.space.shape)).all(axis=1)
        if not inside.all():
            return True  # outside the box is open space
        for i, j, k in loc.tolist():
            if not self.solid[i, j, k:].any():
                return True  # nothing above it: open to the top of the box
        if self._open is None:
            self._open = self.space.open_cells(self.solid)
        return bool(self._open[loc[:, 0], loc[:, 1], loc[:, 2]].any())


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
    n_seeds = len(seed_cells)
    owner = np.full(len(cells), -1, dtype=np.int64)
    for s, row in enumerate(seed_cells):
        owner[row] = s
    parent = [int(owner[c]) if c >= 0 else -1 for c in support.tolist()]
    masks = [bits(row) for row in seed_cells.tolist()]
    space = OpenSpace(np.asarray(cells, dtype=np.int64))
    max_nodes = max_nodes if max_nodes is not None else 20 * n_seeds + 50
    # the deepest dead end seen: (seeds left, the seeds that could not go on there)
    best_stuck: list[tuple[int, tuple[int, ...]]] = [(n_seeds + 1, tuple(range(n_seeds)))]
    nodes = [0]
    timed_out = [False]

    def alive(s: int, placed_mask: int) -> list[int]:
        arr = arrivals[s]
        return [i for i, b in enumerate(arr.blocked) if not b & placed_mask]

    def dfs(done: list[int], chosen: list[int], placed_mask: int, placed: np.ndarray):
        if len(done) == n_seeds:
            return True
        nodes[0] += 1
        if nodes[0] > max_nodes or time.perf_counter() > deadline:
            timed_out[0] = time.perf_counter() > deadline
            return False
        done_set = set(done)
        rest = [s for s in range(n_seeds) if s not in done_set]
        live = {s: alive(s, placed_mask) for s in rest}
        if any(not v for v in live.values()):
            if len(rest) < best_stuck[0][0]:
                best_stuck[0] = (len(rest), tuple(s for s in rest if not live[s]))
            return False
        # cells every remaining arrival of q needs free: placing over them seals q
        inter = {}
        for q in rest:
            m = -1
            for i in live[q]:
                m &= arrivals[q].blocked[i]
            inter[q] = m
        ready = []
        for s in rest:
            if parent[s] >= 0 and parent[s] not in done_set:
                continue
            valid = [i for i in live[s] if arrivals[s].need[i] & placed_mask == arrivals[s].need[i]]
            if not valid:
                continue
            kills = sum(1 for q in rest if q != s and inter[q] & masks[s])
            ready.append((kills, len(valid), s, valid))
        if not ready:
            if len(rest) < best_stuck[0][0]:
                best_stuck[0] = (len(rest), tuple(rest))
            return False
        ready.sort(key=lambda t: t[:3])
        way_in = WayIn(space, placed)
        for _, _, s, valid in ready:
            way = next((i for i in valid if way_in.reachable(arrivals[s].cells[i])), None)
            if way is None:
                continue
            done.append(s)
            chosen.append(arrivals[s].config[way])
            placed[seed_cells[s]] = True
            if dfs(done, chosen, placed_mask | masks[s], placed):
                return True
            placed[seed_cells[s]] = False
            done.pop()
            chosen.pop()
            if nodes[0] > max_nodes or timed_out[0]:
                return False
        return False

    done: list[int] = []
    chosen: list[int] = []
    placed = np.zeros(len(cells), dtype=bool)
    if dfs(done, chosen, 0, placed):
        return OrderResult(tuple(done), tuple(chosen), (), False)
    return OrderResult((), (), best_stuck[0][1], timed_out[0])
