"""Ours: cloud reservations (docs/assembly.md, "Our strategy", "Cloud reservations",
"Reservations lapse", "Listen first"): before moving, a metamodule broadcasts the cells of its
cloud; the others treat them as blocked until its Release (or until the reservation lapses)."""

from __future__ import annotations

from planner.control.cells import cell_tuples
from planner.control.knowledge import Knowledge
from planner.control.messages import Cell, Confirmed, Move, Release, Reserve


class Reservations:
    """This metamodule's reservation round and the reservations it has heard."""

    def __init__(self, knowledge: Knowledge) -> None:
        self.k = knowledge
        self.reserve_time = 0.0
        """When this metamodule made its last reservation (s)."""

    def heard_cells(self, now: float) -> list[Cell]:
        """The cells of the reservations heard that hold at ``now`` (lapsed ones are
        forgotten)."""
        reserved = self.k.hearing.reserved
        cells: list[Cell] = []
        for r in list(reserved.values()):
            if r.until < now:
                reserved.pop(r.sender, None)
            else:
                cells.extend(r.cells)
        return cells

    def reserve(self, move: Move, now: float) -> Reserve:
        """The reservation of ``move``'s cloud, lapsing hold_factor x its duration plus
        hold_slack_s from now."""
        p = self.k.params
        self.reserve_time = now
        until = now + p.hold_factor * move.duration_s + p.hold_slack_s
        return Reserve(self.k.id, now, frozenset(cell_tuples(move.cloud)), until)

    def confirm(self, move: Move, now: float) -> Confirmed:
        """Go ahead unless an earlier reservation (or a tie with a lower id) overlaps, or a
        neighbour heard only after deciding stands in the cloud (at the start everyone
        decides at once); else withdraw with a Release."""
        k = self.k
        mine = set(cell_tuples(move.cloud))
        me = (self.reserve_time, k.id)
        for r in k.hearing.reserved.values():
            if r.until >= now and (r.time, r.sender) < me and r.cells & mine:
                return Confirmed(False, [Release(k.id, now)])
        for t, n in k.hearing.heard.values():
            if t >= self.reserve_time and not n.done and set(n.cells) & mine:
                return Confirmed(False, [Release(k.id, now)])
        return Confirmed(True, [])
