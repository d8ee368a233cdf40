"""The steps one decision chooses among and their scores: along the force of eq. 1 (the
paper), and wherever the seed's approach map reaches, by its steps to an arrival (every
strategy; docs/assembly.md, "What the controller does", 4 and 6)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planner.control.cells import Pose, pose_of
from planner.control.force import StrategyName, force_vector
from planner.control.knowledge import Knowledge
from planner.control.messages import Status
from planner.navigation.moves import MetamoduleState, Moves, generate_moves
from planner.navigation.seeds import fold_plan

LEVEL_SCORE = 20.0
"""Score of one approach-map step closer (score points)."""


@dataclass
class Candidates:
    """The feasible steps of one decision, where they land and how they score so far."""

    moves: Moves
    after: list[MetamoduleState]
    """Where each step lands."""
    foot: np.ndarray
    """(3,) the fixed-end cell now (float)."""
    landing: np.ndarray
    """(K, 3) the landing cells (float)."""
    direction: np.ndarray
    """(3,) the force's direction (zero when there is no force)."""
    score: np.ndarray
    """(K,) the score of each step, highest chosen."""
    steps: dict[Pose, int]
    """The active seed's approach map."""
    here_d: int | None
    """Map steps from here to an arrival (None off the map)."""
    held: dict[Pose, tuple[int, ...]]
    """The configurations the map holds at each pose."""
    dist: np.ndarray
    """(K,) map steps from each landing to an arrival (-1 off the map)."""
    chained: np.ndarray
    """(K,) the landing is in a configuration the map holds there."""

    @property
    def mapped(self) -> bool:
        """Here or some landing is on the approach map."""
        return self.here_d is not None or bool((self.dist >= 0).any())


def candidates(
    k: Knowledge,
    target: int,
    keepout: np.ndarray | None,
    neighbours: list[Status],
    alpha: StrategyName,
) -> Candidates | None:
    """The feasible steps with the cells of ``keepout`` blocked too, scored by how far each
    landing goes along the force (eq. 1, the neighbours weighted by ``alpha``), with their
    approach-map distances; None when there is no feasible step. Sets ``k.force``."""
    if keepout is not None and len(keepout):
        k.view.add(keepout, dockable=False)
    try:
        moves = generate_moves(k.state, k.view)
    finally:
        if keepout is not None and len(keepout):
            k.view.remove(keepout, dockable=False)
    if len(moves) == 0:
        return None
    seed = k.seeds.seed(target)
    foot = np.asarray(k.state.cell, dtype=np.float64)
    nb = np.array([n.foot for n in neighbours if not n.done], dtype=np.float64)
    k.force = force_vector(foot, np.array([seed.foot], float), nb, alpha)
    landing = moves.landing_cell.astype(np.float64)
    norm = np.linalg.norm(k.force)
    direction = k.force / norm if norm > 0 else k.force
    score = (landing - foot) @ direction
    steps = k.seeds.approach_map(target)
    here_d = steps.get(pose_of(k.state))
    held = k.seeds.map_configs(target)
    dist = np.full(len(moves), -1)
    chained = np.zeros(len(moves), dtype=bool)
    after = [moves.state(int(i)) for i in range(len(moves))]
    for i, a in enumerate(after):
        key = (a.fixed_end, a.rot, a.cell)
        dist[i] = steps.get(key, -1)
        # landing in a configuration the map holds there: its next step closer is free
        chained[i] = a.config in held.get(key, ())
    return Candidates(
        moves, after, foot, landing, direction, score, steps, here_d, held, dist, chained
    )


def step_back_cost(k: Knowledge, c: Candidates) -> None:
    """Stepping straight back where it came from costs half a cell."""
    if k.previous_cell is not None:
        back = (c.moves.landing_cell == k.previous_cell).all(axis=1)
        c.score = c.score - 0.5 * back


def score_on_map(k: Knowledge, c: Candidates, target: int, poses: dict, cache: dict) -> int | None:
    """Add the approach map's scores to ``c.score``: LEVEL_SCORE per level closer, the chain
    bonus, less the revisit cost; an arrival only in a configuration the fold can start from
    (the most promising checked until one passes), a dead end's worth nothing. Returns the
    fewest map steps left after the best step (None when no step lands on the map)."""
    p = k.params
    top = max(c.steps.values()) + 1
    score = c.score
    best_d = None
    arrivals = []
    for i in np.flatnonzero(c.dist >= 0):
        d = int(c.dist[i])
        if k.dead_end(target, c.after[i]):
            if d == 0:
                score[i] -= LEVEL_SCORE * (top + 1)
            continue
        if d == 0:
            arrivals.append(int(i))
        else:
            score[i] += LEVEL_SCORE * (top - d) + p.chain_bonus * c.chained[i]
            # a pose visited again and again is a dead end for this metamodule: try
            # another way round (its own memory only)
            a = c.after[i]
            score[i] -= p.revisit_cost * k.visits.get((a.fixed_end, a.rot, a.cell), 0)
            best_d = d if best_d is None else min(best_d, d)
    for i in sorted(arrivals, key=lambda j: -score[j]):
        a = c.after[i]
        if fold_plan(a, k.view, poses[(a.fixed_end, a.rot)], cache):
            score[i] += LEVEL_SCORE * (top + 1)
            best_d = 0
            break
    return best_d
