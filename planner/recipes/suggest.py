"""Fix suggestions for a shape no type can build: the fewest cells to add or remove after which a
type can.

One CP-SAT model per type over the shape and a ring of empty cells around it: a boolean per
candidate placement (planner.recipes.placements) inside that set, one per shape cell
("removed") and one per ring cell ("added"). A shape cell is covered by exactly one chosen
placement or removed; a ring cell is covered exactly when added; a chosen placement's foot rests
on the floor or on a cell that stays; the cells left are a multiple of 4. Each size of edit is a
feasibility search of its own, smallest first. The model knows nothing of build order, so its
answer is checked with solve_recipe on the edited shape; an edit set that fails is forbidden and
the model solved again, until one passes, the model has no answer within the size, or the time
is up.

The cheaper edits are searched first, in stages: removals only (no ring: a model of the shape's
own placements, built in milliseconds, whose size 0 also tells at once whether the shape as it
is has a cover at all), then added cells one face step from the shape, then two. A later stage
looks only for an edit smaller than the best so far, and is not started when its model would
not be built in the time left. The smallest passing edit over all types and stages is the
suggestion.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from ortools.sat.python import cp_model

from planner.geometry.metamodule import TYPE_NAMES
from planner.recipes.cover import NEIGHBOURS
from planner.recipes.errors import RecipeError, normalize_cells
from planner.recipes.placements import CellIndex, candidates, placement_catalogue
from planner.recipes.solver import Recipe, _solve, check_shape

Cell = tuple[int, int, int]

TURN_S = 0.25
"""Search time a type gets in its first turn (s); doubled each round."""


@dataclass(frozen=True)
class Suggestion:
    """Edits after which ``type_name`` builds the shape, and that recipe."""

    type_name: str
    add: tuple[Cell, ...]
    remove: tuple[Cell, ...]
    recipe: Recipe

    @property
    def size(self) -> int:
        return len(self.add) + len(self.remove)

    def as_json(self) -> dict:
        return {
            "type": self.type_name,
            "add": [list(c) for c in self.add],
            "remove": [list(c) for c in self.remove],
        }


def ring_cells(shape: np.ndarray, ring: int) -> np.ndarray:
    """Empty cells within ``ring`` face steps of ``shape``, none below the floor."""
    have = {tuple(int(v) for v in c) for c in shape}
    frontier = set(have)
    out: set[Cell] = set()
    for _ in range(ring):
        nxt: set[Cell] = set()
        for c in frontier:
            for d in NEIGHBOURS:
                n = (c[0] + int(d[0]), c[1] + int(d[1]), c[2] + int(d[2]))
                if n[2] >= 0 and n not in have and n not in out:
                    nxt.add(n)
        out |= nxt
        frontier = nxt
    return np.array(sorted(out), dtype=np.int64).reshape(-1, 3)


class _EditModel:
    """The edit model of one type over the shape and ``ring`` (possibly empty: removals only);
    ``next()`` gives the next smallest edit set not forbidden."""

    def __init__(
        self, shape: np.ndarray, ring: np.ndarray, type_name: str, max_edits: int, least: int
    ) -> None:
        self.shape, self.ring = shape, ring
        every = np.vstack([shape, ring]) if len(ring) else shape
        n_shape = len(shape)
        cand = candidates(every, type_name, CellIndex(every))
        # a placement of added cells alone is never needed by a smallest edit that keeps the
        # shape (and would make the model many times larger)
        near = (cand.cell_idx < n_shape).any(axis=1)
        cell_idx, support = cand.cell_idx[near], cand.support[near]
        m = cp_model.CpModel()
        x = [m.new_bool_var(f"p{i}") for i in range(len(cell_idx))]
        self.edit = [m.new_bool_var(f"e{c}") for c in range(len(every))]
        covering: list[list[int]] = [[] for _ in every]
        for p, cells in enumerate(cell_idx.tolist()):
            for c in cells:
                covering[c].append(p)
        # exactly-one and implication constraints, not linear sums: the model builds several
        # times faster and presolve reads them directly
        for c, ps in enumerate(covering):
            lits = [x[p] for p in ps]
            if c < n_shape:
                m.add_exactly_one([*lits, self.edit[c]])  # covered, or removed
            else:
                m.add_exactly_one([*lits, ~self.edit[c]])  # covered exactly when added
        for p, s in enumerate(support.tolist()):
            if s >= 0:  # the foot rests on a cell that stays (a shape cell kept, a ring cell added)
                m.add_implication(x[p], ~self.edit[s] if s < n_shape else self.edit[s])
        # the edited shape has a multiple of 4 cells: said outright, it prunes far more
        groups = m.new_int_var(0, (len(every) + 3) // 4, "metamodules")
        m.add(n_shape - sum(self.edit[:n_shape]) + sum(self.edit[n_shape:]) == 4 * groups)
        self.size = m.new_int_var(0, max_edits, "edits")
        m.add(sum(self.edit) == self.size)
        self.model = m
        self.every = every
        self.max_edits = max_edits
        self.at_least = least
        """No edit set smaller than this is left (each smaller size was proved to have none)."""
        self.n_shape = n_shape
        self.adds = len(ring) > 0

    def _possible(self, size: int) -> bool:
        """Whether ``size`` edits can leave a multiple of 4 cells: removing r and adding
        size - r leaves n + size - 2r, so n + size must be even, and with removals only,
        n - size a multiple of 4."""
        if self.adds:
            return (self.n_shape + size) % 2 == 0
        return (self.n_shape - size) % 4 == 0 and size < self.n_shape

    def next(self, deadline: float) -> list[int] | None:
        """The next edit set, smallest size first (each size a feasibility search: proving the
        optimum of the whole model at once is slow), or None when none is left or time is up."""
        while self.at_least <= self.max_edits:
            if not self._possible(self.at_least):
                self.at_least += 1
                continue
            left = deadline - time.perf_counter()
            if left <= 0:
                return None
            solver = cp_model.CpSolver()
            solver.parameters.max_time_in_seconds = max(0.05, left)
            solver.parameters.num_workers = 1
            solver.parameters.random_seed = 0
            # the size fixed in the model itself (assumptions would turn presolve off)
            domain = self.model.proto.variables[self.size.index].domain
            domain[0] = domain[1] = self.at_least
            status = solver.solve(self.model)
            if status in (cp_model.OPTIMAL, cp_model.FEASIBLE):
                return [c for c, e in enumerate(self.edit) if solver.value(e)]
            if status != cp_model.INFEASIBLE:
                return None  # out of time on this size: tried again, longer, next turn
            self.at_least += 1
        return None

    def forbid(self, edits: list[int]) -> None:
        if edits:
            self.model.add(sum(self.edit[c] for c in edits) <= len(edits) - 1)
        else:
            self.model.add(sum(self.edit) >= 1)

    def edited(self, edits: list[int]) -> tuple[list[Cell], list[Cell], list[Cell]]:
        """(cells of the edited shape, cells added, cells removed)."""
        n = len(self.shape)
        removed = {c for c in edits if c < n}
        add = [_cell(self.every[c]) for c in edits if c >= n]
        remove = [_cell(self.every[c]) for c in sorted(removed)]
        kept = [_cell(v) for c, v in enumerate(self.shape) if c not in removed]
        return kept + add, sorted(add), sorted(remove)


def _cell(v) -> Cell:
    return (int(v[0]), int(v[1]), int(v[2]))


def _recipe(cells: list[Cell], type_name: str, limit_s: float, name: str) -> Recipe | None:
    """The edited shape's recipe, or None; solve_recipe without its explanation of a failure
    (which tries the other types, seconds each)."""
    try:
        v = check_shape(cells)
    except RecipeError:
        return None
    t0 = time.perf_counter()
    return _solve(v, type_name, t0 + limit_s, name, t0).recipe


def suggest_fix(
    cells, time_limit_s: float = 10.0, max_edits: int = 6, ring: int = 2, name: str = "design"
) -> Suggestion | None:
    """The smallest edit (cells to add and to remove, at most ``max_edits``, added cells within
    ``ring`` steps of the shape) after which a type builds ``cells``, with that type's recipe;
    no edit when a type builds it as it is; None when none was found within the time.
    Raises RecipeError("invalid") for input that is not a voxel set."""
    if not 1 <= max_edits <= 32:
        raise ValueError(f"max_edits must be 1..32, got {max_edits}")
    if not 1 <= ring <= 4:
        raise ValueError(f"ring must be 1..4, got {ring}")
    shape = normalize_cells(cells)
    # a margin for the last recipe check, which may run a little past its own limit
    deadline = time.perf_counter() + 0.95 * float(time_limit_s)
    for t in TYPE_NAMES:  # once per process, and not part of any model's build time below
        placement_catalogue(t)
    best: Suggestion | None = None
    # the cheaper edits first: removals only (a small model, and the shape as it is at size 0),
    # then added cells next to the shape, then farther; each later stage looks only for an
    # edit smaller than the best so far
    rings = [np.empty((0, 3), dtype=np.int64)] + [ring_cells(shape, r) for r in range(1, ring + 1)]
    r, again = 0, True
    while r < len(rings):
        most = max_edits if best is None else best.size - 1
        left = deadline - time.perf_counter()
        if left <= 0 or (most < 1 and r > 0):
            break
        # a stage may not take all that is left while a later one can still be built and
        # searched in what it leaves
        share = (0.35 if best is None else 0.5) if _fits(shape, rings[r + 1 :], left) else 1.0
        found = _search(
            shape, rings[r], most, min(deadline, time.perf_counter() + share * left), name
        )
        if found is not None:
            best = found
            if best.size == 0:
                break
        elif (
            share < 1.0
            and again
            and not _fits(shape, rings[r + 1 :], deadline - time.perf_counter())
        ):
            again = False  # no later stage fits in what is left after all: this one gets it
            continue
        r += 1
    return best


def _fits(shape: np.ndarray, rings: list[np.ndarray], left: float) -> bool:
    """Whether the models of one of these stages could be built and searched in ``left``."""
    return any(_BUILD.estimate(len(shape) + len(a)) * 4 * 2 < left for a in rings)


class _BuildTime:
    """How long an edit model takes to build, from the last one built: the candidates, and so
    the model, grow faster than the cells (measured here, loaded: 84 and 184 cells, 0.4-0.6 s
    and 1.2-1.8 s a type)."""

    def __init__(self) -> None:
        self.cells, self.seconds = 100, 0.15

    def estimate(self, cells: int) -> float:
        return self.seconds * (cells / self.cells) ** 2

    def measured(self, cells: int, seconds: float) -> None:
        self.cells, self.seconds = max(cells, 1), seconds


_BUILD = _BuildTime()


def _search(
    shape: np.ndarray, around: np.ndarray, most: int, deadline: float, name: str
) -> Suggestion | None:
    """The smallest edit of at most ``most`` cells found by the types' edit models over
    ``shape`` and the cells ``around`` it (none: removals, and no edit, only)."""
    least = 0 if len(around) == 0 else 1
    models: dict[str, _EditModel] = {}
    best: Suggestion | None = None
    live = list(TYPE_NAMES)
    turn = TURN_S
    while live and time.perf_counter() < deadline:
        turn *= 2  # each round gives every type twice the time of the last
        for t in list(live):
            if t not in models:  # built on its first turn: a model over a wide ring takes a while
                t0 = time.perf_counter()
                if t0 + 1.5 * _BUILD.estimate(len(shape) + len(around)) >= deadline:
                    live.remove(t)  # it would not be built in time, let alone searched
                    continue
                models[t] = _EditModel(shape, around, t, most, least)
                _BUILD.measured(len(shape) + len(around), time.perf_counter() - t0)
            model = models[t]
            if best is not None and model.at_least >= best.size:
                live.remove(t)  # nothing smaller than the best from this type
                continue
            # a short turn each, round the types, so one hard type does not take all the time
            edits = model.next(min(deadline, time.perf_counter() + turn))
            if edits is None:
                if model.at_least > model.max_edits:
                    live.remove(t)
                continue
            model.at_least = len(edits)  # the same size again next turn: it may have others
            if best is not None and len(edits) >= best.size:
                live.remove(t)
                continue
            new_cells, add, remove = model.edited(edits)
            left = deadline - time.perf_counter()
            recipe = _recipe(new_cells, t, min(max(left, 0.2), 1.0), name)
            if recipe is None:
                model.forbid(edits)
                continue
            best = Suggestion(t, tuple(add), tuple(remove), recipe)
            live.remove(t)
    return best


__all__ = ["Suggestion", "ring_cells", "suggest_fix"]
