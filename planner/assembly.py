"""Assembling a recipe: start layouts, the world around it, and one call that runs it."""

from __future__ import annotations

import dataclasses
import functools
import json
import pathlib

import numpy as np

from planner.configurations import config_table
from planner.force import STRATEGIES
from planner.kinematics import FOOT
from planner.lattice import ROTATIONS
from planner.lattice_world import AssemblyResult, LatticeWorld, WorldConfig
from planner.metamodule import FOOT_FACE
from planner.moves import MetamoduleState
from planner.occupancy import OccupancyGrid
from planner.seeds import MAP_MARGIN, approach_map

START_DISTANCE = 18
"""Default start: this many cells in -x from the goal's near edge (~20 Manhattan to seeds)."""
START_SPACING = 3
"""Cells between neighbouring metamodules at the start."""
FLOOR_MARGIN = 8


@functools.cache
def standing_pose(type_name: str, shape: str = "I") -> tuple[int, int]:
    """(config, rotation) of a metamodule standing straight up on a floor plate, foot fixed."""
    table = config_table(type_name)
    up = np.array([[0, 0, 0], [0, 0, 1], [0, 0, 2], [0, 0, 3]])
    for rot in range(24):
        if not (ROTATIONS[rot] @ FOOT_FACE == (0, 0, -1)).all():
            continue
        cells = table.cells[FOOT] @ ROTATIONS[rot].T
        hit = np.flatnonzero((cells == up).all(axis=(1, 2)))
        if len(hit):
            return int(hit[0]), rot
    raise AssertionError(f"{type_name} cannot stand straight up")


def default_starts(recipe, n: int | None = None, condition: int = 0) -> list[MetamoduleState]:
    """Metamodules standing straight (the paper's Fig. 5) in rows left of the goal.

    ``condition`` shifts the rows by 2 cells per step (the paper's "shifted by a few steps").
    """
    n = len(recipe.seeds) if n is None else n
    cells = np.array(recipe.cells)
    lo, hi = cells.min(axis=0), cells.max(axis=0)
    cfg, rot = standing_pose(recipe.type_name)
    per_row = 8
    mid_y = (lo[1] + hi[1]) // 2
    out = []
    for k in range(n):
        row, col = divmod(k, per_row)
        width = min(n - row * per_row, per_row)
        x = int(lo[0]) - START_DISTANCE - 2 * condition - START_SPACING * row
        y = int(mid_y) + START_SPACING * col - START_SPACING * (width - 1) // 2 + condition
        out.append(MetamoduleState(recipe.type_name, cfg, FOOT, rot, (x, y, 0)))
    return out


def world_grid(recipe, starts: list[MetamoduleState], obstacles=None, floor=None) -> OccupancyGrid:
    """The world box around goal and starts, its connector floor and obstacle cells."""
    pts = [np.array(recipe.cells)] + [s.cells() for s in starts]
    if obstacles is not None and len(obstacles):
        pts.append(np.asarray(obstacles))
    grid = OccupancyGrid.around(np.concatenate(pts), margin=FLOOR_MARGIN, height=14)
    if floor is None:
        lo, hi = grid.lo, grid.lo + grid.shape
        grid.set_floor(int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1]))
    else:
        grid.set_floor(*floor)
    if obstacles is not None and len(obstacles):
        grid.add(np.asarray(obstacles), dockable=False)
    return grid


def load_starts(path: str | pathlib.Path, type_name: str) -> list[MetamoduleState]:
    """Read a start file: {"format": "roombots-start", "version": 1, "metamodules":
    [{"foot": [i, j, 0]} or {"foot": [...], "config": c, "rot": r, "fixed_end": e}, ...]}."""
    try:
        obj = json.loads(pathlib.Path(path).read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise ValueError(f"start file {path}: {exc}") from exc
    if not isinstance(obj, dict) or obj.get("format") != "roombots-start":
        raise ValueError('start file: "format" must be "roombots-start"')
    if obj.get("version") != 1:
        raise ValueError('start file: "version" must be 1')
    mms = obj.get("metamodules")
    if not isinstance(mms, list) or not mms or len(mms) > 1000:
        raise ValueError('start file: "metamodules" must be a list of 1 to 1000 entries')
    cfg0, rot0 = standing_pose(type_name)
    out = []
    for n, m in enumerate(mms):
        where = f"start file: metamodules[{n}]"
        if not isinstance(m, dict):
            raise ValueError(f"{where} must be an object")
        foot = m.get("foot")
        if (
            not isinstance(foot, list)
            or len(foot) != 3
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in foot)
            or max(abs(v) for v in foot) > 10000
        ):
            raise ValueError(f"{where}.foot must be 3 integers [i, j, k] of size <= 10000")
        cfg, rot, end = m.get("config", cfg0), m.get("rot", rot0), m.get("fixed_end", FOOT)
        for key, val, top in (("config", cfg, 1295), ("rot", rot, 23), ("fixed_end", end, 1)):
            if not isinstance(val, int) or isinstance(val, bool) or not 0 <= val <= top:
                raise ValueError(f"{where}.{key} must be an integer 0..{top}, got {val!r}")
        out.append(MetamoduleState(type_name, cfg, end, rot, tuple(foot)))
    return out


