"""The reconfiguration controller of one metamodule, written once for every world (DESIGN §2, §7).

It knows the static environment, the recipe, what it hears (status messages within range, kept
for one step; seed messages from everyone) and itself. The world calls ``decide`` when the
metamodule is idle and ``moved`` when a transition has finished; a decision is a Move or a
Wait, plus the messages to broadcast before acting. Nothing here knows how a world executes a
move: the lattice world schedules an event, the MuJoCo world drives joints and welds.
"""

from __future__ import annotations

import contextlib
import math

import numpy as np

from planner.control.force import OUR_STRATEGY, PAUSE_CELLS, RANGE_CELLS, STRATEGIES, force_vector
from planner.control.messages import (
    MakeWay,
    Message,
    Move,
    Release,
    Reserve,
    SeedFilled,
    SeedTaken,
    Status,
    Wait,
)
from planner.navigation.floor_paths import blocked_floor, field_waypoint, floor_field, line_blocked
from planner.navigation.floor_steps import floor_steps
from planner.navigation.moves import (
    MetamoduleState,
    generate_moves,
    landing_cells,
    transition_cloud,
)
from planner.navigation.occupancy import OccupancyGrid
from planner.navigation.seeds import approach_map, approach_states, fold_plan, foldable_poses

RETRY_S = 1.0
"""How long to wait before trying again when blocked (s)."""
MEMORY_S = 5.0
"""Our strategy: how long a neighbour's last status is kept (s); retries come every ~1 s."""
MAX_TURNS = 2
"""Turns (foot kept) in a row while looking for a way closer to a seed."""
UNJAM_S = 40.0
"""Our strategy: after this long without a step, take a random feasible step (s)."""
WAYPOINT_CELLS = 7.0
"""Ours, on open floor: steps are counted to a waypoint this far on towards the seed (cells)."""
LISTEN_S = 1.5
"""Ours: the first decision waits this long for the neighbours' first status messages (s)."""
REVISIT_COST = 6.0
"""On the approach map, score lost per earlier step onto the same pose (one level is 20)."""
LOCAL_STEPS = 3
"""Within this many steps of an arrival (by the approach map) the controller plans exactly."""
LOCAL_NODES = 150
"""Move generations one exact plan may use."""
LOCAL_TURNS = 12
"""Turns (foot kept) tried before the plan, besides those the map holds."""
CHAIN_BONUS = 30.0
"""Score of landing in a configuration the approach map holds at that pose (one step closer is
20): the map's chain of configurations down to the seed is free step by step."""
OFF_MAP = 50.0
"""Ours, the priority key of a metamodule off the active seed's approach map: this plus its
distance in cells (on the map the key is the map's steps to an arrival, at most ~15)."""
HANDOVER_S = 45.0
"""Ours: the metamodule with priority that has not lowered its key for this long hands the
priority over (its key goes up by YIELD_COST, broadcast with its status)."""
YIELD_COST = 100.0
"""Ours: added to the priority key per hand-over, until the active seed is taken."""
STANDOFF_CELLS = 4.0
"""Ours: metamodules without priority keep their fixed end at least this far from the seed."""
DETOUR_S = 20.0
"""Ours: a waypoint round the structure is followed at most this long (s) before a new one."""
STANDOFF_MEMO = True
"""Skip a stand-off decision whose inputs equal the last one's (tests compare with it off)."""
STANDOFF_WAIT_S = 3.0
"""Seconds between looks of a metamodule that waits for a seed to activate or stands off (it
is woken when a seed is taken or filled; RETRY_S before, and three quarters of the decisions
of 64 metamodules were stand-offs looking again every second)."""
MAKEWAY_S = 10.0
"""Ours: how long a MakeWay request is honoured unless renewed (s); the sender renews it every
MAKEWAY_S / 2 while it waits for the way in."""
HOLD_FACTOR = 2.0
HOLD_SLACK_S = 2.0
"""Our strategy: a reservation lapses HOLD_FACTOR x the move's hardware duration plus
HOLD_SLACK_S after it is made, even if its Release never arrives (the sender may have moved
out of range before releasing)."""


def fold_cloud(type_name: str, seed) -> np.ndarray:
    """Cells the recipe's suggested fold into ``seed`` sweeps (its arrival configuration)."""
    start = MetamoduleState(type_name, seed.arrival, 0, seed.foot_rot, tuple(seed.foot))
    return transition_cloud(start, seed.config)


def _cells(arr: np.ndarray) -> tuple:
    a = np.asarray(arr).reshape(-1, 3)
    if a.dtype.kind not in "iu":
        a = a.astype(np.int64)  # truncates toward zero, as int() does
    return tuple(map(tuple, a.tolist()))


def _dist(a, b) -> float:
    """Euclidean distance between two integer cells; equal to np.linalg.norm of their
    difference (the sum of squares is exact), without its overhead."""
    return math.sqrt(sum((int(x) - int(y)) ** 2 for x, y in zip(a, b, strict=True)))


