"""Ours, off the approach map: steps to a waypoint on towards the seed counted on the open
floor, and a way round the structure when it stands between (docs/assembly.md, "Our
strategy", "Open-floor steps", and "Way round the structure")."""

from __future__ import annotations

import numpy as np

from planner.control.candidates import Candidates
from planner.control.cells import cell_tuples
from planner.control.knowledge import Knowledge
from planner.navigation.floor_paths import blocked_floor, field_waypoint, floor_field, line_blocked
from planner.navigation.floor_steps import floor_steps

FREE_FLIPS = 1
"""Landings on a pose by an in-place flip that cost nothing (count)."""

Detour = tuple[int, np.ndarray, float]
"""(seed, waypoint (x, y), since when (s)) of a way round the structure being followed."""


class OpenFloor:
    """Scores steps off the approach map by caterpillar steps to a waypoint."""

    def __init__(self, knowledge: Knowledge) -> None:
        self.k = knowledge
        self._static_cells = np.argwhere(knowledge.view.count[:, :, :2] > 0)
        """Obstacle cells near the floor, in grid coordinates (for the floor field)."""
        self._fields: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self.detour: Detour | None = None

    def score(self, c: Candidates, target: int, now: float) -> np.ndarray:
        """Steps to the seed's cell on open floor (the floor table sees a turn-around that
        the force alone does not), the force (with its repulsion) breaking ties at a quarter
        weight; the scores unchanged when no landing is on the floor."""
        k = self.k
        here = k.state
        h = np.full(len(c.after), np.inf)
        way = self._way_round(target, self._waypoint(target), now)
        here_h = (
            floor_steps(
                k.type_name,
                here.fixed_end,
                here.rot,
                (way - np.asarray(here.cell[:2]))[None],
            )[0]
            if here.cell[2] == 0
            else np.inf
        )
        on_floor: dict[tuple[int, int], list[int]] = {}
        for i, a in enumerate(c.after):
            if a.cell[2] == 0:
                on_floor.setdefault((a.fixed_end, a.rot), []).append(i)
        for (end, rot), idx in on_floor.items():
            offsets = way - np.array([c.after[i].cell[:2] for i in idx])
            h[idx] = floor_steps(k.type_name, end, rot, offsets)
        if not np.isfinite(h).any():
            # up on a structure, off the map: the force alone can hold it flipping between
            # two poses of the same cells (on a table top's edge, 11 cells from the last
            # seed); a pose landed on again and again loses, as on the map
            visits = np.array([k.visits.get((a.fixed_end, a.rot, a.cell), 0) for a in c.after])
            return c.score - k.params.revisit_cost * visits
        ref = here_h if np.isfinite(here_h) else float(np.min(h))
        return np.where(np.isfinite(h), ref - h, -50.0) + 0.25 * c.score - self._in_place_cost(c)

    def _in_place_cost(self, c: Candidates) -> np.ndarray:
        """ControllerParams.revisit_cost per visit beyond FREE_FLIPS of a pose reached by a
        step that leaves the cells as they are (a flip of which end is fixed): with the
        waypoint moving with the metamodule each flip can look like progress, and four such
        poses made a loop for 300 s (bench -> sofa seed 95). Steps that move are left alone (a
        revisit cost on every floor step lost three chair runs with faults)."""
        k = self.k
        own = k.own_cells()
        cost = np.zeros(len(c.after))
        for i, a in enumerate(c.after):
            seen = k.visits.get((a.fixed_end, a.rot, a.cell), 0) - FREE_FLIPS
            if seen > 0 and set(cell_tuples(c.moves.cells[i])) == own:
                cost[i] = k.params.revisit_cost * seen
        return cost

    def _waypoint(self, target: int) -> np.ndarray:
        """(x, y) at most ControllerParams.waypoint_cells on towards the seed, the same for
        every candidate of this decision (so that their estimates compare exactly)."""
        k = self.k
        seed = k.seeds.seed(target)
        off = np.subtract(seed.foot[:2], k.state.cell[:2]).astype(float)
        length = float(np.linalg.norm(off))
        return np.asarray(k.state.cell[:2]) + np.rint(
            off * min(1.0, k.params.waypoint_cells / max(length, 1e-9))
        ).astype(int)

    def _floor_field(self, order: int) -> tuple[np.ndarray, np.ndarray]:
        """(blocked floor, steps field) around the structure for seed ``order`` (the earlier
        seeds, the obstacles, and in a room the other pieces, built or not: a straight way under
        a neighbour's seat, between its legs, is one a metamodule can swing in for good;
        planner.navigation.floor_paths)."""
        if order not in self._fields:
            k = self.k
            lo = k.view.lo
            earlier = np.array(k.seeds.earlier_cells(order), dtype=np.int64).reshape(-1, 3) - lo
            others = k.seeds.other_pieces_cells(order) - lo
            cells = np.concatenate([self._static_cells, earlier, others])
            shape = (int(k.view.shape[0]), int(k.view.shape[1]))
            mask = blocked_floor(shape, cells)
            goals = tuple((int(c[0] - lo[0]), int(c[1] - lo[1])) for c in k.seeds.seed(order).cells)
            self._fields[order] = (mask, floor_field(mask.tobytes(), shape, goals))
        return self._fields[order]

    def _way_round(self, target: int, way: np.ndarray, now: float) -> np.ndarray:
        """The straight waypoint ``way`` (x, y), or, when the structure stands between this
        metamodule and it, the waypoint as far along the floor field around it. A detour
        waypoint is kept until reached (within a cell) or ControllerParams.detour_s old: taken
        afresh at every step it would flip with the line test between two structures
        (docs/assembly.md, "At scale: rooms of furniture")."""
        k = self.k
        here_w = np.asarray(k.state.cell[:2])
        if self.detour is not None:
            seed, wp, since = self.detour
            if seed == target and now - since < k.params.detour_s and np.abs(here_w - wp).max() > 1:
                return wp
            self.detour = None
        mask, field = self._floor_field(target)
        lo = k.view.lo[:2]
        here = here_w - lo
        if not line_blocked(mask, here, np.asarray(way) - lo):
            return way
        p = field_waypoint(
            field,
            here,
            np.asarray(k.seeds.seed(target).foot[:2]) - lo,
            int(k.params.waypoint_cells),
        )
        if p is None:
            return way
        self.detour = (target, np.asarray(p) + lo, now)
        return self.detour[1]