GROUP_MAX = 6
"""approach_order's regrouping: at most this many seeds placed anew ..."""
GROUP_LOOKUPS = 64
"""... with at most this many map look-ups for their order."""


class _OutOfBudget(Exception):
    """approach_order ran out of map look-ups."""


def _opens_to_floor(steps: dict, lo: np.ndarray, hi: np.ndarray, seed_cells) -> bool:
    """Whether an approach map reaches the open floor: it holds a floor pose outside the goal's
    box (x, y) that its breadth-first search found at its rim, beyond MAP_MARGIN cells of the
    seed (so joined to the floor beyond the map). A floor pose inside the rim need not be
    enterable from the floor: in a room of two cube stools a seed between two placed ones had
    one, one step from its arrival, reached only from the top of the structure, and nobody got
    in."""
    seed = np.asarray(seed_cells)
    rim_lo = seed.min(axis=0)[:2] - MAP_MARGIN
    rim_hi = seed.max(axis=0)[:2] + MAP_MARGIN
    for _, _, c in steps:
        if c[2] != 0 or (lo[0] <= c[0] <= hi[0] and lo[1] <= c[1] <= hi[1]):
            continue
        if not (rim_lo[0] <= c[0] <= rim_hi[0] and rim_lo[1] <= c[1] <= rim_hi[1]):
            return True
    return False


