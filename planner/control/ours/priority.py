"""Ours: priority by approach steps, handed over when it makes no progress (docs/assembly.md,
"Our strategy", "Priority by approach steps, handed over" and "Priority keeps its best key")."""

from __future__ import annotations

import numpy as np

from planner.control.cells import pose_of
from planner.control.knowledge import Knowledge
from planner.control.messages import Status


class Priority:
    """One metamodule's priority key and its hand-over of priority."""

    def __init__(self, knowledge: Knowledge) -> None:
        self.k = knowledge
        self.lead_seed: int | None = None
        """The active seed the hand-over state below is about."""
        self.yields = 0
        """Hand-overs made on ``lead_seed``."""
        self.leading = False
        """This metamodule had priority at its last decision."""
        self.best_key = np.inf
        """Its lowest key while leading (key units) ..."""
        self.best_t = 0.0
        """... and since when (s)."""

    def base_key(self) -> float:
        """Steps to an arrival on the active seed's approach map, or
        ControllerParams.off_map + cells."""
        k = self.k
        target = k.hearing.active_seed()
        if target is None:
            return float("inf")
        if k.hearing.seed_ready(target):
            d = k.seeds.approach_map(target).get(pose_of(k.state))
            if d is not None:
                return float(d)
        return k.params.off_map + k.seed_distance(target)

    def key(self) -> float:
        """The key a status carries: the base key (its best while it has priority) plus
        ControllerParams.yield_cost per hand-over."""
        base = self.base_key()
        if self.leading and self.lead_seed == self.k.hearing.active_seed():
            # while it has priority it keeps its best key: stepping back one level to get
            # round must not hand priority to a neighbour at the level it left (each swap
            # would restart the hand-over clock; docs/assembly.md, "Priority keeps its best key")
            base = min(base, self.best_key)
        return base + self.k.params.yield_cost * self.yields

    def rank(self, neighbours: list[Status]) -> int:
        """Place among the metamodules heard going for the same seed, by priority key (then
        id); 0: priority. (In a room two pieces' seeds are active at once: one going for the
        table's stood off for ever behind the shelf's crowd, in its way.)"""
        mine = self.key()
        target = None if self.k.hearing.plain else self.k.hearing.active_seed()
        return sum(
            1
            for n in neighbours
            if not n.done
            and (n.target is None or n.target == target)
            and (n.seed_distance, n.sender) < (mine, self.k.id)
        )

    def track_lead(self, leading: bool, now: float) -> None:
        """While this metamodule has priority its key must fall (a new lowest) at least every
        ControllerParams.handover_s, else it yields: its key goes up by yield_cost, the next
        metamodule takes over and this one stands off. Everything is reset when the active
        seed changes."""
        target = self.k.hearing.active_seed()
        base = self.base_key()
        if target != self.lead_seed:
            self.lead_seed, self.yields, self.leading = target, 0, False
        if not leading:
            self.leading = False
            return
        if not self.leading or base < self.best_key - 1e-9:
            self.leading, self.best_key, self.best_t = True, base, now
        elif now - self.best_t > self.k.params.handover_s:
            self.yields += 1
            self.leading = False
