"""Build plans (`roombots-plan`, version 1; docs/formats.md, planner/io/schemas/plan.schema.json).

A build plan is what someone with real modules needs to build a recipe: per metamodule its start,
its moves in order (transition kind, the four cells before and after, start time and duration)
and the seed it ends in, taken from a lattice assembly run (planner.worlds.assemble). Moves that
a collision stopped are left out when they changed nothing; ``replay_plan`` follows the moves and
returns the cells the metamodules end in, checking that every move starts where the last ended.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from planner.io.formats import FormatError
from planner.navigation.moves import MetamoduleState

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe
    from planner.worlds.results import AssemblyResult

PLAN_FORMAT = "roombots-plan"
PLAN_VERSION = 1

Cell = list[int]


def _cells(cells: Sequence[Sequence[int]]) -> list[Cell]:
    return [[int(v) for v in c] for c in cells]


def _key(cells: Sequence[Sequence[int]]) -> frozenset[tuple[int, ...]]:
    return frozenset(tuple(int(v) for v in c) for c in cells)


def plan_to_json(
    recipe: Recipe, result: AssemblyResult, strategy: str, seed: int
) -> dict[str, Any]:
    """The build plan of ``recipe`` from its assembly ``result`` (run with ``strategy`` and
    random ``seed``). Raises ValueError when the run did not fill every seed."""
    if not result.success:
        raise ValueError(
            f"the assembly did not finish: {result.deadlock or 'not every seed filled'}"
        )
    seed_of = {_key(s.cells): s.order for s in recipe.seeds}
    metamodules: list[dict[str, Any]] = []
    for m, start in enumerate(result.starts):
        i, j, k = start["cell"]
        state = MetamoduleState(
            start["type"], start["config"], start["fixed_end"], start["rot"], (i, j, k)
        )
        metamodules.append(
            {
                "id": m,
                "start": dict(start),
                "start_cells": _cells(state.cells().tolist()),
                "moves": [],
            }
        )
    # the trace's cells_before are sorted; a plan gives them in chain order, as they stand
    current = {mm["id"]: mm["start_cells"] for mm in metamodules}
    for t in result.trace:
        if t.collided and _key(t.cells_before) == _key(t.cells_after):
            continue
        before = current[t.metamodule]
        if _key(before) != _key(t.cells_before):
            before = _cells(t.cells_before)
        current[t.metamodule] = _cells(t.cells_after)
        metamodules[t.metamodule]["moves"].append(
            {
                "kind": t.kind,
                "t_start_s": round(t.t_start, 3),
                "duration_s": round(t.t_end - t.t_start, 3),
                "target_config": t.target,
                "cells_before": before,
                "cells_after": current[t.metamodule],
            }
        )
    for mm in metamodules:
        final = mm["moves"][-1]["cells_after"] if mm["moves"] else mm["start_cells"]
        mm["final_cells"] = final
        mm["seed"] = seed_of.get(_key(final), -1)
    return {
        "format": PLAN_FORMAT,
        "version": PLAN_VERSION,
        "name": recipe.name,
        "type": recipe.type_name,
        "pitch_m": recipe.pitch_m,
        "strategy": strategy,
        "random_seed": seed,
        "duration_s": round(result.sim_time_s, 3),
        "moves_total": sum(len(mm["moves"]) for mm in metamodules),
        "seeds": [
            {"order": s.order, "shape": s.shape, "cells": _cells(s.cells)} for s in recipe.seeds
        ],
        "metamodules": metamodules,
    }


def replay_plan(obj: dict[str, Any]) -> list[Cell]:
    """The cells the plan's metamodules end in, sorted, after following every move in the order
    of its start time. Raises FormatError (naming the metamodule and move) when a move does not
    start where its metamodule stands, or a metamodule does not end in the seed the plan says."""
    if obj.get("format") != PLAN_FORMAT or obj.get("version") != PLAN_VERSION:
        raise FormatError("format", f"not a {PLAN_FORMAT} version {PLAN_VERSION} file")
    seeds = {s["order"]: _key(s["cells"]) for s in obj["seeds"]}
    where = {mm["id"]: _key(mm["start_cells"]) for mm in obj["metamodules"]}
    moves = [
        (mv["t_start_s"], mm["id"], n, mv)
        for mm in obj["metamodules"]
        for n, mv in enumerate(mm["moves"])
    ]
    for _, m, n, mv in sorted(moves, key=lambda x: (x[0], x[1], x[2])):
        if _key(mv["cells_before"]) != where[m]:
            raise FormatError(f"metamodules[{m}].moves[{n}]", "does not start where it stands")
        where[m] = _key(mv["cells_after"])
    out: list[Cell] = []
    for mm in obj["metamodules"]:
        if mm["seed"] >= 0 and seeds.get(mm["seed"]) != where[mm["id"]]:
            raise FormatError(f"metamodules[{mm['id']}].seed", f"does not end in seed {mm['seed']}")
        if mm["seed"] >= 0:
            out += [list(c) for c in where[mm["id"]]]
    return sorted(out)


__all__ = ["PLAN_FORMAT", "PLAN_VERSION", "plan_to_json", "replay_plan"]
