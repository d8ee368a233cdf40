"""Adaptive runs from a plan to a result: a room built at once, a piece reshaped or moved, and
faults drawn by the seed (docs/adaptive.md). Each run goes through an Engine (the lattice
world here, MuJoCo's from sim.assembly), and reports the usual result fields plus its own."""

from __future__ import annotations

import dataclasses
import functools
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from planner.adaptive.engine import (
    Engine,
    OnTransition,
    Progress,
    WorldJob,
    WorldRun,
    lattice_engine,
    stacked,
)
from planner.adaptive.pieces import joined, room_plan
from planner.adaptive.reshape import ReshapePlan, floor_box, leaving_ways, plan_reshape
from planner.control.force import StrategyName
from planner.control.knowledge import SeedMaps
from planner.control.params import DEFAULT_PARAMS, ControllerParams
from planner.control.roles import Plan, Role
from planner.navigation.moves import MetamoduleState
from planner.recipes.build_order import disassembly_order
from planner.recipes.solver import Cell, Recipe
from planner.worlds.results import AssemblyResult

FAULT_FIRST_S = 10.0
"""Faults fall between this time ..."""
FAULT_PER_SEED_S = 15.0
"""... and this much per seed to fill later (about the run's length; s)."""


@dataclass(frozen=True)
class AdaptiveResult:
    """A room's, a reshape's or a faulty assembly's result."""

    result: AssemblyResult
    """The whole run (every metamodule, every piece)."""
    fields: dict[str, Any] = field(default_factory=dict)
    """What this kind of run reports beside the usual fields (pieces, kept_metamodules,
    moves_from_scratch, failures, ...)."""

    @property
    def success(self) -> bool:
        return self.result.success

    def to_json(self, with_trace: bool = False) -> dict[str, Any]:
        out = self.result.as_json(with_trace=with_trace)
        out.update(self.fields)
        return out


def draw_faults(fail: int, metamodules: int, seed: int, seeds_to_fill: int) -> dict[int, float]:
    """``fail`` metamodules and the times (s) they stop, drawn from the run's seed (a generator
    of its own: the world's draws are the same with and without faults)."""
    if fail < 0 or fail > metamodules:
        raise ValueError(f"fail must be 0 to {metamodules} (the metamodules), got {fail}")
    if fail == 0:
        return {}
    rng = np.random.default_rng([int(seed), 0xFA17])
    who = rng.choice(metamodules, size=fail, replace=False)
    last = FAULT_FIRST_S + FAULT_PER_SEED_S * max(1, seeds_to_fill)
    when = rng.uniform(FAULT_FIRST_S, last, size=fail)
    return {int(i): round(float(t), 3) for i, t in zip(who, when, strict=True)}


def closed_by_dead(recipe: Recipe, run: WorldRun) -> list[dict[str, Any]]:
    """The seeds left unfilled that no controller could fill: a dead metamodule (not in the
    furniture) stands in the seed's cells, or the seed's approach map searched round the dead
    holds no step from the floor (every way up goes through one)."""
    dead = {i: run.states[i].cells() for i in run.dead if i not in run.done and i < len(run.states)}
    if not dead:
        return []
    filled = set(run.seed_of.values())
    maps = SeedMaps(recipe, dead)
    taken = {tuple(int(v) for v in c) for cells in dead.values() for c in cells}
    out: list[dict[str, Any]] = []
    for seed in recipe.seeds:
        if seed.order in filled:
            continue
        inside = sorted(taken & {tuple(int(v) for v in c) for c in seed.cells})
        if inside:
            out.append({"seed": seed.order, "why": "a dead metamodule in its cells"})
        elif maps.blocked(seed.order) and not any(
            d > 0 and cell[2] == 0 for (_, _, cell), d in maps.approach_map(seed.order).items()
        ):
            out.append({"seed": seed.order, "why": "every way up goes through a dead one"})
    return out


def failure_report(
    run: WorldRun,
    faults: dict[int, float],
    claims: dict[int, int] | None = None,
    recipe: Recipe | None = None,
) -> dict[str, Any]:
    """Per run: the faults injected, those that happened (and where the dead ended up), the
    seeds taken again (taken by two, or given by the plan to one that stopped and filled by
    another), whether the run finished and why not, and (given the ``recipe``) the seeds the
    dead closed for good (``closed_by_dead``)."""
    filler = {s: i for i, s in run.seed_of.items()}
    given = {s for s, i in (claims or {}).items() if i in run.dead and filler.get(s, i) != i}
    taken = {s for s, who in run.takers.items() if len(who) > 1}
    return {
        "injected": len(faults),
        "metamodules": sorted(faults),
        "times_s": [faults[i] for i in sorted(faults)],
        "stopped": sorted(run.dead),
        "in_furniture": sorted(i for i in run.dead if i in run.done),
        "seeds_retaken": len(taken | given),
        "finished": run.result.success,
        "why": None if run.result.success else run.result.deadlock,
        "closed_by_dead": []
        if run.result.success or recipe is None
        else closed_by_dead(recipe, run),
    }


