"""What one metamodule has heard: its neighbours' status, their reservations and requests, and
the seeds taken and filled (docs/assembly.md, "What the controller does")."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from planner.control.cells import cell_distance
from planner.control.force import RANGE_CELLS
from planner.control.messages import (
    Cell,
    Freed,
    Leaving,
    Left,
    MakeWay,
    Message,
    Parked,
    Release,
    Reserve,
    SeedFilled,
    SeedTaken,
    Status,
)
from planner.control.roles import Plan, Role
from planner.geometry.clouds import LOCAL_R
from planner.navigation.occupancy import OccupancyGrid

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe


STEP_CELLS = 4
"""The fault watch's margin: the farthest a step carries a metamodule's fixed end (cells)."""
CLEAR_REACH = 2 * STEP_CELLS + LOCAL_R
"""The farthest cell from a fixed end that a decision's use of the cells to keep clear can
read: the body after two steps (an evacuation's look-ahead; cells)."""


def _box(cells) -> tuple[Cell, Cell]:
    """The inclusive bounding box (lo, hi) of ``cells`` ((0, 0, 0) twice when empty)."""
    if not cells:
        return (0, 0, 0), (0, 0, 0)
    xs, ys, zs = zip(*cells, strict=True)
    return (min(xs), min(ys), min(zs)), (max(xs), max(ys), max(zs))


class Hearing:
    """The messages one metamodule has taken in, kept as what they say."""

    def __init__(
        self,
        mm_id: int,
        recipe: Recipe,
        view: OccupancyGrid,
        plan: Plan | None = None,
        locate: Callable[[], Cell] | None = None,
    ) -> None:
        self.id = mm_id
        self.view = view
        """The metamodule's view of the environment: a filled seed's cells are added to it."""
        self.heard: dict[int, tuple[float, Status]] = {}
        """Each neighbour's last status and when it was heard (s)."""
        self.reserved: dict[int, Reserve] = {}
        """Ours: the last reservation of each sender not yet released."""
        self.taken: dict[int, int] = {}
        """Seed order -> the metamodule folding into it (changed through take and untake)."""
        self.filled: set[int] = set()
        """The seeds heard filled (grown through fill)."""
        self.filled_mask = np.zeros(len(recipe.seeds), dtype=bool)
        """``filled`` as a mask over seed orders."""
        self.clear: dict[int, set[Cell]] = {}
        """Cells seed takers asked to be kept free for their fold, by seed."""
        self._clear_box: dict[int, tuple[Cell, Cell]] = {}
        """Each seed's cells to keep clear: their bounding box (lo, hi), inclusive."""
        self.make_way: dict[int, MakeWay] = {}
        """Ours: the last MakeWay heard from each sender."""
        self._seeds = recipe.seeds
        self._groups = recipe.groups
        self._index_pieces()
        self.role = Role() if plan is None else plan.roles[mm_id]
        self.claims: dict[int, int] = {} if plan is None else plan.claims
        """Seed order -> the metamodule the plan gives it to (dropped when that one is dead)."""
        self.gate = 0 if plan is None else plan.leavers
        """The new seeds activate once this many metamodules were heard leaving."""
        self.taken_at: dict[int, float] = {}
        """Seed order -> when its taker last said it had taken it (s)."""
        self.last_heard: dict[int, tuple[float, Status]] = {}
        """Every sender's last status and when it was heard (s), kept (the fault watch)."""
        self.dead: dict[int, np.ndarray] = {}
        """Metamodules presumed dead by their silence, and their cells (obstacles in view)."""
        self.left: set[int] = set()
        """The metamodules heard leaving the structure."""
        self.finished: set[int] = set()
        """Senders heard filling a seed or parking: silent for good, and not dead for that."""
        self.felt: dict[Cell, float] = {}
        """The fault watch: cells a bump found occupied, and when (obstacles in view until
        silence_s has passed)."""
        self.released = 0
        """Seeds this metamodule has freed again after their taker fell silent."""
        self.locate = locate
        """Where this metamodule's fixed end is (for the nearest of several pieces' seeds)."""
        self.target: int | None = None
        """The seed chosen among several pieces' (kept until it is taken)."""
        self.plain = not self._groups and not self.claims
        """A plain assembly: one piece, no claims (the paper's rules, unchanged)."""
        self._prebuilt: set[int] = set()
        if plan is not None:
            self._prebuilt = set(plan.built)
            for order, who in plan.built.items():
                self.take(order, who)
                self.fill(order)
                view.add(np.array(recipe.seeds[order].cells), dockable=True)
            for role in plan.roles:
                if role.leave:  # part of the structure until it starts to leave
                    view.add(role.leave[0].cells(), dockable=True)

    def _index_pieces(self) -> None:
        """Each piece's seeds in the recipe's order (lowest first: a recipe's seeds stand at
        their orders), and what ``heads`` and ``seed_ready`` keep per piece."""
        pieces: dict[int, list[int]] = {}
        for seed in self._seeds:  # in the recipe's order, per piece
            pieces.setdefault(self._groups[seed.order] if self._groups else 0, []).append(
                seed.order
            )
        self._by_piece = list(pieces.values())
        self._unfilled_from = [0] * len(self._by_piece)
        """Per piece: how many of its seeds, lowest first, are filled (``_first_unfilled``)."""
        self._piece_of = {o: g for g, orders in enumerate(self._by_piece) for o in orders}
        self._head: list[int | None] = [None] * len(self._by_piece)
        self._stale = set(range(len(self._by_piece)))
        """Pieces whose head must be found again: one of their seeds was taken, freed or
        filled since (``heads`` is asked at every status; the news that changes it is rare)."""
        self._heads: list[int] = []
        self._claims_seen = -1

    def unheard_moved(self, msg: Message, now: float) -> float:
        """For another metamodule's status with cells other than the last heard from it: how
        long it was unheard (s; inf: never heard); 0 for every other message."""
        if not isinstance(msg, Status) or msg.sender == self.id:
            return 0.0
        prev = self.last_heard.get(msg.sender)
        if prev is None:
            return float("inf")
        return 0.0 if prev[1].cells == msg.cells else now - prev[0]

    def take_in(self, msg: Message, now: float) -> float | None:
        """Keep what ``msg`` says. For another metamodule's status: when that one was heard
        before (-inf if never); None for every other message."""
        if self.dead and msg.sender in self.dead:  # not dead after all: it was out of range
            self.view.remove(self.dead.pop(msg.sender), dockable=False)
        if isinstance(msg, Status):
            if msg.sender != self.id:
                known = self.heard.get(msg.sender)
                self.heard[msg.sender] = (now, msg)
                self.last_heard[msg.sender] = (now, msg)
                return -np.inf if known is None else known[0]
        elif isinstance(msg, SeedTaken):
            self.take(msg.seed, msg.sender)
            self.taken_at[msg.seed] = now
            self.clear[msg.seed] = set(msg.clear)
            self._clear_box[msg.seed] = _box(msg.clear)
        elif isinstance(msg, SeedFilled):
            self.finished.add(msg.sender)
            self.clear.pop(msg.seed, None)
            self._clear_box.pop(msg.seed, None)
            self.taken_at.pop(msg.seed, None)
            if msg.seed not in self.filled:
                self.fill(msg.seed)
                self.view.add(np.array(msg.cells), dockable=True)
            self.heard.pop(msg.sender, None)
        elif isinstance(msg, Reserve):
            if msg.sender != self.id:
                self.reserved[msg.sender] = msg
        elif isinstance(msg, Release):
            self.reserved.pop(msg.sender, None)
        elif isinstance(msg, MakeWay) and msg.sender != self.id:
            self.make_way[msg.sender] = msg
        elif isinstance(msg, Leaving):
            self.view.remove(np.array(msg.cells, dtype=np.int64), dockable=True)
        elif isinstance(msg, Left):
            self.left.add(msg.sender)
        elif isinstance(msg, Freed):
            if msg.seed not in self.filled:
                self._free(msg.seed)
        elif isinstance(msg, Parked) and msg.sender != self.id:
            self.finished.add(msg.sender)
            self.view.add(np.array(msg.cells, dtype=np.int64), dockable=False)
            self.heard.pop(msg.sender, None)
        return None

    def watch(
        self,
        now: float,
        foot: Cell,
        silence_s: float,
        seed_timeout_s: float,
        own: frozenset[Cell] | set[Cell] = frozenset(),
    ) -> list[int]:
        """The fault watch: a neighbour whose last status put it within range of ``foot`` and
        that has been silent for ``silence_s`` is presumed dead (its cells an obstacle until
        it is heard again, those of ``own``, where this metamodule stands, aside); a seed taken and not refreshed for ``seed_timeout_s`` is free
        again (its taker presumed dead), and so is any seed the plan gave a dead one. Returns
        the seeds it freed because of a neighbour it found dead (to be said: Freed)."""
        freed: list[int] = []
        for cell, t in list(self.felt.items()):
            if now - t >= silence_s:
                del self.felt[cell]
                self.view.remove(np.array([cell], dtype=np.int64), dockable=False)
        for sender, (t, msg) in self.last_heard.items():
            if sender in self.dead or sender in self.finished or msg.done or now - t < silence_s:
                continue
            # a step carries a fixed end at most STEP_CELLS: one well within range that
            # stepped would have been heard from where it landed (not just out of range)
            if cell_distance(msg.foot, foot) <= RANGE_CELLS - STEP_CELLS:
                # the last status can be a step old (it moved, then stopped): where this
                # one stands now, it is not; where it is instead is felt by a bump
                cells = np.array(
                    [c for c in msg.cells if tuple(c) not in own], dtype=np.int64
                ).reshape(-1, 3)
                cells = cells[self.view.inside(cells)]
                self.view.add(cells, dockable=False)
                self.dead[sender] = cells
        for order, t in list(self.taken_at.items()):
            if order not in self.filled and now - t >= seed_timeout_s:
                self._free(order)
        for order, who in list(self.claims.items()):
            if who in self.dead and order not in self.filled:
                del self.claims[order]
                freed.append(order)
        for order, who in list(self.taken.items()):
            if who in self.dead and order not in self.filled:
                self._free(order)
                freed.append(order)
        return freed

    def touched(self, now: float, cells) -> None:
        """A bump met ``cells``: obstacles in view for a while (``watch`` lets them go), or,
        within a step of where one presumed dead was last heard, for good: that is where it
        stopped (its last status can be a step old)."""
        for c in cells:
            cell = (int(c[0]), int(c[1]), int(c[2]))
            if not self.view.inside(np.array([cell]))[0]:
                continue
            owner = self._dead_near(cell)
            if owner is not None:
                held = self.dead[owner]
                if (held == cell).all(axis=1).any():
                    continue
                if self.felt.pop(cell, None) is None:
                    self.view.add(np.array([cell], dtype=np.int64), dockable=False)
                self.dead[owner] = np.concatenate([held, np.array([cell], dtype=np.int64)])
                continue
            if cell not in self.felt:
                self.view.add(np.array([cell], dtype=np.int64), dockable=False)
            self.felt[cell] = now

    def _dead_near(self, cell: Cell) -> int | None:
        """The one presumed dead whose last status had a cell within STEP_CELLS of ``cell``."""
        for sender in self.dead:
            last = np.array(self.last_heard[sender][1].cells, dtype=np.int64).reshape(-1, 3)
            if len(last) and (np.abs(last - np.asarray(cell)).max(axis=1) <= STEP_CELLS).any():
                return sender
        return None

    def take(self, order: int, who: int) -> None:
        """Seed ``order`` is taken by ``who`` (the only way ``taken`` gains a seed)."""
        self.taken[order] = who
        self._stale.add(self._piece_of[order])

    def untake(self, order: int) -> None:
        """Seed ``order`` is no longer taken (the only way ``taken`` loses a seed)."""
        self.taken.pop(order, None)
        self._stale.add(self._piece_of[order])

    def fill(self, order: int) -> None:
        """Seed ``order`` is filled (the only way ``filled`` grows)."""
        self.filled.add(order)
        self.filled_mask[order] = True
        self._stale.add(self._piece_of[order])

    def _free(self, order: int) -> None:
        self.untake(order)
        self.taken_at.pop(order, None)
        self.clear.pop(order, None)
        self._clear_box.pop(order, None)
        self.claims.pop(order, None)
        self.released += 1

    def neighbours(self, now: float, oldest: float, foot: Cell) -> list[Status]:
        """The status messages heard since ``oldest`` (s; older ones are forgotten) from
        metamodules within RANGE_CELLS of ``foot``."""
        self.heard = {m.sender: (t, m) for (t, m) in self.heard.values() if t >= oldest}
        fresh = [m for (_, m) in self.heard.values()]
        return [m for m in fresh if cell_distance(m.foot, foot) <= RANGE_CELLS]

    def clear_cells(self, foot: Cell) -> set[Cell]:
        """The cells seed takers asked to be kept free within CLEAR_REACH of ``foot`` (a
        room's takers all over it ask for hundreds, and every decision asked for them)."""
        if not self.clear:
            return set()
        x, y, z = foot
        r = CLEAR_REACH
        out: set[Cell] = set()
        for order, cells in self.clear.items():
            lo, hi = self._clear_box[order]
            if any(v + r < a or v - r > b for v, a, b in zip(foot, lo, hi, strict=True)):
                continue
            out.update(c for c in cells if max(abs(c[0] - x), abs(c[1] - y), abs(c[2] - z)) <= r)
        return out

    def active_seed(self) -> int | None:
        """The lowest-order seed nobody has taken; in a room or a reshape, the seed chosen
        among the pieces' next seeds (``_choose``)."""
        if self.plain:
            for s in self._seeds:
                if s.order not in self.taken:
                    return s.order
            return None
        claim = self.role.claim
        mine = claim is not None and self.target == claim and claim not in self.taken
        if not mine and (self.target is None or self.target not in self.heads()):
            # taken, given to another, or an earlier seed of its piece is free again
            self.target = self._choose()
        return self.target

    def _claimed(self, order: int) -> bool:
        """The plan gives seed ``order`` to another metamodule."""
        who = self.claims.get(order)
        return who is not None and who != self.id

    def taken_in(self, group: int) -> int:
        """Seeds of piece ``group`` taken or filled, as heard."""
        groups = self._groups
        return sum(1 for o in set(self.taken) | self.filled if groups and groups[o] == group)

    def heads(self) -> list[int]:
        """Each piece's lowest-order seed that nobody has taken nor is given to another.

        Asked at every status of a room, so kept per piece and found again only for a piece
        whose seeds' news changed (``take``, ``untake``, ``fill``) or, for every piece, when
        the plan's claims changed (they only shrink: a claim of a dead one is dropped, by
        whichever metamodule finds it)."""
        if len(self.claims) != self._claims_seen:
            self._claims_seen = len(self.claims)
            self._stale.update(range(len(self._by_piece)))
        if self._stale:
            for g in self._stale:
                self._head[g] = self._piece_head(g)
            self._stale.clear()
            self._heads = sorted(h for h in self._head if h is not None)
        return list(self._heads)

    def _first_unfilled(self, g: int) -> int:
        """Where piece ``g``'s first unfilled seed is in its list (``filled`` only grows, so
        the walk starts where the last one stopped)."""
        orders = self._by_piece[g]
        k = self._unfilled_from[g]
        while k < len(orders) and orders[k] in self.filled:
            k += 1
        self._unfilled_from[g] = k
        return k

    def _piece_head(self, g: int) -> int | None:
        for o in self._by_piece[g][self._first_unfilled(g) :]:
            if o not in self.taken and o not in self.filled and not self._claimed(o):
                return o
        return None

    def _choose(self) -> int | None:
        """Its own claim; else its home piece's next seed; else the nearest next seed of a
        piece, one that is ready first."""
        claim = self.role.claim
        if claim is not None and claim not in self.taken:
            return claim
        heads = self.heads()
        if not heads:
            return None
        home = self.role.home
        if home is not None and self._groups:
            mine = [h for h in heads if self._groups[h] == home]
            if mine:
                return mine[0]
        ready = [h for h in heads if self.seed_ready(h)] or heads
        if self.locate is None or len(ready) == 1:
            return ready[0]
        here = self.locate()
        return min(ready, key=lambda h: (cell_distance(self._seeds[h].foot, here), h))

    def seed_ready(self, order: int) -> bool:
        """Seeds activate in recipe order: every earlier seed must be filled (of the same
        piece, in a room); after a reshape's leavers have all left."""
        if self.gate and len(self.left) < self.gate and order not in self._prebuilt:
            return False
        g = self._piece_of[order]
        orders, k = self._by_piece[g], self._first_unfilled(g)
        return k == len(orders) or orders[k] >= order
