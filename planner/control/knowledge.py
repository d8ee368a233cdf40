"""What one metamodule knows when it decides: itself, the environment as it sees it, what it
heard, and the recipe's seeds with their approach maps. Every part of the controller reads and
updates this one object (docs/assembly.md, "What the controller does")."""

from __future__ import annotations

import contextlib
import functools
from collections.abc import Iterator
from typing import TYPE_CHECKING

import numpy as np

from planner.control.cells import (
    DeadEnd,
    Pose,
    as_cell,
    cell_distance,
    cell_tuples,
    pose_config,
    pose_of,
)
from planner.control.hearing import Hearing
from planner.control.messages import Cell
from planner.control.params import ControllerParams
from planner.control.roles import Plan
from planner.navigation.moves import MetamoduleState
from planner.navigation.occupancy import OccupancyGrid
from planner.navigation.seeds import MAP_MARGIN, approach_map, approach_states, foldable_poses

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe, Seed


@functools.lru_cache(maxsize=16)
def seed_cells(recipe: Recipe) -> tuple[np.ndarray, np.ndarray]:
    """The cells of every seed of ``recipe`` and the order of the seed each belongs to (read
    only, shared by every metamodule of a run)."""
    cells = np.array([c for s in recipe.seeds for c in s.cells], dtype=np.int64).reshape(-1, 3)
    owner = np.repeat(
        np.array([s.order for s in recipe.seeds], dtype=np.int64),
        [len(s.cells) for s in recipe.seeds],
    )
    cells.setflags(write=False)
    owner.setflags(write=False)
    return cells, owner


class SeedMaps:
    """The recipe's seeds and what is computed from them alone, per seed order: the cells of
    the seeds before it, its approach map, and the arrival poses it can be folded from. With the
    fault watch's ``dead`` (metamodules presumed dead, and their cells) and ``felt`` (cells a
    bump found taken, by one perhaps never heard), those near a seed are obstacles of its
    maps: a map searched round a dead one, not through it."""

    def __init__(
        self,
        recipe: Recipe,
        dead: dict[int, np.ndarray] | None = None,
        felt: dict[Cell, float] | None = None,
    ) -> None:
        self.recipe = recipe
        self.cells, self.owner = seed_cells(recipe)
        """(M, 3) int64: every seed's cells, seed after seed; (M,): the seed order of each."""
        self._earlier: dict[int, tuple[Cell, ...]] = {}
        self._others: dict[int, np.ndarray] = {}
        self._dead = {} if dead is None else dead
        self._felt = {} if felt is None else felt
        self._blocked: dict[tuple, tuple[Cell, ...]] = {}

    def blocked(self, order: int) -> tuple[Cell, ...]:
        """The dead metamodules' and the felt cells within the reach of seed ``order``'s maps."""
        if not self._dead and not self._felt:
            return ()
        dead = tuple(sorted((who, len(cells)) for who, cells in self._dead.items()))
        key = (order, dead, tuple(sorted(self._felt)))
        if key not in self._blocked:
            if len(self._blocked) > 256:
                self._blocked.clear()
            seed = np.asarray(self.seed(order).cells, dtype=np.int64)
            lo = seed.min(axis=0) - (MAP_MARGIN + 4)
            hi = seed.max(axis=0) + (MAP_MARGIN + 4)
            parts = [c.reshape(-1, 3) for c in self._dead.values()]
            parts.append(np.array(list(self._felt), dtype=np.int64).reshape(-1, 3))
            cells = np.concatenate(parts)
            near = cells[((cells >= lo) & (cells <= hi)).all(axis=1)]
            self._blocked[key] = tuple(sorted(set(cell_tuples(near))))
        return self._blocked[key]

    def seed(self, order: int) -> Seed:
        return self.recipe.seeds[order]

    def earlier_cells(self, order: int) -> tuple[Cell, ...]:
        """Cells of the seeds before seed ``order`` in the recipe (the key of its maps)."""
        if order not in self._earlier:
            seeds, groups = self.recipe.seeds, self.recipe.groups
            # a room's pieces are built each on its own: a map knows its own piece's seeds
            self._earlier[order] = tuple(
                c
                for s in seeds[:order]
                if not groups or groups[s.order] == groups[order]
                for c in s.cells
            )
        return self._earlier[order]

    def other_pieces_cells(self, order: int) -> np.ndarray:
        """(M, 3) cells of every seed of the other pieces of a room than seed ``order``'s
        (empty for one piece): the furniture the walk to the seed goes round, built or not."""
        groups = self.recipe.groups
        if not groups:
            return np.zeros((0, 3), dtype=np.int64)
        group = groups[order]
        if group not in self._others:
            self._others[group] = self.cells[np.asarray(groups)[self.owner] != group]
        return self._others[group]

    def approach_map(self, order: int) -> dict[Pose, int]:
        """Pose -> fewest feasible steps to an arrival on seed ``order`` (0: an arrival)."""
        seed = self.seed(order)
        return approach_map(
            self.recipe.type_name,
            seed.cells,
            seed.foot_face,
            self.earlier_cells(order),
            self.blocked(order),
        )

    def map_configs(self, order: int) -> dict[Pose, tuple[int, ...]]:
        """Pose -> the configurations the approach map of seed ``order`` holds there."""
        seed = self.seed(order)
        return approach_states(
            self.recipe.type_name,
            seed.cells,
            seed.foot_face,
            self.earlier_cells(order),
            self.blocked(order),
        )[1]

    def poses(self, order: int) -> dict[tuple[int, int], tuple]:
        """(fixed end, orientation) of an arrival pose on seed ``order``'s connector -> the
        configurations there from which it can be folded into."""
        seed = self.seed(order)
        return foldable_poses(
            self.recipe.type_name,
            seed.cells,
            seed.foot_face,
            self.earlier_cells(order),
            self.blocked(order),
        )