def _watching(params: ControllerParams, fail: int) -> ControllerParams:
    return dataclasses.replace(params, fault_watch=True) if fail else params


def run_pieces(
    recipes: Sequence[Recipe],
    names: Sequence[str],
    pool: Sequence[MetamoduleState],
    strategy: StrategyName = "reserve",
    seed: int = 0,
    fail: int = 0,
    params: ControllerParams = DEFAULT_PARAMS,
    engine: Engine = lattice_engine,
    obstacles: np.ndarray | None = None,
    floor: tuple[int, int, int, int] | None = None,
    progress: Progress | None = None,
    on_transition: OnTransition | None = None,
) -> AdaptiveResult:
    """Build every piece at once (one recipe each, in world cells, in build order) from the
    storage metamodules ``pool`` (the first ones: a metamodule per seed and ``fail`` spares)."""
    room = joined(recipes)
    need = len(room.seeds) + fail
    if len(pool) < need:
        raise ValueError(f"storage holds {len(pool)} metamodules, {need} are needed")
    starts = tuple(pool[:need])
    homes = room_plan(recipes, starts[: len(room.seeds)]).roles
    plan = Plan(roles=tuple(homes) + (Role(),) * fail)
    faults = draw_faults(fail, need, seed, len(room.seeds))
    job = WorldJob(
        room,
        starts,
        plan,
        strategy,
        seed,
        _watching(params, fail),
        faults,
        around=stacked([np.array([s.cell for s in pool])]),
        obstacles=obstacles,
        floor=floor,
    )
    run = engine(job, progress, on_transition)
    fields: dict[str, Any] = {"pieces": _pieces(room, names, run)}
    if fail:
        fields["failures"] = failure_report(run, faults, recipe=room)
    return AdaptiveResult(run.result, fields)


def _pieces(room: Recipe, names: Sequence[str], run: WorldRun) -> dict[str, dict[str, Any]]:
    """Per piece: its seeds, those filled, and the moves of the metamodules folded into it."""
    groups = room.groups or (0,) * len(room.seeds)
    filled = {s for s in run.seed_of.values()}
    moves = run.result.moves_per_metamodule
    out: dict[str, dict[str, Any]] = {}
    for g, name in enumerate(names):
        mine = [s.order for s in room.seeds if groups[s.order] == g]
        done = [s for s in mine if s in filled]
        out[name] = {
            "seeds": len(mine),
            "seeds_filled": len(done),
            "success": len(done) == len(mine),
            "moves": sum(moves[i] for i, s in run.seed_of.items() if groups[s] == g),
        }
    return out


