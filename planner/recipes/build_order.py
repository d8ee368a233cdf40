"""The build order of a recipe's seeds in which every seed can be approached from the floor.

A recipe's order (planner.recipes.order) guarantees support, a free fold and a way in by a flood
fill; whether a metamodule can walk to the arrival pose is known only from the seed's approach
map (planner.navigation.seeds), with the seeds before it in place. ``approach_order`` finds an order in
which every map "opens" (reaches the open floor), first by repairing the recipe's order, then,
when that fails, by taking the structure apart (``disassembly_order``). Precomputed, like the
recipe; the controllers only read the order.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from planner.navigation.seeds import MAP_MARGIN, Pose, approach_map
from planner.recipes.verify import with_arrivals

if TYPE_CHECKING:
    from planner.recipes.solver import Cell, Recipe

GROUP_MAX = 6
"""approach_order's regrouping: at most this many seeds placed anew ..."""
GROUP_LOOKUPS = 64
"""... with at most this many map look-ups for their order."""


class _OutOfBudget(Exception):
    """approach_order ran out of map look-ups."""


def opens_to_floor(
    steps: Mapping[Pose, int], lo: np.ndarray, hi: np.ndarray, seed_cells: Sequence[Cell]
) -> bool:
    """Whether an approach map reaches the open floor: it holds a floor pose outside the goal's
    box (x, y) that its breadth-first search found at its rim, beyond MAP_MARGIN cells of the
    seed (so joined to the floor beyond the map). A floor pose inside the rim need not be
    enterable from the floor: it may be reached only from the top of the structure
    (docs/assembly.md, "At scale: rooms of furniture")."""
    seed = np.asarray(seed_cells)
    rim_lo = seed.min(axis=0)[:2] - MAP_MARGIN
    rim_hi = seed.max(axis=0)[:2] + MAP_MARGIN
    for _, _, c in steps:
        if c[2] != 0 or (lo[0] <= c[0] <= hi[0] and lo[1] <= c[1] <= hi[1]):
            continue
        if not (rim_lo[0] <= c[0] <= rim_hi[0] and rim_lo[1] <= c[1] <= rim_hi[1]):
            return True
    return False


class MapCheck:
    """Whether seed k's approach map opens with a given set of seeds placed before it, and its
    fewest steps from a floor pose to an arrival; each answer computed once (maps are cached on
    disk too; ``lookups`` counts those asked here)."""

    def __init__(self, recipe: Recipe) -> None:
        self.recipe = recipe
        cells = np.array(recipe.cells)
        self.lo, self.hi = cells.min(axis=0)[:2], cells.max(axis=0)[:2]
        self.memo: dict[tuple[int, frozenset[int]], tuple[bool, int]] = {}
        self.lookups = 0
        self.boxes = [(np.min(s.cells, axis=0), np.max(s.cells, axis=0)) for s in recipe.seeds]

    def known(self, k: int, placed: Iterable[int]) -> bool:
        return (k, frozenset(placed)) in self.memo

    def _look(self, k: int, placed: Iterable[int]) -> tuple[bool, int]:
        placed = list(placed)
        key = (k, frozenset(placed))
        if key not in self.memo:
            self.lookups += 1
            seeds = self.recipe.seeds
            # earlier cells in placement order: the map's disk cache sorts them anyway
            earlier = tuple(c for i in placed for c in seeds[i].cells)
            s = seeds[k]
            steps = approach_map(self.recipe.type_name, s.cells, s.foot_face, earlier)
            floor = [d for (_, _, c), d in steps.items() if c[2] == 0]
            self.memo[key] = (
                opens_to_floor(steps, self.lo, self.hi, s.cells),
                min(floor) if floor else 10**9,
            )
        return self.memo[key]

    def opens(self, k: int, placed: Iterable[int]) -> bool:
        return self._look(k, placed)[0]

    def floor_steps(self, k: int, placed: Iterable[int]) -> int:
        """Fewest steps on seed k's map from a pose on the floor to an arrival."""
        return self._look(k, placed)[1]

    def touching(self, a: int, b: int) -> bool:
        """Seeds a and b have cells within one cell of each other (their boxes, x y z)."""
        lo_a, hi_a = self.boxes[a]
        lo_b, hi_b = self.boxes[b]
        return bool((lo_a <= hi_b + 1).all() and (lo_b <= hi_a + 1).all())


