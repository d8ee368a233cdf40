"""What makes a cover strong, as weights on its placements (docs/loadtest.md, "Strong recipes").

The load test (sim.assembly.loadtest) finds that furniture fails at two kinds of part: the
connector moment at an end that carries a lever (a metamodule held by one end, sideways or from
above), and the servos of a metamodule whose chain runs across the load (a servo-held
cantilever). A cover cannot change the shape, only how it is cut into metamodules, so the model
rewards, per placement (a linear objective, CoverModel.reward):

- ``both_ends``: its head end also rests on another cell of the shape or the floor. The load test
  welds every end face that touches a neighbour, so a metamodule latched at both ends is a bridge
  or a tie, not a cantilever, and it joins the metamodules around it into one frame.
- ``foot_down``: its foot rests on what is below it (the floor or a cell under it): the weight
  reaches the connector as a push, which the faces bear, not as a moment.
- ``vertical``: each link of its chain that is vertical (two consecutive cubes one above the other):
  a column carries weight along its chain, through the connectors between its cubes, instead of
  by servo torque.
- ``grounded``: each of its ends that rests on the floor or on a cell with a full column of cells
  under it down to the floor (a leg's top): the weight goes straight to the floor, not through
  another metamodule's lever ("feet on the floor under loaded cells").
- ``hanging`` (a penalty): its foot faces up or sideways and its head rests on nothing, so one
  connector's moment and the servos hold all of it.

Placements with a loaded cell (a seat, a table top: the caller passes them) weigh ``loaded``
times as much: under a leg, "feet on the floor under loaded cells" is ``foot_down`` and
``vertical`` where the load is.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from planner.recipes.placements import Candidates, CellIndex, head_face, placement_catalogue


@dataclass(frozen=True)
class StrengthWeights:
    """The reward of each feature of a placement (integers: CP-SAT's objective)."""

    both_ends: int = 6
    foot_down: int = 3
    vertical: int = 2
    grounded: int = 4
    hanging: int = -6
    loaded: int = 2
    """A placement covering a loaded cell counts this many times."""


@dataclass(frozen=True)
class PlacementFeatures:
    """The features of every candidate placement (arrays of length M, as Candidates)."""

    both_ends: np.ndarray
    foot_down: np.ndarray
    vertical: np.ndarray
    """Number of vertical links of the chain (0 to 3)."""
    grounded: np.ndarray
    """Number of its ends (0 to 2) resting on the floor or on a cell over a full column."""
    hanging: np.ndarray
    loaded: np.ndarray


def placement_features(
    cells: np.ndarray,
    type_name: str,
    cand: Candidates,
    index: CellIndex,
    loaded: Iterable[Iterable[int]] = (),
) -> PlacementFeatures:
    """The strength features of ``cand`` (placements of ``type_name`` in ``cells``)."""
    cat = placement_catalogue(type_name)
    e = cand.entry
    world = cells[cand.cell_idx]  # (M, 4, 3)
    heads = np.array(
        [head_face(type_name, int(cat.config[k]), int(cat.foot_rot[k])) for k in e.tolist()],
        dtype=np.int64,
    ).reshape(-1, 3)
    nb = index.lookup(world[:, 3] + heads)
    own = (nb[:, None] == cand.cell_idx).any(axis=1)
    on_floor = (world[:, 3, 2] == 0) & (heads[:, 2] == -1)
    both = ((nb >= 0) & ~own) | on_floor
    foot_face = cat.foot_face[e]
    down = foot_face[:, 2] == -1
    steps = np.diff(world, axis=1)  # (M, 3, 3)
    vertical = (steps[:, :, 2] != 0).sum(axis=1)
    hanging = ~down & ~both
    column = _over_column(cells, index)
    foot_ok = (cand.support < 0) | column[np.maximum(cand.support, 0)]
    head_ok = on_floor | ((nb >= 0) & ~own & column[np.maximum(nb, 0)])
    grounded = foot_ok.astype(np.int64) + head_ok.astype(np.int64)
    mask = np.zeros(len(cells), dtype=bool)
    wanted = [tuple(int(v) for v in c) for c in loaded]
    if wanted:
        idx = index.lookup(np.array(wanted, dtype=np.int64))
        mask[idx[idx >= 0]] = True
    loaded_p = np.asarray(mask[cand.cell_idx].any(axis=1))
    return PlacementFeatures(both, down, vertical, grounded, hanging, loaded_p)


def _over_column(cells: np.ndarray, index: CellIndex) -> np.ndarray:
    """Mask of the cells with every cell under them, down to k = 0, in the shape."""
    out = np.ones(len(cells), dtype=bool)
    below = cells.copy()
    for _ in range(int(cells[:, 2].max(initial=0))):
        below = below - np.array([0, 0, 1])
        out &= (below[:, 2] < 0) | (index.lookup(below) >= 0)
    return out


def strength_reward(f: PlacementFeatures, w: StrengthWeights | None = None) -> dict[int, int]:
    """The reward of each placement (CoverModel.reward), zeros left out."""
    w = StrengthWeights() if w is None else w
    score = (
        w.both_ends * f.both_ends.astype(np.int64)
        + w.foot_down * f.foot_down.astype(np.int64)
        + w.vertical * f.vertical
        + w.grounded * f.grounded
        + w.hanging * f.hanging.astype(np.int64)
    )
    score = np.where(f.loaded, w.loaded * score, score)
    return {int(p): int(s) for p, s in enumerate(score.tolist()) if s}


__all__ = ["PlacementFeatures", "StrengthWeights", "placement_features", "strength_reward"]
