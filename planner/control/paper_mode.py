"""Table I's paper mode: the paper's three strategies as its §IV describes them and nothing
more (docs/assembly.md, "Paper mode").

A status says the sender's id and foot cell, heard within RANGE_CELLS and kept for one step
(what was heard since the previous decision). The force is eq. 1 over the active seeds (the
first seed nobody has taken, once every earlier one is filled), the neighbours weighted by
the strategy's alpha; greedy pauses for a close neighbour with a lower id. The metamodule takes
the feasible transition (cloud free of the structure and of the neighbours' feet it heard)
whose landing goes farthest along the force, or one landing on the seed's connector in a pose
it can fold from. None of our navigation: no approach maps, no exact last steps, no look-ahead,
no turns except the fold's, no stepping out of other seeds' folds, no reservations.

``PaperController`` subclasses ``Controller`` only to share what every world asks of a
controller (its state, hearing seed news, ``moved``, ``bumped``); its decision is its own.
"""

from __future__ import annotations

import numpy as np

from planner.control.cells import as_cell
from planner.control.controller import Controller
from planner.control.force import PAPER_STRATEGIES, force_vector
from planner.control.messages import Decided, Message, Move, SeedTaken, Status, Wait
from planner.control.transitions import step_move
from planner.navigation.moves import MetamoduleState, generate_moves
from planner.navigation.seeds import fold_plan

SINK_SCORE = 1e6
"""A landing that reaches the sink wins over any step along the force."""
TIE_NOISE = 1e-3
"""Scores within this of each other are tied, and the seeded generator breaks the tie."""


class PaperController(Controller):
    """One metamodule running one of the paper's strategies (greedy, slope or step)."""

    def __init__(self, *args, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        if self.strategy.name not in PAPER_STRATEGIES:
            raise ValueError(
                f"paper mode runs the paper's strategies ({', '.join(PAPER_STRATEGIES)}), "
                f"not {self.strategy.name!r}"
            )

    def status(self, now: float) -> Status:
        """Id and foot cell only: the neighbours' cloud check knows no more of it."""
        foot = as_cell(int(v) for v in self.state.cell)
        distance = float("inf") if self.done else 0.0
        return Status(self.id, now, foot, (foot,), distance, self.done, None)

    def neighbours(self, now: float) -> list[Status]:
        """One-step memory: the statuses heard since the previous decision, within range."""
        return self.hearing.neighbours(now, self.last_decide, self.state.cell)

    def decide(self, now: float) -> Decided:
        if self.idle:
            return Decided(Wait(np.inf, "done"), [])
        k = self.knowledge
        neighbours = self.neighbours(now)
        self.last_decide = now
        out: list[Message] = [self.status(now)]
        own = k.own_cells()
        feet = np.array(
            [n.foot for n in neighbours if not n.done and n.foot not in own], dtype=np.int64
        ).reshape(-1, 3)
        decision = self._decided_around(
            feet[k.view.inside(feet)], lambda: self._paper_decide(neighbours, now, out)
        )
        return Decided(decision, out)

    def _paper_decide(
        self, neighbours: list[Status], now: float, out: list[Message]
    ) -> Move | Wait:
        k, p = self.knowledge, self.params
        if self.seed is not None:
            return self.folding.fold(self.seed, False)
        target = self.hearing.active_seed()
        if target is not None and not self.hearing.seed_ready(target):
            target = None  # no sink until the seed being folded into is filled
        seed = None if target is None else k.seeds.seed(target)
        poses = {} if target is None else k.seeds.poses(target)
        here = seed is not None and tuple(k.state.cell) == tuple(seed.foot)
        if here and target is not None and self._can_fold(k.state, poses):
            self.seed = target
            self.hearing.take(target, k.id)
            out.append(SeedTaken(k.id, now, target))
            return self.folding.fold(target, False)
        paused = self.strategy.pause(neighbours)
        if paused is not None:
            return paused
        foot = np.asarray(k.state.cell, dtype=np.float64)
        nb = np.array([n.foot for n in neighbours if not n.done], dtype=np.float64)
        sinks = np.array([] if seed is None else [seed.foot], dtype=np.float64).reshape(-1, 3)
        k.force = force_vector(foot, sinks, nb, self.strategy.alpha)
        norm = float(np.linalg.norm(k.force))
        if norm == 0.0 and seed is None:
            # eq. 1 with no active seed is the neighbours' repulsion alone; greedy has none
            why = "no seed left" if self.hearing.active_seed() is None else "no force (no sink)"
            return Wait(p.standoff_wait_s, why, wake=True)
        moves = generate_moves(k.state, k.view)
        if len(moves) == 0:
            return Wait(p.retry_s, "no feasible move")
        # on the seed's connector in a pose it cannot fold from the force vanishes: any step
        direction = k.force / norm if norm > 0 else k.force
        score = (moves.landing_cell.astype(np.float64) - foot) @ direction
        if seed is not None:
            # reaching the sink: a landing on the seed's connector in a pose it folds from
            on_seed = (moves.landing_cell == np.asarray(seed.foot)).all(axis=1)
            for i in np.flatnonzero(on_seed).tolist():
                if self._can_fold(moves.state(i), poses):
                    score[i] = SINK_SCORE
        score = score + TIE_NOISE * k.rng.random(len(score))
        return step_move(moves, int(np.argmax(score)), k.force.copy(), False)

    def _can_fold(self, state: MetamoduleState, poses: dict) -> bool:
        """Standing as ``state`` on the seed's connector, a fold of at most two transitions
        (turn, fold) is free of what it knows (the fold's cloud check)."""
        targets = poses.get((state.fixed_end, state.rot))
        return targets is not None and fold_plan(state, self.knowledge.view, targets) is not None


__all__ = ["PaperController"]
