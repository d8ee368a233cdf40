"""Ours: the metamodule with priority whose way in only its neighbours block asks them to make
way, and the others honour the request (docs/assembly.md, "Our strategy", "Make way" and "Dead
ends found without the neighbours")."""

from __future__ import annotations

import numpy as np

from planner.control.cells import cell_tuples
from planner.control.knowledge import Knowledge
from planner.control.local_plan import LocalPlanner, closer
from planner.control.messages import Cell, MakeWay, Message, Wait
from planner.control.ours.priority import Priority
from planner.control.strategy import NoPlan
from planner.navigation.moves import generate_moves
from planner.navigation.seeds import fold_plan

Asked = tuple[int, frozenset[Cell], float, float]
"""(seed, cells, first asked (s), last sent (s)) of a MakeWay request."""


class MakeWayRequests:
    """This metamodule's own MakeWay request, and the requests it honours."""

    def __init__(self, knowledge: Knowledge, priority: Priority, local: LocalPlanner) -> None:
        self.k = knowledge
        self._priority = priority
        self._local = local
        self.asked: Asked | None = None
        """This metamodule's request."""

    def honoured(self, target: int | None, now: float) -> set[Cell]:
        """Cells that metamodules with priority over this one asked to be left free on their
        way into seed ``target`` (until the seed is taken or the request lapses); with no seed
        left for this one (None), every request."""
        heard = self.k.hearing.make_way
        if not heard:
            return set()  # every decision comes here: no priority key to work out for nothing
        mine = (self._priority.key(), self.k.id)
        cells: set[Cell] = set()
        for m in list(heard.values()):
            if m.until < now or m.seed in self.k.hearing.taken:
                del heard[m.sender]
            elif target is None or (m.seed == target and (m.key, m.sender) < mine):
                cells |= m.cells
        return cells

    def ask(self, target: int, cells: set[Cell], now: float, out: list[Message]) -> bool:
        """Broadcast a MakeWay for ``cells`` (again when the last one is makeway_s / 2 old);
        whether to wait for it: until handover_s after the first request for the same cells,
        then the way counts as blocked for good and the decision goes on as usual."""
        p = self.k.params
        wanted = frozenset(cells - self.k.own_cells())
        asked = self.asked
        if asked is None or asked[:2] != (target, wanted):
            asked = self.asked = (target, wanted, now, -np.inf)
        if now - asked[2] > p.handover_s:
            return False
        if now - asked[3] >= p.makeway_s / 2:
            self.asked = (target, wanted, asked[2], now)
            key = self._priority.key()
            out.append(MakeWay(self.k.id, now, target, wanted, now + p.makeway_s, key))
        return True

    def no_local_plan(
        self,
        target: int,
        steps: dict,
        poses: dict,
        chain_here: tuple,
        now: float,
        out: list[Message],
    ) -> NoPlan:
        """No exact way in with the neighbours: plan again without them. A way that none of
        them blocks after all is taken; one they block is asked for (and waited for); a way
        that stays blocked ends in the hand-over, as any lead without progress does. Turns
        only while it may still turn: a way that starts with a turn it may not make is
        blocked by no neighbour. No way even without them: a dead end."""
        k = self.k
        turn = k.turns < k.params.max_turns
        with k.structure_only():
            way_in = self._local.search(steps, poses, {}, chain_here, turn=turn, shuffle=False)
        if way_in is not None and not way_in.cells & set(cell_tuples(k.blocking)):
            # free with the neighbours too (the search above tried other turns)
            return NoPlan(self._local.first_move(way_in, True), False)
        if way_in is not None and self.ask(target, way_in.cells, now, out):
            return NoPlan(
                Wait(k.params.retry_s, f"asking neighbours to make way into seed {target}"), False
            )
        return NoPlan(None, way_in is None and turn)

    def when_stuck(
        self, target: int, steps: dict, here_d: int, poses: dict, now: float, out: list[Message]
    ) -> Wait | None:
        """No step closer, but one that only the neighbours block: ask them to make way (a
        crowd round a late seed can wall the leader in; docs/assembly.md, "Our strategy: reserve")."""
        step = self._step_in(target, steps, here_d, poses)
        if step is not None and self.ask(target, step, now, out):
            return Wait(
                self.k.params.retry_s, f"asking neighbours to make way towards seed {target}"
            )
        return None

    def _step_in(self, target: int, steps: dict, here_d: int, poses: dict) -> set[Cell] | None:
        """The cells of the first step the approach map puts closer that the structure alone
        leaves free (an arrival only if its fold is free too), or None."""
        k = self.k
        with k.structure_only():
            moves = generate_moves(k.state, k.view)
            for i in closer(moves, steps, here_d):
                a = moves.state(i)
                if k.dead_end(target, a):
                    continue
                if steps[(a.fixed_end, a.rot, a.cell)] == 0 and (
                    fold_plan(a, k.view, poses[(a.fixed_end, a.rot)]) is None
                ):
                    continue
                return set(cell_tuples(moves.cloud(i)))
        return None
