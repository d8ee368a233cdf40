"""A recipe's build plan (planner.io.plan_format) from a lattice assembly run of it."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from planner.control.force import StrategyName
from planner.io.plan_format import plan_to_json
from planner.recipes.for_assembly import buildable_recipe
from planner.worlds.assemble import run_assembly

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe


def build_plan(
    recipe: Recipe,
    strategy: StrategyName = "reserve",
    seed: int = 0,
    note: Callable[[str], None] | None = None,
) -> tuple[Recipe, dict[str, Any]]:
    """The recipe as built and its plan. The recipe is built in an order in which every seed
    can be reached from the floor, as `roombots assemble` builds it; one with no such order is
    replaced by another cover of the same cells (``note`` is told). Raises RecipeError when no
    cover is buildable, ValueError when the run does not fill every seed."""

    def said(cover: int, message: str) -> None:
        if note is not None:
            note(message)

    built, _ = buildable_recipe(recipe, progress=said)
    result = run_assembly(built, strategy, seed, reorder=False)
    return built, plan_to_json(built, result, strategy, seed)


__all__ = ["build_plan"]
