"""What one metamodule has heard: its neighbours' status, their reservations and requests, and
the seeds taken and filled (docs/assembly.md, "What the controller does")."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from planner.control.cells import cell_distance
from planner.control.force import RANGE_CELLS
from planner.control.messages import (
    Cell,
    MakeWay,
    Message,
    Release,
    Reserve,
    SeedFilled,
    SeedTaken,
    Status,
)
from planner.navigation.occupancy import OccupancyGrid

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe


class Hearing:
    """The messages one metamodule has taken in, kept as what they say."""

    def __init__(self, mm_id: int, recipe: Recipe, view: OccupancyGrid) -> None:
        self.id = mm_id
        self.view = view
        """The metamodule's view of the environment: a filled seed's cells are added to it."""
        self.heard: dict[int, tuple[float, Status]] = {}
        """Each neighbour's last status and when it was heard (s)."""
        self.reserved: dict[int, Reserve] = {}
        """Ours: the last reservation of each sender not yet released."""
        self.taken: dict[int, int] = {}
        """Seed order -> the metamodule folding into it."""
        self.filled: set[int] = set()
        self.clear: dict[int, set[Cell]] = {}
        """Cells seed takers asked to be kept free for their fold, by seed."""
        self.make_way: dict[int, MakeWay] = {}
        """Ours: the last MakeWay heard from each sender."""
        self._seeds = recipe.seeds
        self._orders = sorted(s.order for s in recipe.seeds)

    def take_in(self, msg: Message, now: float) -> float | None:
        """Keep what ``msg`` says. For another metamodule's status: when that one was heard
        before (-inf if never); None for every other message."""
        if isinstance(msg, Status):
            if msg.sender != self.id:
                known = self.heard.get(msg.sender)
                self.heard[msg.sender] = (now, msg)
                return -np.inf if known is None else known[0]
        elif isinstance(msg, SeedTaken):
            self.taken[msg.seed] = msg.sender
            self.clear[msg.seed] = set(msg.clear)
        elif isinstance(msg, SeedFilled):
            self.clear.pop(msg.seed, None)
            if msg.seed not in self.filled:
                self.filled.add(msg.seed)
                self.view.add(np.array(msg.cells), dockable=True)
            self.heard.pop(msg.sender, None)
        elif isinstance(msg, Reserve):
            if msg.sender != self.id:
                self.reserved[msg.sender] = msg
        elif isinstance(msg, Release):
            self.reserved.pop(msg.sender, None)
        elif isinstance(msg, MakeWay) and msg.sender != self.id:
            self.make_way[msg.sender] = msg
        return None

    def neighbours(self, now: float, oldest: float, foot: Cell) -> list[Status]:
        """The status messages heard since ``oldest`` (s; older ones are forgotten) from
        metamodules within RANGE_CELLS of ``foot``."""
        self.heard = {m.sender: (t, m) for (t, m) in self.heard.values() if t >= oldest}
        fresh = [m for (_, m) in self.heard.values()]
        return [m for m in fresh if cell_distance(m.foot, foot) <= RANGE_CELLS]

    def clear_cells(self) -> set[Cell]:
        """Every cell a seed taker asked to be kept free."""
        return set().union(*self.clear.values()) if self.clear else set()

    def active_seed(self) -> int | None:
        """The lowest-order seed nobody has taken."""
        for s in self._seeds:
            if s.order not in self.taken:
                return s.order
        return None

    def seed_ready(self, order: int) -> bool:
        """Seeds activate in recipe order: every earlier seed must be filled."""
        for o in self._orders:
            if o >= order:
                return True
            if o not in self.filled:
                return False
        return True