class _ForwardPass:
    """forward_order's search: the orders it has tried and its map look-ups, counted against
    ``budget`` (a repair counts as one)."""

    def __init__(self, recipe: Recipe, check: MapCheck, budget: int) -> None:
        self.seeds = recipe.seeds
        self.check = check
        self.budget = budget
        self.tried = 0
        self.stuck: set[int] = set()
        self.repaired: set[tuple[int, tuple[int, ...]]] = set()
        self.regrouped: set[int] = set()

    def opens(self, k: int, placed: list[int]) -> bool:
        if not self.check.known(k, placed):
            if self.tried >= self.budget:
                raise _OutOfBudget
            self.tried += 1
        return self.check.opens(k, placed)

    def supports(self, k: int) -> set[int]:
        seeds = self.seeds
        out = set()
        while seeds[k].support >= 0:
            k = seeds[k].support
            out.add(k)
        return out

    def run(self) -> list[int] | None:
        order: list[int] = []
        while len(order) < len(self.seeds):
            step = self.advance(order)
            if step is None:
                return None
            order = step
        return order

    def advance(self, order: list[int]) -> list[int] | None:
        """The order one step on: the first ready seed whose map opens appended, or the order
        repaired (or regrouped) around the first that is closed in; None when every ready seed
        is stuck."""
        seeds = self.seeds
        ready = [
            k
            for k in range(len(seeds))
            if k not in order and (seeds[k].support < 0 or seeds[k].support in order)
        ]
        for k in ready:
            if k in self.stuck:
                continue
            if self.opens(k, order):
                return order + [k]
            if (k, tuple(order)) in self.repaired or self.tried >= self.budget:
                # repairs that undo each other (two seeds closing each other in)
                fixed = None
                if k not in self.regrouped and self.tried < self.budget:
                    self.regrouped.add(k)
                    fixed = self.regroup(k, order)
            else:
                self.repaired.add((k, tuple(order)))
                self.tried += 1  # a repair counts as a look-up: the pass ends
                fixed = self.repair(k, order)
            if fixed is None:
                self.stuck.add(k)
                continue
            self.stuck.clear()
            return fixed
        return None

    def chain_at(self, k: int, order: list[int], pos: int) -> list[int] | None:
        """k and its supports placed at ``pos`` or later, if their maps all open placed at
        ``pos`` (in this order), else None."""
        up = self.supports(k)
        chain = [a for a in order[pos:] if a in up] + [k]
        for i, c in enumerate(chain):
            if not self.opens(c, order[:pos] + chain[:i]):
                return None
        return chain

    def repair(self, k: int, order: list[int]) -> list[int] | None:
        """k closed in: the order with k (and its supports placed since) moved to the latest
        earlier position where they all open, by a binary search; None when there is none."""
        good, bad = -1, len(order)
        while bad - good > 1:
            mid = (good + bad) // 2
            if self.chain_at(k, order, mid) is None:
                bad = mid
            else:
                good = mid
        if good < 0:
            return None
        chain = self.chain_at(k, order, good)
        assert chain is not None  # found so by the search
        return order[:good] + chain

    def group(self, k: int, order: list[int]) -> set[int] | None:
        """k and the placed seeds touching it (and those resting on them), grown until none is
        left out; None when they are more than GROUP_MAX."""
        seeds, touching = self.seeds, self.check.touching
        group = {k}
        grow = True
        while grow:
            grow = False
            for a in order:
                if a not in group and (
                    any(touching(a, b) for b in group) or seeds[a].support in group
                ):
                    group.add(a)
                    grow = True
            if len(group) > GROUP_MAX:
                return None
        return group

    def regroup(self, k: int, order: list[int]) -> list[int] | None:
        """k closed in for good (the repairs undo each other): the order with k's group placed
        anew, in an order found by a depth-first search in which every map opens, where the
        first of them stood; the seeds after them are checked again. In a room of two cube
        stools only 2 of the 24 orders of a stool's four seeds open."""
        group = self.group(k, order)
        if group is None:
            return None
        at = min([order.index(a) for a in group if a in order] + [len(order)])
        head = [a for a in order[:at] if a not in group]
        tail = [a for a in order[at:] if a not in group]
        new = self.place_anew(head, frozenset(group), set(), self.tried)
        if new is None:
            return None
        for a in tail:
            if not self.opens(a, new):
                return None
            new = new + [a]
        return new

    def place_anew(
        self, placed: list[int], left: frozenset[int], dead: set[frozenset[int]], start: int
    ) -> list[int] | None:
        """regroup's depth-first search: ``placed`` followed by the seeds ``left`` in an order
        in which every map opens, within GROUP_LOOKUPS look-ups since ``start``; ``dead`` holds
        the sets of seeds left found to have no such order."""
        if not left:
            return placed
        if left in dead or self.tried - start > GROUP_LOOKUPS:
            return None
        for m in sorted(left):
            sup = self.seeds[m].support
            if (sup < 0 or sup in placed) and self.opens(m, placed):
                found = self.place_anew(placed + [m], left - {m}, dead, start)
                if found is not None:
                    return found
        dead.add(left)
        return None


