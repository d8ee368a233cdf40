"""Seeding recipes: a voxel shape cut into metamodule seeds, ordered so that each can be built,
and reordered or re-cut so that each can be reached from the floor (docs/recipes.md)."""

from __future__ import annotations

from planner.recipes.arrivals import Arrivals, seed_arrivals
from planner.recipes.build_order import (
    Disassembly,
    MapCheck,
    OrderSearch,
    approach_order,
    disassembly_order,
    forward_order,
    opens_to_floor,
    reordered,
    search_order,
)
from planner.recipes.cover import CoverModel, CoverResult, CoverStatus
from planner.recipes.errors import (
    CODES,
    MAX_CELLS,
    MAX_COORD,
    MAX_SPAN,
    ErrorCode,
    RecipeError,
    normalize_cells,
)
from planner.recipes.for_assembly import assembly_recipe, buildable_recipe
from planner.recipes.order import OrderResult, order_seeds
from planner.recipes.placements import (
    Candidates,
    CellIndex,
    PlacementCatalogue,
    candidates,
    placement_catalogue,
)
from planner.recipes.solver import (
    Cell,
    Cover,
    CoverSearch,
    Recipe,
    Seed,
    SeedCells,
    as_cell,
    as_seed_cells,
    check_shape,
    solve_recipe,
)
from planner.recipes.verify import Problem, placement_problem, verify_seeds, with_arrivals
from planner.recipes.wayin import OpenSpace, WayIn

__all__ = [
    "Arrivals",
    "CODES",
    "Candidates",
    "Cell",
    "CellIndex",
    "Cover",
    "CoverModel",
    "CoverResult",
    "CoverSearch",
    "CoverStatus",
    "Disassembly",
    "ErrorCode",
    "MAX_CELLS",
    "MAX_COORD",
    "MAX_SPAN",
    "MapCheck",
    "OpenSpace",
    "OrderResult",
    "OrderSearch",
    "PlacementCatalogue",
    "Problem",
    "Recipe",
    "RecipeError",
    "Seed",
    "SeedCells",
    "WayIn",
    "approach_order",
    "as_cell",
    "as_seed_cells",
    "assembly_recipe",
    "buildable_recipe",
    "candidates",
    "check_shape",
    "disassembly_order",
    "forward_order",
    "normalize_cells",
    "opens_to_floor",
    "order_seeds",
    "placement_catalogue",
    "placement_problem",
    "reordered",
    "search_order",
    "seed_arrivals",
    "solve_recipe",
    "verify_seeds",
    "with_arrivals",
]