class Knowledge:
    """One metamodule's state of knowledge, shared by the parts of its controller."""

    def __init__(
        self,
        mm_id: int,
        state: MetamoduleState,
        recipe: Recipe,
        static: OccupancyGrid,
        rng: np.random.Generator,
        params: ControllerParams,
        plan: Plan | None = None,
    ) -> None:
        self.id = mm_id
        self.state = state
        self.params = params
        self.rng = rng
        self.view = OccupancyGrid(tuple(static.lo), tuple(static.shape))
        """The static environment, the filled seeds, and during a decision the cells of the
        neighbours and their reservations (``blocking``)."""
        self.view.count[:] = static.count
        self.view.dockable[:] = static.dockable
        self.view.floor[:] = static.floor
        self.hearing = Hearing(mm_id, recipe, self.view, plan, lambda: as_cell(self.state.cell))
        self.seeds = SeedMaps(recipe, self.hearing.dead, self.hearing.felt)
        self.blocking = np.zeros((0, 3), dtype=np.int64)
        """Cells of the neighbours (and ours: their reservations) the decision under way added
        to the view."""
        self.force = np.zeros(3)
        """The force of the last decision that computed one (eq. 1)."""
        self.last_step = 0.0
        """When the last transition (step, turn or fold) finished (s)."""
        self.previous_cell: Cell | None = None
        """The fixed-end cell before the last step."""
        self.turns = 0
        """Turns (foot kept) made since the last step."""
        self.visits: dict[Pose, int] = {}
        """Steps that ended on each pose, for ControllerParams.revisit_cost."""
        self.dead: set[DeadEnd] = set()
        """(seed, end, rot, cell, config) close to an arrival by the map from which the exact
        plan found no way in: landing there again is worth nothing on the map."""
        self.dead_configs: dict[tuple[int, Pose], int] = {}
        """(seed, pose) -> configurations found dead ends there by the exact plan (count)."""

    def no_way_in(self, target: int) -> None:
        """The exact plan found no way into seed ``target`` from here, even without the
        neighbours: a dead end."""
        self.dead.add((target, *pose_config(self.state)))
        key = (target, pose_of(self.state))
        self.dead_configs[key] = self.dead_configs.get(key, 0) + 1

    def dead_end(self, target: int, state: MetamoduleState) -> bool:
        """Whether landing in ``state`` is a dead end for seed ``target``: that configuration,
        or the pose in ControllerParams.dead_pose_configs configurations."""
        if (target, *pose_config(state)) in self.dead:
            return True
        found = self.dead_configs.get((target, pose_of(state)), 0)
        return found >= self.params.dead_pose_configs

    @property
    def type_name(self) -> str:
        return self.seeds.recipe.type_name

    def own_cells(self) -> set[Cell]:
        return set(cell_tuples(self.state.cells()))

    def seed_distance(self, order: int | None) -> float:
        """Cells from the fixed end to seed ``order``'s foot (inf for None)."""
        if order is None:
            return float("inf")
        return cell_distance(self.seeds.seed(order).foot, self.state.cell)

    @contextlib.contextmanager
    def structure_only(self) -> Iterator[None]:
        """The view without the neighbours this decision added to it."""
        self.view.remove(self.blocking, dockable=False)
        try:
            yield
        finally:
            self.view.add(self.blocking, dockable=False)