def forward_order(recipe: Recipe, check: MapCheck, budget: int) -> list[int] | None:
    """approach_order's first search: a build order (seed indices) in which every seed's map
    opens, or None.

    A forward pass in the recipe's order (every seed after its support): the lowest ready seed
    whose map opens is placed next. A ready seed whose map does not open was closed in by seeds
    placed before it (the table's top: a seed walled in on two sides by its neighbours has a
    map of 28 poses, none on the floor), so it is repaired at once: moved, with those of its
    supports placed since, to the latest earlier position where they all open (a binary search
    over positions), and the pass goes on from there (the seeds after it are checked again with
    it in place). None when no order is found within ``budget`` map look-ups."""
    try:
        return _ForwardPass(recipe, check, budget).run()
    except _OutOfBudget:
        return None


@dataclass(frozen=True)
class Disassembly:
    """disassembly_order's answer."""

    order: tuple[int, ...] | None
    """Seed indices in build order, every map open; None when none was found."""
    left: tuple[int, ...] = ()
    """When None: the seeds still in place where the search stopped ..."""
    closed: tuple[int, ...] = ()
    """... and those of them that could have gone next (nothing resting on them or over them)
    but whose maps do not open: each is closed in by its neighbours in ``left``."""
    lookups: int = 0


def disassembly_order(
    recipe: Recipe,
    budget: int | None = None,
    check: MapCheck | None = None,
    fixed: frozenset[int] = frozenset(),
) -> Disassembly:
    """A build order found by taking the finished structure apart (assembly by disassembly):
    the seed placed last is one that nothing rests on (support), that has no other seed's cell
    above one of its cells (planner.recipes.order's rule 4, bottom up) and whose map opens with all the
    others in place; take it away and repeat. Taking a seed away frees space for the others
    (and takes only its connectors), so a greedy choice seldom blocks a later one, where
    placing seeds forward can close in a seed still to come (the sofa: seeds whose last free
    side was their neighbour's, in the back and the seat).

    Of the seeds that may go, the one placed last is the easiest to reach (fewest steps on its
    map from the floor to its arrival; then the latest in the recipe's order): a seed that is
    hard to reach among all its neighbours is left in, so it is placed earlier, with fewer of
    them around (measured on the sofa: docs/assembly.md, "Recipes that can be assembled: the
    sofa"). Greedy, at most ``budget`` map look-ups (default 12 per seed + 16).

    ``fixed``: seeds that stay (a reshape's kept metamodules): never taken away, they come
    first in the order, in the recipe's."""
    seeds = recipe.seeds
    n = len(seeds)
    check = MapCheck(recipe) if check is None else check
    budget = 12 * n + 16 if budget is None else budget
    start = check.lookups
    cells = [np.asarray(s.cells) for s in seeds]
    # over[a, b]: seed b has a cell above a cell of seed a, in the same column
    over = np.zeros((n, n), dtype=bool)
    for a in range(n):
        for b in range(n):
            if a != b:
                same = (cells[a][:, None, :2] == cells[b][None, :, :2]).all(axis=2)
                over[a, b] = (same & (cells[b][None, :, 2] > cells[a][:, None, 2])).any()
    support = np.array([s.support for s in seeds])
    left = set(range(n))
    taken: list[int] = []
    # a seed that stays may overhang one that goes: that one leaves sideways
    stays = np.zeros(n, dtype=bool)
    stays[list(fixed)] = True
    while left - fixed:
        rest = np.zeros(n, dtype=bool)
        rest[list(left)] = True
        free = [
            k
            for k in sorted(left - fixed, reverse=True)
            if not (rest & (support == k)).any() and not (over[k] & rest & ~stays).any()
        ]
        good, closed = [], []
        for k in free:
            if check.lookups - start >= budget and not check.known(k, left - {k}):
                break
            (good if check.opens(k, sorted(left - {k})) else closed).append(k)
        pick = min(good, key=lambda k: (check.floor_steps(k, sorted(left - {k})), -k), default=None)
        if pick is None:
            return Disassembly(
                order=None,
                left=tuple(sorted(left)),
                closed=tuple(closed),
                lookups=check.lookups - start,
            )
        left.remove(pick)
        taken.append(pick)
    order = tuple(sorted(fixed)) + tuple(taken[::-1])
    return Disassembly(order=order, left=(), closed=(), lookups=check.lookups - start)


