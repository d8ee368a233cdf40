"""Assembling a recipe in the lattice world: the one call, from a recipe and a seed."""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np

from planner.control.controller import Controller
from planner.control.force import STRATEGIES, StrategyName
from planner.control.params import DEFAULT_PARAMS, ControllerParams
from planner.control.roles import Plan
from planner.navigation.moves import MetamoduleState
from planner.recipes.build_order import approach_order
from planner.worlds.grid import CellsLike, world_grid
from planner.worlds.lattice import LatticeWorld, WorldConfig
from planner.worlds.results import AssemblyResult, TransitionRecord
from planner.worlds.starts import default_starts

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe


def run_assembly(
    recipe: Recipe,
    strategy: StrategyName = "reserve",
    seed: int = 0,
    starts: list[MetamoduleState] | None = None,
    condition: int = 0,
    config: WorldConfig | None = None,
    obstacles: CellsLike | None = None,
    check: bool = False,
    progress: Callable[[int, int, float], None] | None = None,
    on_transition: Callable[[TransitionRecord], None] | None = None,
    reorder: bool = True,
    params: ControllerParams = DEFAULT_PARAMS,
    plan: Plan | None = None,
    floor: tuple[int, int, int, int] | None = None,
    around: CellsLike | None = None,
    controller: type[Controller] = Controller,
) -> AssemblyResult:
    """Assemble ``recipe`` in the lattice world; same inputs and seed give the same result.

    ``on_transition(record)`` is called with every TransitionRecord as it is computed.
    ``reorder``: build in approach_order(recipe) (seeds filled in that order). ``params``: the
    controllers' parameters (docs/architecture.md, "How to change a controller parameter").
    ``plan``: a room's or a reshape's roles, one per start (planner.adaptive); ``floor`` (i0,
    j0, i1, j1): the connector floor, else the whole world box; ``around``: more cells the
    world box must hold; ``controller``: the metamodules' controller class (Table I's paper
    mode runs planner.control.paper_mode.PaperController)."""
    if reorder:
        recipe = approach_order(recipe)
    world = assembly_world(
        recipe,
        strategy,
        seed,
        starts,
        condition,
        config,
        obstacles,
        check,
        params,
        plan,
        floor,
        around,
        controller,
    )
    return world.run(progress, on_transition)


def assembly_world(
    recipe: Recipe,
    strategy: StrategyName = "reserve",
    seed: int = 0,
    starts: list[MetamoduleState] | None = None,
    condition: int = 0,
    config: WorldConfig | None = None,
    obstacles: CellsLike | None = None,
    check: bool = False,
    params: ControllerParams = DEFAULT_PARAMS,
    plan: Plan | None = None,
    floor: tuple[int, int, int, int] | None = None,
    around: CellsLike | None = None,
    controller: type[Controller] = Controller,
) -> LatticeWorld:
    """run_assembly's world, ready to run, with ``recipe`` in the order given (for a caller
    that sets faults or reads the metamodules' states after the run)."""
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown strategy {strategy!r}; valid: {', '.join(STRATEGIES)}")
    starts = default_starts(recipe, condition=condition) if starts is None else starts
    built = 0 if plan is None else len(plan.built)
    if len(starts) < len(recipe.seeds) - built:
        raise ValueError(
            f"{len(recipe.seeds)} seeds need at least as many metamodules, got {len(starts)}"
        )
    grid = world_grid(recipe, starts, obstacles, floor, around)
    config = WorldConfig() if config is None else config
    rng = np.random.default_rng(seed)
    return LatticeWorld(
        recipe, starts, strategy, grid, rng, config, check, params, plan, controller
    )


# default_starts too: the studio's job runner finds both through this module by name
__all__ = ["assembly_world", "default_starts", "run_assembly"]