def storage_beside(old: Recipe, new_cells: Sequence[Cell], fail: int = 0) -> list[MetamoduleState]:
    """A reshape's storage strip without a room (planner.worlds.starts.rows_beside, beside the
    old and the new piece): two places for each metamodule that may leave or arrive (the old
    seeds, a quarter of the new cells, the ``fail`` spares) and 8 more."""
    from planner.worlds.starts import rows_beside

    every = np.array(list(old.cells) + [tuple(c) for c in new_cells])
    return rows_beside(every, old.type_name, 2 * (len(old.seeds) + len(new_cells) // 4 + fail) + 8)


def run_reshape(
    old: Recipe,
    new_cells: Sequence[Cell],
    pool: Sequence[MetamoduleState],
    strategy: StrategyName = "reserve",
    seed: int = 0,
    fail: int = 0,
    params: ControllerParams = DEFAULT_PARAMS,
    engine: Engine = lattice_engine,
    baseline: bool = True,
    obstacles: np.ndarray | None = None,
    floor: tuple[int, int, int, int] | None = None,
    progress: Progress | None = None,
    on_transition: OnTransition | None = None,
) -> AdaptiveResult:
    """Turn the built piece ``old`` into ``new_cells`` (world cells) with the storage strip
    ``pool``: its first metamodules are storage's, the rest of its places free slots to park
    in. ``baseline``: also measure ``moves_from_scratch`` (take it all apart to storage, build
    the new piece from there) by running it."""
    slots = [s.cell for s in pool]
    rp = _plan(old, _cells(new_cells), tuple(pool), fail, _cells(obstacles), floor)
    n = len(rp.starts)
    faults = draw_faults(fail, n, seed, len(rp.recipe.seeds) - len(rp.kept))
    around = stacked([np.array(old.cells), np.array(slots)])
    job = WorldJob(
        rp.recipe,
        rp.starts,
        rp.plan,
        strategy,
        seed,
        _watching(params, fail),
        faults,
        around=around,
        obstacles=obstacles,
        floor=floor,
    )
    run = engine(job, progress, on_transition)
    moves = run.result.moves_per_metamodule
    fields: dict[str, Any] = {
        "kept_metamodules": len(rp.kept),
        "moved_metamodules": sum(1 for m in moves if m > 0),
        "leaving_metamodules": len(rp.leaving),
        "from_storage": rp.from_storage,
        "to_storage": rp.to_storage,
        "parked": sum(
            1 for i, r in enumerate(rp.plan.roles) if r.park is not None and i in run.parked
        ),
    }
    if fail:
        fields["failures"] = failure_report(run, faults, rp.plan.claims, rp.recipe)
    if baseline:
        fields.update(
            from_scratch(old, rp.recipe, pool, strategy, seed, params, engine, obstacles, floor)
        )
    return AdaptiveResult(run.result, fields)


def _cells(cells) -> tuple[Cell, ...]:
    if cells is None:
        return ()
    return tuple((int(c[0]), int(c[1]), int(c[2])) for c in np.asarray(cells).reshape(-1, 3))


@functools.lru_cache(maxsize=16)
def _plan(old: Recipe, new_cells, pool, spares: int, obstacles, floor) -> ReshapePlan:
    """plan_reshape, once per reshape (a plan does not depend on the run's seed: a series of
    seeds plans once); the storage strip's second half holds the parking slots."""
    slots = [s.cell for s in pool]
    blocked = np.array(obstacles, dtype=np.int64).reshape(-1, 3) if obstacles else None
    return plan_reshape(
        old,
        list(new_cells),
        pool,
        slots[len(slots) // 2 :],
        spares=spares,
        obstacles=blocked,
        floor=floor,
    )


@functools.lru_cache(maxsize=16)
def _ways(old: Recipe, leaving, clear_of, obstacles, floor):
    blocked = np.array(obstacles, dtype=np.int64).reshape(-1, 3)
    return leaving_ways(old, list(leaving), [], list(clear_of), blocked, floor)


def from_scratch(
    old: Recipe,
    new: Recipe,
    pool: Sequence[MetamoduleState],
    strategy: StrategyName = "reserve",
    seed: int = 0,
    params: ControllerParams = DEFAULT_PARAMS,
    engine: Engine = lattice_engine,
    obstacles: np.ndarray | None = None,
    floor: tuple[int, int, int, int] | None = None,
) -> dict[str, Any]:
    """The baseline a reshape is measured against, by running it: every metamodule of ``old``
    leaves and parks in storage (the free slots of ``pool`` after the ones storage holds),
    then ``new`` is built from storage as a plain assembly."""
    obstacles_ = np.zeros((0, 3), np.int64) if obstacles is None else np.asarray(obstacles)
    order = disassembly_order(old).order
    if order is None:
        return {
            "moves_from_scratch": None,
            "from_scratch_note": "the old piece cannot be taken apart",
        }
    leaving = list(order)[::-1]
    slots = [s.cell for s in pool]
    park = slots[len(slots) // 2 :]
    clear_of = [floor_box(old.cells), floor_box(new.cells)]
    ways = _ways(old, tuple(leaving), tuple(clear_of), _cells(obstacles_), floor)
    turn = {k: n for n, k in enumerate(leaving)}
    roles = tuple(
        Role(leave=ways[turn[s.order]], turn=turn[s.order], park=park[turn[s.order]])
        for s in old.seeds
    )
    starts = tuple(ways[turn[s.order]][0] for s in old.seeds)
    empty = dataclasses.replace(old, seeds=(), name="taken apart")
    around = stacked([np.array(old.cells), np.array(slots), np.array(new.cells)])
    apart = engine(
        WorldJob(
            empty,
            starts,
            Plan(roles=roles, leavers=len(leaving)),
            strategy,
            seed,
            params,
            around=around,
            obstacles=obstacles,
            floor=floor,
        )
    )
    missing = max(0, len(new.seeds) - len(old.seeds))
    starts2 = tuple(apart.states) + tuple(pool[:missing])
    build = engine(
        WorldJob(
            new,
            starts2,
            Plan(roles=(Role(),) * len(starts2)),
            strategy,
            seed,
            params,
            around=around,
            obstacles=obstacles,
            floor=floor,
        )
    )
    return {
        "moves_from_scratch": apart.result.moves_total + build.result.moves_total,
        "from_scratch": {
            "taken_apart": apart.result.success,
            "moves_taking_apart": apart.result.moves_total,
            "built": build.result.success,
            "moves_building": build.result.moves_total,
        },
    }


__all__ = [
    "AdaptiveResult",
    "draw_faults",
    "closed_by_dead",
    "failure_report",
    "from_scratch",
    "run_pieces",
    "run_reshape",
    "storage_beside",
]