def reordered(recipe: Recipe, order: Sequence[int]) -> Recipe:
    """The recipe with its seeds in ``order`` (old indices), renumbered, each arrival one that
    is valid in the new order (planner.recipes.verify.with_arrivals: a recipe file written from it
    passes the import check)."""
    seeds = recipe.seeds
    if list(order) == list(range(len(seeds))):
        return recipe
    new = {old: i for i, old in enumerate(order)}
    renumbered = tuple(
        dataclasses.replace(
            seeds[old], order=i, support=new[seeds[old].support] if seeds[old].support >= 0 else -1
        )
        for i, old in enumerate(order)
    )
    return dataclasses.replace(recipe, seeds=with_arrivals(recipe.type_name, renumbered))


def approach_order(recipe: Recipe, budget: int | None = None) -> Recipe:
    """The recipe with its seeds reordered, if needed, so that each seed's approach map (with
    the seeds before it in place) reaches the open floor: the recipe's order repaired
    (forward_order), else an order found by disassembly (disassembly_order), each within
    ``budget`` map look-ups (default 12 per seed + 16). The recipe unchanged when its order
    already works or neither finds one."""
    order = search_order(recipe, MapCheck(recipe), budget).order
    return recipe if order is None else reordered(recipe, order)


class OrderSearch(NamedTuple):
    """search_order's answer."""

    order: Sequence[int] | None
    """Seed indices in build order, every map open; None when none was found."""
    stuck: Disassembly
    """When the forward pass failed, the disassembly's answer (where it stuck)."""


def search_order(recipe: Recipe, check: MapCheck, budget: int | None = None) -> OrderSearch:
    """approach_order's order and, when the forward pass failed, the disassembly's answer
    (where it stuck, for planner.recipes.for_assembly)."""
    budget = 12 * len(recipe.seeds) + 16 if budget is None else budget
    order = forward_order(recipe, check, budget)
    if order is not None:
        return OrderSearch(order=order, stuck=Disassembly(order=tuple(order)))
    stuck = disassembly_order(recipe, budget, check)
    return OrderSearch(order=stuck.order, stuck=stuck)
