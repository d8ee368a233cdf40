"""Ours: a metamodule without priority keeps out of the goal and the active seed's fold, at a
stand-off (docs/assembly.md, "Our strategy": "Priority by approach steps", "Step out of the
active seed", "The fold-in cloud is kept out")."""

from __future__ import annotations

import numpy as np

from planner.control.candidates import Candidates
from planner.control.cells import cell_tuples
from planner.control.evacuation import evacuate
from planner.control.folding import fold_cloud
from planner.control.knowledge import Knowledge
from planner.control.messages import Move, Status, Wait
from planner.control.ours.open_floor import OpenFloor
from planner.geometry.clouds import LOCAL_R


class StandOff:
    """What a metamodule without priority does while another goes in."""

    def __init__(self, knowledge: Knowledge, open_floor: OpenFloor) -> None:
        self.k = knowledge
        self._open_floor = open_floor
        self.last_key: tuple | None = None
        """The inputs of the last decision, when it was a stand-off wait."""
        self._key: tuple | None = None
        """The inputs of the decision under way."""

    def forget(self) -> None:
        """The decision under way is not a stand-off wait."""
        self.last_key = None

    def step_out(self, target: int) -> Move | Wait | None:
        """Standing in the active seed's cells or its fold-in cloud (it had priority, or the
        seed became active under it) walls in the one with priority: step out."""
        k = self.k
        active = k.seeds.seed(target)
        fold_in = set(cell_tuples(active.cells)) | set(cell_tuples(fold_cloud(k.type_name, active)))
        if k.own_cells() & fold_in:
            return evacuate(k, fold_in, target, look_ahead=True, confirm=True)
        return None

    def keepout(self) -> np.ndarray:
        """Cells of seeds not yet filled stay free, and so does the fold-in cloud of the
        active seed, which another metamodule is to take: those within LOCAL_R of the fixed
        end, all that a move generation looks at (a room holds thousands of seed cells: blocking
        and freeing them all at every decision costs more than the decision)."""
        k = self.k
        foot = np.asarray(k.state.cell, dtype=np.int64)
        cells, owner = k.seeds.cells, k.seeds.owner
        near = np.abs(cells - foot).max(axis=1) <= LOCAL_R
        near[near] = ~k.hearing.filled_mask[owner[near]]
        parts = [cells[near]]
        active = k.hearing.active_seed()
        if active is not None:
            # keep out of the active seed's fold-in cloud too, or one steps out of it
            # (evacuate) and back in (the stand-off's farthest step) for ever
            cloud = fold_cloud(k.type_name, k.seeds.seed(active))
            parts.append(cloud[np.abs(cloud - foot).max(axis=1) <= LOCAL_R])
        own = k.own_cells()
        local = np.concatenate(parts)
        arr = np.array([c for c in cell_tuples(local) if c not in own], dtype=np.int64)
        arr = arr.reshape(-1, 3)
        return arr[k.view.inside(arr)]

    def seen_before(
        self, target: int, keepout: np.ndarray | None, neighbours: list[Status], now: float
    ) -> Wait | None:
        """The stand-off wait again when this decision's inputs equal the last stand-off
        wait's: most decisions of a crowd are a stand-off that sees what it saw the last time;
        everything the wait depends on is in the key (the rest of its path draws nothing
        from the generator), so the same key gives the same wait."""
        k = self.k
        detour = self._open_floor.detour
        self._key = (
            k.state,
            target,
            len(k.hearing.filled),
            k.last_step,
            k.previous_cell,
            k.blocking.tobytes(),
            None if keepout is None else keepout.tobytes(),
            tuple(n.foot for n in neighbours if not n.done),
            None if detour is None else (detour[0], tuple(detour[1]), detour[2]),
            detour is not None and now - detour[2] < k.params.detour_s,
        )
        if k.params.standoff_memo and self._key == self.last_key:
            return self.wait(target)
        self.last_key = None
        return None

    def wait(self, target: int) -> Wait:
        return Wait(
            self.k.params.standoff_wait_s,
            f"standing off seed {target}: another metamodule has priority",
            wake=True,
        )

    def choose(self, c: Candidates, target: int) -> Wait | None:
        """Keep ``c`` to the steps that end ControllerParams.standoff_cells or more from the
        seed (inside that, those farther out), or wait when none goes anywhere."""
        k = self.k
        reach = k.params.standoff_cells
        away = np.linalg.norm(c.moves.landing_cell - np.asarray(k.seeds.seed(target).foot), axis=1)
        far = away >= reach
        here_cells = k.seed_distance(target)
        inside = here_cells < reach
        if inside and not far.any() and (away > here_cells).any():
            # no step reaches the stand-off from here (under a table top, say): the step
            # that lands farthest out
            far = away > here_cells
            c.score = away
        if not far.any() or (c.score[far].max() <= 0 and not inside):
            self.last_key = self._key
            return self.wait(target)
        # inside the stand-off (it had priority and handed it over): step out
        c.score = np.where(far, c.score, -np.inf)
        return None