def approach_order(recipe, budget: int | None = None):
    """The recipe with its seeds reordered, if needed, so that each seed's approach map (with
    the seeds before it in place) reaches the open floor. Precomputed, like the recipe; the
    controllers only read the order.

    A forward pass in the recipe's order (every seed after its support): the lowest ready seed
    whose map opens is placed next. A ready seed whose map does not open was closed in by seeds
    placed before it (the table's top: a seed walled in on two sides by its neighbours has a
    map of 28 poses, none on the floor), so it is repaired at once: moved, with those of its
    supports placed since, to the latest earlier position where they all open (a binary search
    over positions), and the pass goes on from there (the seeds after it are checked again with
    it in place). The recipe unchanged when it already works or no order is found within
    ``budget`` map look-ups."""
    seeds = recipe.seeds
    n = len(seeds)
    cells = np.array(recipe.cells)
    lo, hi = cells.min(axis=0)[:2], cells.max(axis=0)[:2]
    budget = 12 * n + 16 if budget is None else budget
    tried = [0]
    memo: dict = {}

    def opens(k: int, placed: list) -> bool:
        key = (k, frozenset(placed))
        if key not in memo:
            if tried[0] >= budget:
                raise _OutOfBudget
            tried[0] += 1
            earlier = tuple(c for i in placed for c in seeds[i].cells)
            s = seeds[k]
            memo[key] = _opens_to_floor(
                approach_map(recipe.type_name, s.cells, s.foot_face, earlier), lo, hi, s.cells
            )
        return memo[key]

    def supports(k: int) -> set:
        out = set()
        while seeds[k].support >= 0:
            k = seeds[k].support
            out.add(k)
        return out

    def chain_at(k: int, order: list, pos: int) -> list | None:
        """k and its supports placed at ``pos`` or later, if their maps all open placed at
        ``pos`` (in this order), else None."""
        up = supports(k)
        chain = [a for a in order[pos:] if a in up] + [k]
        for i, c in enumerate(chain):
            if not opens(c, order[:pos] + chain[:i]):
                return None
        return chain

    boxes = [(np.min(s.cells, axis=0), np.max(s.cells, axis=0)) for s in seeds]

    def touching(a: int, b: int) -> bool:
        """Seeds a and b have cells within one cell of each other (their boxes, x y z)."""
        return bool(
            (boxes[a][0] <= boxes[b][1] + 1).all() and (boxes[b][0] <= boxes[a][1] + 1).all()
        )

    def regroup(k: int, order: list) -> list | None:
        """k closed in for good (the repairs undo each other): the order with k and the placed
        seeds touching it (and those resting on them) placed anew, in an order found by a
        depth-first search in which every map opens, where the first of them stood; the seeds
        after them are checked again. In a room of two cube stools only 2 of the 24 orders of a
        stool's four seeds open."""
        group = {k}
        grow = True
        while grow:
            grow = False
            for a in order:
                if a not in group and (
                    any(touching(a, b) for b in group) or seeds[a].support in group
                ):
                    group.add(a)
                    grow = True
            if len(group) > GROUP_MAX:
                return None
        at = min([order.index(a) for a in group if a in order] + [len(order)])
        head = [a for a in order[:at] if a not in group]
        tail = [a for a in order[at:] if a not in group]
        dead: set = set()
        start = tried[0]

        def dfs(placed: list, left: frozenset) -> list | None:
            if not left:
                return placed
            if left in dead or tried[0] - start > GROUP_LOOKUPS:
                return None
            for m in sorted(left):
                sup = seeds[m].support
                if (sup < 0 or sup in placed) and opens(m, placed):
                    found = dfs(placed + [m], left - {m})
                    if found is not None:
                        return found
            dead.add(left)
            return None

        new = dfs(head, frozenset(group))
        if new is None:
            return None
        for a in tail:
            if not opens(a, new):
                return None
            new = new + [a]
        return new

    order: list[int] = []
    stuck: set = set()
    repaired: set = set()
    regrouped: set = set()
    try:
        while len(order) < n:
            ready = [
                k
                for k in range(n)
                if k not in order and (seeds[k].support < 0 or seeds[k].support in order)
            ]
            pick = None
            for k in ready:
                if k in stuck:
                    continue
                if opens(k, order):
                    pick = k
                    break
                if (k, tuple(order)) in repaired or tried[0] >= budget:
                    # repairs that undo each other (two seeds closing each other in)
                    fixed = None
                    if k not in regrouped and tried[0] < budget:
                        regrouped.add(k)
                        fixed = regroup(k, order)
                    if fixed is None:
                        stuck.add(k)
                        continue
                    order = fixed
                    stuck.clear()
                    pick = -1
                    break
                repaired.add((k, tuple(order)))
                tried[0] += 1  # a repair counts as a look-up: the pass ends
                # closed in: the latest earlier position where it (and its supports) open
                good, bad = -1, len(order)
                while bad - good > 1:
                    mid = (good + bad) // 2
                    if chain_at(k, order, mid) is None:
                        bad = mid
                    else:
                        good = mid
                if good < 0:
                    stuck.add(k)
                    continue
                order = order[:good] + chain_at(k, order, good)
                stuck.clear()
                pick = -1
                break
            if pick is None:
                return recipe
            if pick >= 0:
                order.append(pick)
    except _OutOfBudget:
        return recipe
    if order == list(range(n)):
        return recipe
    new = {old: i for i, old in enumerate(order)}
    renumbered = tuple(
        dataclasses.replace(
            seeds[old], order=i, support=new[seeds[old].support] if seeds[old].support >= 0 else -1
        )
        for i, old in enumerate(order)
    )
    return dataclasses.replace(recipe, seeds=renumbered)


def run_assembly(
    recipe,
    strategy: str = "reserve",
    seed: int = 0,
    starts: list[MetamoduleState] | None = None,
    condition: int = 0,
    config: WorldConfig | None = None,
    obstacles=None,
    check: bool = False,
    progress=None,
    on_transition=None,
    reorder: bool = True,
) -> AssemblyResult:
    """Assemble ``recipe`` in the lattice world; same inputs and seed give the same result.

    ``on_transition(record)`` is called with every TransitionRecord as it is computed.
    ``reorder``: build in approach_order(recipe) (seeds filled in that order)."""
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown strategy {strategy!r}; valid: {', '.join(STRATEGIES)}")
    if reorder:
        recipe = approach_order(recipe)
    starts = default_starts(recipe, condition=condition) if starts is None else starts
    if len(starts) < len(recipe.seeds):
        raise ValueError(
            f"{len(recipe.seeds)} seeds need at least as many metamodules, got {len(starts)}"
        )
    grid = world_grid(recipe, starts, obstacles)
    config = WorldConfig() if config is None else config
    world = LatticeWorld(recipe, starts, strategy, grid, np.random.default_rng(seed), config, check)
    return world.run(progress, on_transition)
