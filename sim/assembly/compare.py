"""Lattice world against MuJoCo world: the same recipe, strategy and seeds, success compared.

The two worlds share the controllers and the seeded start but not the timing (the lattice world
draws durations, physics produces them), so the runs diverge after the first moves; what should
agree is whether the recipe assembles. ``compare_worlds`` reports, per seed, both outcomes and
why a run failed (the dead-lock reason, a collision count, a physical failure).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypedDict

from planner.control.force import StrategyName
from planner.control.params import DEFAULT_PARAMS, ControllerParams
from planner.navigation.moves import MetamoduleState
from planner.worlds.assemble import run_assembly
from sim.assembly.params import AssemblyPhysics
from sim.assembly.world import run_mujoco_assembly

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe


@dataclass(frozen=True)
class WorldsRow:
    seed: int
    lattice: dict[str, Any]
    """The lattice world's result (AssemblyResult.as_json)."""
    mujoco: dict[str, Any]
    """The MuJoCo world's result (MujocoAssemblyResult.as_json)."""

    @property
    def agree(self) -> bool:
        return self.lattice["success"] == self.mujoco["success"]

    def why(self) -> str:
        """Why the worlds differ (empty when they agree)."""
        if self.agree:
            return ""
        bad = self.mujoco if not self.mujoco["success"] else self.lattice
        world = "mujoco" if bad is self.mujoco else "lattice"
        reason = bad.get("failure") or bad["deadlock"]
        return f"{world} failed at seed {bad['seeds_filled']}: {reason}"


class RowJson(TypedDict):
    seed: int
    lattice: dict[str, Any]
    mujoco: dict[str, Any]
    agree: bool
    why: str


class ComparisonJson(TypedDict):
    recipe: str
    type: str
    strategy: str
    runs: int
    agreement: float
    """Fraction of the seeds on which both worlds succeed or both fail."""
    lattice_success: float
    mujoco_success: float
    rows: list[RowJson]


def compare_worlds(
    recipe: Recipe,
    strategy: StrategyName = "reserve",
    seeds: range | list[int] = range(20),
    starts: list[MetamoduleState] | None = None,
    condition: int = 0,
    physics: AssemblyPhysics | None = None,
    progress: Callable[[WorldsRow], None] | None = None,
    params: ControllerParams = DEFAULT_PARAMS,
) -> ComparisonJson:
    """Run both worlds for each seed, with the same controller ``params``; ``progress(row)``
    after each."""
    rows = []
    for seed in seeds:
        lat = run_assembly(recipe, strategy, seed, starts, condition, params=params).as_json()
        muj = run_mujoco_assembly(
            recipe, strategy, seed, starts, condition, physics=physics, params=params
        )
        rows.append(WorldsRow(int(seed), lat, muj.as_json()))
        if progress is not None:
            progress(rows[-1])
    n = max(len(rows), 1)
    return {
        "recipe": recipe.name,
        "type": recipe.type_name,
        "strategy": strategy,
        "runs": len(rows),
        "agreement": sum(r.agree for r in rows) / n,
        "lattice_success": sum(r.lattice["success"] for r in rows) / n,
        "mujoco_success": sum(r.mujoco["success"] for r in rows) / n,
        "rows": [
            {
                "seed": r.seed,
                "lattice": r.lattice,
                "mujoco": r.mujoco,
                "agree": r.agree,
                "why": r.why(),
            }
            for r in rows
        ],
    }


__all__ = ["ComparisonJson", "RowJson", "WorldsRow", "compare_worlds"]