class Controller:
    """One metamodule's distributed controller."""

    def __init__(
        self,
        mm_id: int,
        state: MetamoduleState,
        recipe,
        strategy: str,
        static: OccupancyGrid,
        rng: np.random.Generator,
    ) -> None:
        if strategy not in STRATEGIES:
            raise ValueError(f"unknown strategy {strategy!r}; valid: {', '.join(STRATEGIES)}")
        self.id = mm_id
        self.state = state
        self.recipe = recipe
        self.strategy = strategy
        self.rng = rng
        self.view = OccupancyGrid(tuple(static.lo), tuple(static.shape))
        self.view.count[:] = static.count
        self.view.dockable[:] = static.dockable
        self.view.floor[:] = static.floor
        self._static_cells = np.argwhere(static.count[:, :, :2] > 0)
        """Obstacle cells near the floor, in grid coordinates (for the floor field)."""
        self._fields: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._detour: tuple | None = None
        """(seed, waypoint (x, y), since when) of a way round the structure being followed."""
        self.heard: dict[int, tuple[float, Status]] = {}
        self.reserved: dict[int, Reserve] = {}
        self.taken: dict[int, int] = {}
        self.filled: set[int] = set()
        self.last_decide = -np.inf
        self.last_step = 0.0
        self.previous_cell: tuple | None = None
        self.seed: int | None = None
        """The seed this metamodule has taken and is folding into."""
        self.done = False
        self.last_reason = "starting"
        self.force = np.zeros(3)
        self._reserve_time = 0.0
        self._blocking = np.zeros((0, 3), dtype=np.int64)
        self._turns = 0
        self.clear: dict[int, set] = {}
        """Cells seed takers asked to be kept free for their fold, by seed."""
        self.make_way: dict[int, MakeWay] = {}
        """Ours: the last MakeWay heard from each sender."""
        self._asked: tuple | None = None
        """Ours: (seed, cells, first asked, last sent) of this metamodule's MakeWay request."""
        self._fold_caches: dict = {}
        self._listened = False
        self._visits: dict[tuple, int] = {}
        """Steps that ended on each pose (end, rot, cell), for REVISIT_COST."""
        self._dead: set[tuple] = set()
        """(seed, end, rot, cell, config) close to an arrival by the map from which the exact
        plan found no way in: landing there again is worth nothing on the map."""
        self._paused_on: dict[int, float] = {}
        """Greedy: the status message (its time) of each neighbour we last paused for."""
        self._earlier: dict[int, tuple] = {}
        """Cells of the seeds before each seed order (the key of its approach map)."""
        self._orders = sorted(s.order for s in recipe.seeds)
        self._standoff_key: tuple | None = None
        """The inputs of the last decision, when it was a stand-off wait."""
        self._lead_seed: int | None = None
        self._yields = 0
        self._leading = False
        self._best_key = np.inf
        self._best_t = 0.0
        """Ours: hand-over of priority (the seed tracked, hand-overs made, whether this one
        had priority at its last decision, its lowest key while leading and since when)."""

    # ---------------------------------------------------------------- hearing
    def receive(self, msg: Message, now: float) -> list[Message]:
        """Take in a broadcast; returns what to broadcast in reply (ours: a status to a
        neighbour not heard within MEMORY_S, so that it knows us before its next move even
        while we stand still and look only every STANDOFF_WAIT_S)."""
        if isinstance(msg, Status):
            if msg.sender != self.id:
                known = self.heard.get(msg.sender)
                self.heard[msg.sender] = (now, msg)
                new = known is None or now - known[0] > MEMORY_S
                if new and self.strategy == OUR_STRATEGY and not self.done:
                    return [self.status(now)]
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
        return []

    # ---------------------------------------------------------------- seeds
    def active_seed(self) -> int | None:
        """The lowest-order seed nobody has taken."""
        for s in self.recipe.seeds:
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

    def target_seed(self, neighbours: list[Status]) -> int | None:
        return self.active_seed()

    def rank(self, neighbours: list[Status]) -> int:
        """Ours: place among the metamodules heard, by priority key (then id): steps on the
        active seed's approach map, else OFF_MAP + distance, plus YIELD_COST per hand-over."""
        mine = self._key()
        return sum(
            1 for n in neighbours if not n.done and (n.seed_distance, n.sender) < (mine, self.id)
        )

    def _base_key(self) -> float:
        """Ours: steps to an arrival on the active seed's approach map, or OFF_MAP + cells."""
        target = self.active_seed()
        if target is None:
            return float("inf")
        if self.seed_ready(target):
            steps = self._steps(target)
            d = steps.get((self.state.fixed_end, self.state.rot, tuple(self.state.cell)))
            if d is not None:
                return float(d)
        return OFF_MAP + self._seed_distance(target)

    def _key(self) -> float:
        base = self._base_key()
        if self._leading and self._lead_seed == self.active_seed():
            # while it has priority it keeps its best key: stepping back one level to get
            # round (the table: keys 2, 3, 2, ...) must not hand priority to a neighbour at
            # the level it left, which restarted the hand-over clock at every swap (100 s
            # of swapping on the table's seed 7 without a hand-over)
            base = min(base, self._best_key)
        return base + YIELD_COST * self._yields

    def _track_lead(self, leading: bool, now: float) -> None:
        """Ours: the hand-over of priority. While this metamodule has priority its key must
        fall (a new lowest) at least every HANDOVER_S, else it yields: its key goes up by
        YIELD_COST, the next metamodule takes over and this one stands off. Everything is
        reset when the active seed changes."""
        target = self.active_seed()
        base = self._base_key()
        if target != self._lead_seed:
            self._lead_seed, self._yields, self._leading = target, 0, False
        if not leading:
            self._leading = False
            return
        if not self._leading or base < self._best_key - 1e-9:
            self._leading, self._best_key, self._best_t = True, base, now
        elif now - self._best_t > HANDOVER_S:
            self._yields += 1
            self._leading = False

    def _floor_field(self, order: int) -> tuple[np.ndarray, np.ndarray]:
        """(blocked floor, steps field) around the structure for seed ``order`` (the earlier
        seeds and the obstacles; planner.navigation.floor_paths)."""
        if order not in self._fields:
            lo = self.view.lo
            earlier = np.array(self._earlier_cells(order), dtype=np.int64).reshape(-1, 3) - lo
            cells = np.concatenate([self._static_cells, earlier])
            shape = (int(self.view.shape[0]), int(self.view.shape[1]))
            mask = blocked_floor(shape, cells)
            goals = tuple((int(c[0] - lo[0]), int(c[1] - lo[1])) for c in self._seed(order).cells)
            self._fields[order] = (mask, floor_field(mask.tobytes(), shape, goals))
        return self._fields[order]

    def _way_round(self, target: int, way: np.ndarray, now: float) -> np.ndarray:
        """Ours: the straight waypoint ``way`` (x, y), or, when the structure stands between
        this metamodule and it, the waypoint as far along the floor field around it. A detour
        waypoint is kept until reached (within a cell) or DETOUR_S old: taken afresh at every
        step, it flipped with the line test between the stools of a room, and a metamodule
        swung between (14, 11) and (17, 11) for 300 s at the room's last seed."""
        here_w = np.asarray(self.state.cell[:2])
        if self._detour is not None:
            seed, wp, since = self._detour
            if seed == target and now - since < DETOUR_S and np.abs(here_w - wp).max() > 1:
                return wp
            self._detour = None
        mask, field = self._floor_field(target)
        lo = self.view.lo[:2]
        here = here_w - lo
        if not line_blocked(mask, here, np.asarray(way) - lo):
            return way
        p = field_waypoint(
            field, here, np.asarray(self._seed(target).foot[:2]) - lo, int(WAYPOINT_CELLS)
        )
        if p is None:
            return way
        self._detour = (target, np.asarray(p) + lo, now)
        return self._detour[1]

    def _earlier_cells(self, order: int) -> tuple:
        """Cells of the seeds before seed ``order`` in the recipe."""
        if order not in self._earlier:
            self._earlier[order] = tuple(c for s in self.recipe.seeds[:order] for c in s.cells)
        return self._earlier[order]

    def _steps(self, order: int) -> dict:
        seed = self._seed(order)
        return approach_map(
            self.recipe.type_name, seed.cells, seed.foot_face, self._earlier_cells(order)
        )

    def _seed(self, order: int):
        return self.recipe.seeds[order]

    def _seed_distance(self, order: int | None) -> float:
        if order is None:
            return float("inf")
        return _dist(self._seed(order).foot, self.state.cell)

    # ---------------------------------------------------------------- deciding
    def status(self, now: float) -> Status:
        return Status(
            self.id,
            now,
            tuple(int(v) for v in self.state.cell),
            _cells(self.state.cells()),
            float("inf")
            if self.done
            else self._key()
            if self.strategy == OUR_STRATEGY
            else self._seed_distance(self.active_seed()),
            self.done,
        )

    def _neighbours(self, now: float) -> list[Status]:
        # one-step memory: only what was heard since the previous decision (ours keeps each
        # neighbour's last status for MEMORY_S: a neighbour standing still sends a status only
        # when it retries, and forgetting it in between caused collisions)
        oldest = now - MEMORY_S if self.strategy == OUR_STRATEGY else self.last_decide
        self.heard = {m.sender: (t, m) for (t, m) in self.heard.values() if t >= oldest}
        fresh = [m for (_, m) in self.heard.values()]
        foot = self.state.cell
        return [m for m in fresh if _dist(m.foot, foot) <= RANGE_CELLS]

    def _blockers(self, neighbours: list[Status], now: float) -> np.ndarray:
        cells = [c for n in neighbours for c in n.cells]
        if self.strategy == OUR_STRATEGY:
            for r in list(self.reserved.values()):
                if r.until < now:
                    self.reserved.pop(r.sender, None)
                else:
                    cells.extend(r.cells)
        return np.array(cells, dtype=np.int64).reshape(-1, 3)

    def decide(self, now: float) -> tuple[Move | Wait, list[Message]]:
        """What to do now, and what to broadcast before doing it."""
        if self.done:
            return Wait(np.inf, "done"), []
        neighbours = self._neighbours(now)
        self.last_decide = now
        out: list[Message] = [self.status(now)]
        blockers = self._blockers(neighbours, now)
        own = set(_cells(self.state.cells()))
        blockers = np.array([c for c in _cells(blockers) if c not in own], dtype=np.int64)
        blockers = blockers.reshape(-1, 3)
        inside = self.view.inside(blockers)
        self._blocking = blockers[inside]
        self.view.add(self._blocking, dockable=False)
        try:
            decision = self._decide(now, neighbours, out)
        finally:
            self.view.remove(self._blocking, dockable=False)
        if isinstance(decision, Wait):
            self.last_reason = decision.reason
        else:
            # a dead-lock report names what a metamodule did last, moving or waiting
            self.last_reason = (
                f"moving ({decision.kind}s) without reaching seed {self.active_seed()}"
            )
        if isinstance(decision, Move) and decision.confirm:
            self._reserve_time = now
            until = now + HOLD_FACTOR * decision.duration_s + HOLD_SLACK_S
            out.append(Reserve(self.id, now, frozenset(_cells(decision.cloud)), until))
        return decision, out

    def _decide(self, now: float, neighbours: list[Status], out: list) -> Move | Wait:
        confirm = self.strategy == OUR_STRATEGY
        if self.seed is not None:
            return self._fold(now, confirm)
        if confirm and not self._listened:
            # ours: the first decision only broadcasts and listens, so that the first move
            # knows the neighbours standing next to it (everyone starts at once)
            self._listened = True
            return Wait(LISTEN_S, "listening for neighbours")
        target = self.target_seed(neighbours)
        if target is None:
            return Wait(RETRY_S, "no seed left")
        clear = set().union(*self.clear.values()) if self.clear else set()
        if confirm:
            clear |= self._way_asked(target, now)
        own = set(_cells(self.state.cells()))
        if own & clear:
            return self._evacuate(clear, target)
        if not self.seed_ready(target):
            # the force field has no sink until the seed being folded into is filled
            return Wait(STANDOFF_WAIT_S, f"seed {target} not active yet", wake=True)
        seed = self._seed(target)
        poses = self._poses(target)
        here = (self.state.fixed_end, self.state.rot)
        on_connector = tuple(self.state.cell) == tuple(seed.foot) and here in poses
        if on_connector and confirm and not self._can_fold(poses[here]):
            # ours: landed on the connector in a configuration from which the structure itself
            # blocks every fold of at most two transitions (the sofa: taken, it waited there
            # for 300 s with "cloud blocked"); not taken, it walks on like any other, and
            # does not land in this configuration here again
            on_connector = False
            self._dead.add((target, *self._pose_config(self.state)))
        if on_connector:
            if self.seed_ready(target) and target == self.active_seed():
                self.seed = target
                self.taken[target] = self.id
                out.append(SeedTaken(self.id, now, target, frozenset(self._fold_cells())))
                return self._fold(now, confirm)
            return Wait(RETRY_S, f"on seed {target}'s connector, waiting for it to activate")
        if self.strategy == "greedy":
            # pause for a close higher-priority neighbour; its next status message releases us
            foot = np.asarray(self.state.cell)
            for n in neighbours:
                close = np.linalg.norm(np.subtract(n.foot, foot)) <= PAUSE_CELLS
                fresh = self._paused_on.get(n.sender, -1.0) < n.time
                if close and fresh and not n.done and n.sender < self.id:
                    self._paused_on[n.sender] = n.time
                    return Wait(RETRY_S, f"paused by metamodule {n.sender} (higher priority)")
        # ours: only the metamodule closest to the seed goes in; the others keep out of the
        # goal and of the seed's fold, at a stand-off
        later = False
        if confirm:
            self._track_lead(self.rank(neighbours) == 0, now)
            later = self.rank(neighbours) > 0
        if later:
            # ours: standing in the active seed's cells or its fold-in cloud (it had priority,
            # or the seed became active under it) walls in the one with priority: step out
            active = self._seed(target)
            fold_in = set(_cells(active.cells)) | set(
                _cells(fold_cloud(self.recipe.type_name, active))
            )
            if own & fold_in:
                return self._evacuate(fold_in, target)
        keepout = self._goal_keepout(target) if later else None
        if clear:
            extra = np.array(sorted(clear), dtype=np.int64).reshape(-1, 3)
            extra = extra[self.view.inside(extra)]
            keepout = extra if keepout is None else np.concatenate([keepout, extra])
        standoff_key = None
        if later:
            # most decisions of a crowd are a stand-off that sees what it saw the last time;
            # everything the stand-off wait depends on is in this key (the rest of this path
            # draws nothing from the generator), so the same key gives the same wait
            standoff_key = (
                self.state,
                target,
                self.active_seed(),
                len(self.filled),
                self.last_step,
                self.previous_cell,
                self._blocking.tobytes(),
                None if keepout is None else keepout.tobytes(),
                tuple(n.foot for n in neighbours if not n.done),
                None
                if self._detour is None
                else (self._detour[0], tuple(self._detour[1]), self._detour[2]),
                self._detour is not None and now - self._detour[2] < DETOUR_S,
            )
            if STANDOFF_MEMO and standoff_key == self._standoff_key:
                return Wait(
                    STANDOFF_WAIT_S,
                    f"standing off seed {target}: another metamodule has priority",
                    wake=True,
                )
        self._standoff_key = None
        if keepout is not None and len(keepout):
            self.view.add(keepout, dockable=False)
        try:
            moves = generate_moves(self.state, self.view)
        finally:
            if keepout is not None and len(keepout):
                self.view.remove(keepout, dockable=False)
        if len(moves) == 0:
            return Wait(RETRY_S, "no feasible move")
        foot = np.asarray(self.state.cell, dtype=np.float64)
        nb = np.array([n.foot for n in neighbours if not n.done], dtype=np.float64)
        strategy = "slope" if confirm else self.strategy
        self.force = force_vector(foot, np.array([seed.foot], float), nb, strategy)
        landing = moves.landing_cell.astype(np.float64)
        norm = np.linalg.norm(self.force)
        direction = self.force / norm if norm > 0 else self.force
        score = (landing - foot) @ direction
        # the seed's approach map (fewest feasible steps to an arrival pose, computed once per
        # seed from the recipe and the earlier seeds) wins wherever it reaches
        steps = self._steps(target)
        here_d = steps.get((self.state.fixed_end, self.state.rot, tuple(self.state.cell)))
        held = self._map_configs()
        dist = np.full(len(moves), -1)
        chained = np.zeros(len(moves), dtype=bool)
        after = [moves.state(int(i)) for i in range(len(moves))]
        for i, a in enumerate(after):
            key = (a.fixed_end, a.rot, a.cell)
            dist[i] = steps.get(key, -1)
            # landing in a configuration the map holds there: its next step closer is free
            chained[i] = a.config in held.get(key, ())
        mapped = here_d is not None or (dist >= 0).any()
        if not mapped and confirm:
            # ours: steps to the seed's cell on open floor (the floor table sees a turn-around
            # that the force alone does not), the force (with its repulsion) breaking ties
            # a waypoint at most WAYPOINT_CELLS on towards the seed, the same for every
            # candidate of this decision (so that their estimates compare exactly)
            seed_type = self.recipe.type_name
            off = np.subtract(seed.foot[:2], self.state.cell[:2]).astype(float)
            length = float(np.linalg.norm(off))
            way = np.asarray(self.state.cell[:2]) + np.rint(
                off * min(1.0, WAYPOINT_CELLS / max(length, 1e-9))
            ).astype(int)
            way = self._way_round(target, way, now)
            here_h = (
                floor_steps(
                    seed_type,
                    self.state.fixed_end,
                    self.state.rot,
                    (way - np.asarray(self.state.cell[:2]))[None],
                )[0]
                if self.state.cell[2] == 0
                else np.inf
            )
            h = np.full(len(after), np.inf)
            on_floor: dict[tuple[int, int], list[int]] = {}
            for i, a in enumerate(after):
                if a.cell[2] == 0:
                    on_floor.setdefault((a.fixed_end, a.rot), []).append(i)
            for (end, rot), idx in on_floor.items():
                offsets = way - np.array([after[i].cell[:2] for i in idx])
                h[idx] = floor_steps(seed_type, end, rot, offsets)
            if np.isfinite(h).any():
                ref = here_h if np.isfinite(here_h) else float(np.min(h))
                score = np.where(np.isfinite(h), ref - h, -50.0) + 0.25 * score
        elif not mapped:
            # one step of look-ahead (end poses only): a step that leads nowhere along the
            # force loses to one that opens a second good step, which keeps metamodules such as
            # PAR from swinging between two cells
            for i in range(len(moves)):
                nxt = landing_cells(after[i], self.view)
                if len(nxt):
                    score[i] += 0.5 * max(0.0, float(((nxt - landing[i]) @ direction).max()))
        if self.previous_cell is not None:
            back = (moves.landing_cell == self.previous_cell).all(axis=1)
            score = score - 0.5 * back
        best_d = None
        if mapped:
            top = max(steps.values()) + 1
            cache = self._fold_cache(seed.foot)
            arrivals = []
            for i in np.flatnonzero(dist >= 0):
                d = int(dist[i])
                if (target, *self._pose_config(after[i])) in self._dead:
                    if d == 0:
                        score[i] -= 20.0 * (top + 1)
                    continue
                if d == 0:
                    arrivals.append(int(i))
                else:
                    score[i] += 20.0 * (top - d) + CHAIN_BONUS * chained[i]
                    # a pose visited again and again is a dead end for this metamodule: try
                    # another way round (its own memory only)
                    a = after[i]
                    score[i] -= REVISIT_COST * self._visits.get((a.fixed_end, a.rot, a.cell), 0)
                    best_d = d if best_d is None else min(best_d, d)
            # arriving is only worth it in a configuration the fold can start from: check the
            # most promising arrivals until one passes
            for i in sorted(arrivals, key=lambda k: -score[k]):
                a = after[i]
                if fold_plan(a, self.view, poses[(a.fixed_end, a.rot)], cache):
                    score[i] += 20.0 * (top + 1)
                    best_d = 0
                    break
            here_key = (self.state.fixed_end, self.state.rot, tuple(self.state.cell))
            chain_here = held.get(here_key, ())
            if not later and here_d is not None and 0 < here_d <= LOCAL_STEPS:
                # close in, plan the last steps exactly on what this metamodule knows (its own
                # configuration, the structure, its neighbours): the map counts poses only
                plan = self._local_plan(steps, poses, cache, chain_here, confirm)
                if plan is not None:
                    return plan
                if confirm:
                    # ours: a way in that only the neighbours block: ask them to make way
                    # (they step out of its cells and keep out of them), and wait for it; a
                    # way that stays blocked ends in the hand-over, as any lead without
                    # progress does. Turns only while it may still turn: a way that starts
                    # with a turn it may not make is blocked by no neighbour.
                    turn = self._turns < MAX_TURNS
                    with self._structure_only():
                        way_in = self._local_search(
                            steps, poses, {}, chain_here, turn=turn, shuffle=False
                        )
                    if way_in is not None and not way_in[3] & set(_cells(self._blocking)):
                        # free with the neighbours too (the search above tried other turns)
                        return self._first_move(way_in, confirm)
                    if way_in is not None and self._ask_way(target, way_in[3], now, out):
                        return Wait(RETRY_S, f"asking neighbours to make way into seed {target}")
                    dead = way_in is None and turn
                else:
                    near = np.abs(self._blocking - np.asarray(seed.foot)).max(axis=1) <= 5
                    dead = not near.any()
                # the map counts poses, not configurations: landed here in one from which no
                # way in exists (the chair's last seed: 300 s between map distances 1 and 6);
                # remembered when the structure alone is in the way (ours: found by planning
                # without the neighbours; the sofa's leader swung between map distances 1 and
                # 4 for 45 s, with neighbours near, and the hand-over passed the swing on)
                if dead:
                    self._dead.add((target, *self._pose_config(self.state)))
            closer = dist >= 0
            if here_d is not None:
                closer &= dist < here_d
            if (
                not later
                and here_d is not None
                and here_d > 0
                and chain_here
                and self.state.config not in chain_here
                and not (closer & chained).any()
                and self._turns < MAX_TURNS
            ):
                # off the map's chain: turn (foot kept) into a configuration it holds here
                turns = generate_moves(
                    self.state, self.view, targets=np.array(chain_here), require_landing=False
                )
                if len(turns):
                    self._turns += 1
                    return self._foot_move(
                        turns, int(np.argmin(turns.duration_s)), fold=False, confirm=confirm
                    )
            stuck = here_d is not None and (best_d is None or best_d >= here_d)
            if not later and stuck and self._turns < MAX_TURNS:
                turn = self._turn_towards(steps, here_d, poses, cache)
                if turn is not None:
                    return turn
            if confirm and not later and stuck:
                # ours: no step closer, but one that only the neighbours block: ask them to
                # make way (the crowd round the sofa's late seeds walled the leader in)
                step = self._step_in(target, steps, here_d, poses)
                if step is not None and self._ask_way(target, step, now, out):
                    return Wait(RETRY_S, f"asking neighbours to make way towards seed {target}")
        if later:
            away = np.linalg.norm(moves.landing_cell - np.asarray(seed.foot), axis=1)
            far = away >= STANDOFF_CELLS
            here_cells = self._seed_distance(target)
            inside = here_cells < STANDOFF_CELLS
            if inside and not far.any() and (away > here_cells).any():
                # no step reaches the stand-off from here (the table, seed 9: one that had
                # handed priority over hung under the top 1 cell below the seed for 180 s):
                # the step that lands farthest out
                far = away > here_cells
                score = away
            if not far.any() or (score[far].max() <= 0 and not inside):
                self._standoff_key = standoff_key
                return Wait(
                    STANDOFF_WAIT_S,
                    f"standing off seed {target}: another metamodule has priority",
                    wake=True,
                )
            # inside the stand-off (it had priority and handed it over): step out
            score = np.where(far, score, -np.inf)
        score = score + 1e-3 * self.rng.random(len(score))
        if confirm and now - self.last_step > UNJAM_S:
            pick = int(self.rng.integers(len(moves)))
        else:
            pick = int(np.argmax(score))
        return self._step_move(moves, pick, self.force.copy(), confirm)

    def _turn_towards(self, steps: dict, here_d: int, poses: dict, cache: dict) -> Move | None:
        """On the approach map but with no step closer: turn (foot kept) into a configuration
        from which a step closer is free: first those the map found here, then others in a
        seeded random order."""
        here = (self.state.fixed_end, self.state.rot, tuple(self.state.cell))
        known = np.array(self._map_configs().get(here, ()), dtype=np.int64)
        turns = generate_moves(self.state, self.view, require_landing=False)
        first = np.flatnonzero(np.isin(turns.target, known))
        rest = self.rng.permutation(np.flatnonzero(~np.isin(turns.target, known)))[:40]
        for i in np.concatenate([first, rest]).astype(int):
            turned = MetamoduleState(
                self.state.type_name,
                int(turns.target[i]),
                self.state.fixed_end,
                self.state.rot,
                self.state.cell,
            )
            nxt = generate_moves(turned, self.view)
            for k in range(len(nxt)):
                after = nxt.state(k)
                d = steps.get((after.fixed_end, after.rot, after.cell))
                if (
                    d == 0
                    and fold_plan(after, self.view, poses[(after.fixed_end, after.rot)], cache)
                    is None
                ):
                    continue
                if d is not None and d < here_d:
                    self._turns += 1
                    return self._foot_move(
                        turns, int(i), fold=False, confirm=self.strategy == OUR_STRATEGY
                    )
        return None

    def _local_plan(self, steps: dict, poses: dict, cache: dict, chain_here, confirm: bool):
        """The first transition of a sequence of at most LOCAL_STEPS steps, each to a pose the
        approach map puts closer, ending in a fold-ready arrival; a turn (foot kept) first
        if no sequence starts from the present configuration. None when none is found within
        LOCAL_NODES move generations."""
        found = self._local_search(steps, poses, cache, chain_here, self._turns < MAX_TURNS)
        return None if found is None else self._first_move(found, confirm)

    def _first_move(self, found: tuple, confirm: bool) -> Move:
        """The first transition of a way found by _local_search."""
        moves, k, turned, _ = found
        if turned:
            self._turns += 1
            return self._foot_move(moves, k, fold=False, confirm=confirm)
        return self._step_move(moves, k, self.force.copy(), confirm)

    def _local_search(
        self, steps: dict, poses: dict, cache: dict, chain_here, turn: bool, shuffle: bool = True
    ):
        """_local_plan's search in the present view: (moves, index, turned, cells) of the
        first transition (a turn when ``turned``) and the cells the whole way in sweeps
        (its steps and the fold's first transition), or None. Turns the map does not hold
        are tried in a seeded random order when ``shuffle``, else in the generator's order
        (the same way each time: a MakeWay asked again asks for the same cells)."""
        budget = [LOCAL_NODES]
        seen: set = set()

        def way(q: MetamoduleState, d: int) -> list | None:
            if d == 0:
                plan = fold_plan(q, self.view, poses[(q.fixed_end, q.rot)], cache)
                if plan is None:
                    return None
                return [] if plan[0] is None else [plan[0].cloud(plan[1])]
            if budget[0] <= 0:
                return None
            budget[0] -= 1
            moves = generate_moves(q, self.view)
            for k in self._closer(moves, steps, d):
                a = moves.state(k)
                key = (a.fixed_end, a.rot, a.cell, a.config)
                if key in seen:
                    continue
                seen.add(key)
                rest = way(a, steps[key[:3]])
                if rest is not None:
                    return [moves.cloud(k), *rest]
            return None

        def swept(first, rest: list) -> set:
            return set().union(*(set(_cells(c)) for c in [first, *rest]))

        here_d = steps[(self.state.fixed_end, self.state.rot, tuple(self.state.cell))]
        moves = generate_moves(self.state, self.view)
        for k in self._closer(moves, steps, here_d):
            a = moves.state(k)
            rest = way(a, steps[(a.fixed_end, a.rot, a.cell)])
            if rest is not None:
                return moves, k, False, swept(moves.cloud(k), rest)
        if not turn:
            return None
        turns = generate_moves(self.state, self.view, require_landing=False)
        known = np.isin(turns.target, np.array(chain_here, dtype=np.int64))
        rest = np.flatnonzero(~known)
        order = np.concatenate(
            [np.flatnonzero(known), (self.rng.permutation(rest) if shuffle else rest)[:LOCAL_TURNS]]
        )
        for i in order.astype(int):
            turned = MetamoduleState(
                self.state.type_name,
                int(turns.target[i]),
                self.state.fixed_end,
                self.state.rot,
                self.state.cell,
            )
            nxt = generate_moves(turned, self.view)
            for k in self._closer(nxt, steps, here_d):
                a = nxt.state(k)
                rest = way(a, steps[(a.fixed_end, a.rot, a.cell)])
                if rest is not None:
                    return turns, int(i), True, swept(turns.cloud(i), [nxt.cloud(k), *rest])
            if budget[0] <= 0:
                break
        return None

    def _ask_way(self, target: int, cells: set, now: float, out: list) -> bool:
        """Ours: broadcast a MakeWay for ``cells`` (again when the last one is MAKEWAY_S / 2
        old); whether to wait for it: until HANDOVER_S after the first request for the same
        cells, then the way counts as blocked for good and the decision goes on as usual."""
        cells = frozenset(cells - set(_cells(self.state.cells())))
        asked = self._asked
        if asked is None or asked[:2] != (target, cells):
            asked = self._asked = (target, cells, now, -np.inf)
        if now - asked[2] > HANDOVER_S:
            return False
        if now - asked[3] >= MAKEWAY_S / 2:
            self._asked = (target, cells, asked[2], now)
            out.append(MakeWay(self.id, now, target, cells, now + MAKEWAY_S, self._key()))
        return True

    def _step_in(self, target: int, steps: dict, here_d: int, poses: dict) -> set | None:
        """Ours: the cells of the first step the approach map puts closer that the structure
        alone leaves free (an arrival only if its fold is free too), or None."""
        with self._structure_only():
            moves = generate_moves(self.state, self.view)
            for k in self._closer(moves, steps, here_d):
                a = moves.state(k)
                if (target, *self._pose_config(a)) in self._dead:
                    continue
                if steps[(a.fixed_end, a.rot, a.cell)] == 0 and (
                    fold_plan(a, self.view, poses[(a.fixed_end, a.rot)]) is None
                ):
                    continue
                return set(_cells(moves.cloud(k)))
        return None

    def _way_asked(self, target: int, now: float) -> set:
        """Ours: cells that metamodules with priority over this one asked to be left free on
        their way into seed ``target`` (until the seed is taken or the request lapses)."""
        if not self.make_way:
            return set()  # every decision comes here: no priority key to work out for nothing
        mine = (self._key(), self.id)
        cells: set = set()
        for m in list(self.make_way.values()):
            if m.until < now or m.seed in self.taken:
                del self.make_way[m.sender]
            elif m.seed == target and (m.key, m.sender) < mine:
                cells |= m.cells
        return cells

    @staticmethod
    def _pose_config(a: MetamoduleState) -> tuple:
        return (a.fixed_end, a.rot, tuple(a.cell), a.config)

    @staticmethod
    def _closer(moves, steps: dict, d: int) -> list[int]:
        """Indices of ``moves`` that land on a pose the map puts closer than ``d``, closest
        first."""
        out = []
        for k in range(len(moves)):
            a = moves.state(k)
            dk = steps.get((a.fixed_end, a.rot, a.cell))
            if dk is not None and dk < d:
                out.append((dk, k))
        return [k for _, k in sorted(out)]

    def _fold_cache(self, foot) -> dict:
        """fold_plan's cache of turn-in configurations, kept across decisions while the cells
        this metamodule sees blocked around the seed do not change."""
        near = self._blocking[np.abs(self._blocking - np.asarray(foot)).max(axis=1) <= 5]
        key = (frozenset(self.filled), frozenset(_cells(near)))
        if len(self._fold_caches) > 64:
            self._fold_caches.clear()
        return self._fold_caches.setdefault(key, {})

    def _map_configs(self) -> dict:
        target = self.active_seed()
        seed = self._seed(target)
        return approach_states(
            self.recipe.type_name, seed.cells, seed.foot_face, self._earlier_cells(target)
        )[1]

    def _goal_keepout(self, target: int) -> np.ndarray:
        """Ours: cells of seeds not yet filled stay free, and so does the fold-in cloud of the
        active seed, which another metamodule is to take."""
        cells = [c for s in self.recipe.seeds if s.order not in self.filled for c in s.cells]
        active = self.active_seed()
        if active is not None:
            # the sofa: one that had handed priority over swung between stepping out of this
            # cloud (evacuate) and stepping back in (the stand-off's farthest step)
            cells.extend(_cells(fold_cloud(self.recipe.type_name, self._seed(active))))
        own = set(_cells(self.state.cells()))
        arr = np.array([c for c in cells if c not in own], dtype=np.int64).reshape(-1, 3)
        return arr[self.view.inside(arr)]

    def _poses(self, order: int) -> dict:
        """Arrival poses on seed ``order``'s connector from which it can be folded into."""
        seed = self._seed(order)
        return foldable_poses(
            self.recipe.type_name, seed.cells, seed.foot_face, self._earlier_cells(order)
        )

    def _fold(self, now: float, confirm: bool) -> Move | Wait:
        """Fold into the taken seed, turning first (foot kept) if the direct fold is blocked."""
        targets = self._poses(self.seed)[(self.state.fixed_end, self.state.rot)]
        plan = fold_plan(self.state, self.view, targets)
        if plan is None:
            return Wait(RETRY_S, f"cannot fold into seed {self.seed}: cloud blocked")
        moves, i, final = plan
        if moves is None:  # arrived folded: done on the spot
            return Move(
                self.state.config, "fold", self.state.cells(), 0.0, self.state, np.zeros(3), False
            )
        return self._foot_move(moves, i, fold=final, confirm=confirm)

    @contextlib.contextmanager
    def _structure_only(self):
        """The view without the neighbours this decision added to it."""
        self.view.remove(self._blocking, dockable=False)
        try:
            yield
        finally:
            self.view.add(self._blocking, dockable=False)

    def _can_fold(self, targets) -> bool:
        """Whether a fold into ``targets`` of at most two transitions is free of the structure
        (neighbours aside: they make way for a taker)."""
        with self._structure_only():
            return fold_plan(self.state, self.view, targets) is not None

    def _fold_cells(self) -> set:
        """Cells the fold sweeps, planned against the structure alone (no neighbours)."""
        targets = self._poses(self.seed)[(self.state.fixed_end, self.state.rot)]
        with self._structure_only():
            return self._plan_cells(targets)

    def _plan_cells(self, targets) -> set:
        plan = fold_plan(self.state, self.view, targets)
        if plan is None:
            return set(_cells(self._seed(self.seed).cells))
        moves, i, final = plan
        if moves is None:
            return set(_cells(self._seed(self.seed).cells))
        cells = set(_cells(moves.cloud(i)))
        if not final:
            turned = MetamoduleState(
                self.state.type_name,
                int(moves.target[i]),
                self.state.fixed_end,
                self.state.rot,
                self.state.cell,
            )
            rest = fold_plan(turned, self.view, targets)
            if rest is not None:
                cells |= set(_cells(rest[0].cloud(rest[1])))
        return cells | set(_cells(self._seed(self.seed).cells))

    def _evacuate(self, clear: set, target: int) -> Move | Wait:
        """Step out of cells a seed taker needs: fewest body cells left inside, then farthest."""
        moves = generate_moves(self.state, self.view)
        if len(moves) == 0:
            return Wait(RETRY_S, "in the way of a fold, with no step out")
        inside = np.array([len(set(_cells(c)) & clear) for c in moves.cells])
        away = np.linalg.norm(moves.landing_cell - np.asarray(self._seed(target).foot), axis=1)
        score = away - 10.0 * inside + 1e-3 * self.rng.random(len(moves))
        if inside.min() > 0 and self.strategy == OUR_STRATEGY:
            # no step gets all of it out: the step from which the next step leaves fewest
            # cells inside (one step at a time, the table's and the sofa's metamodules swung
            # between two poses in a MakeWay's cells, each step leaving one cell inside)
            score = score - 100.0 * self._inside_after(moves, clear, inside)
            if self.previous_cell is not None:
                score = score - 5.0 * (moves.landing_cell == self.previous_cell).all(axis=1)
        pick = int(np.argmax(score))
        return self._step_move(moves, pick, np.zeros(3), self.strategy == OUR_STRATEGY)

    def _inside_after(self, moves, clear: set, inside: np.ndarray) -> np.ndarray:
        """For each of ``moves`` (``inside``: its body cells in ``clear``), the fewest body
        cells in ``clear`` after one more step (``inside`` where it has none)."""
        best = inside.astype(float)
        for i in range(len(moves)):
            after = generate_moves(moves.state(i), self.view)
            best[i] = min((len(set(_cells(c)) & clear) for c in after.cells), default=best[i])
        return best

    @staticmethod
    def _step_move(moves, i: int, force: np.ndarray, confirm: bool) -> Move:
        """Move ``i`` of ``moves``: a step (the free end latches, the ends swap)."""
        return Move(
            int(moves.target[i]),
            "step",
            moves.cloud(i),
            float(moves.duration_s[i]),
            moves.state(i),
            force,
            confirm,
        )

    def _foot_move(self, moves, i: int, fold: bool, confirm: bool) -> Move:
        """A transition with the fixed end kept (no latch): the fold or a turn before it."""
        after = MetamoduleState(
            self.state.type_name,
            int(moves.target[i]),
            self.state.fixed_end,
            self.state.rot,
            self.state.cell,
        )
        kind = "fold" if fold else "turn"
        return Move(
            int(moves.target[i]),
            kind,
            moves.cloud(i),
            float(moves.duration_s[i]),
            after,
            np.zeros(3),
            confirm,
        )

    def confirm(self, move: Move, now: float) -> tuple[bool, list[Message]]:
        """Ours: go ahead unless an earlier reservation (or a tie with a lower id) overlaps."""
        mine = set(_cells(move.cloud))
        me = (self._reserve_time, self.id)
        for r in self.reserved.values():
            if r.until >= now and (r.time, r.sender) < me and r.cells & mine:
                return False, [Release(self.id, now)]
        # a neighbour heard only after deciding (at the start everyone decides at once)
        for t, n in self.heard.values():
            if t >= self._reserve_time and not n.done and set(n.cells) & mine:
                return False, [Release(self.id, now)]
        return True, []

    # ---------------------------------------------------------------- after moving
    def moved(self, move: Move, now: float) -> list[Message]:
        """The transition finished: the new end latched (or the fold is complete)."""
        out: list[Message] = []
        if move.kind == "step":
            self.previous_cell = tuple(self.state.cell)
            self._turns = 0
            a = move.after
            key = (a.fixed_end, a.rot, a.cell)
            self._visits[key] = self._visits.get(key, 0) + 1
        self.state = move.after
        self.last_step = now
        if move.fold:
            self.done = True
            out.append(SeedFilled(self.id, now, self.seed, _cells(self.state.cells())))
            self.filled.add(self.seed)
        if move.confirm:
            out.append(Release(self.id, now))
        out.append(self.status(now))
        return out

    def bumped(self, now: float) -> list[Message]:
        """The world stopped the transition (a collision): the metamodule stays where it was."""
        msgs: list[Message] = [self.status(now)]
        if self.strategy == OUR_STRATEGY:
            msgs.append(Release(self.id, now))
        return msgs
