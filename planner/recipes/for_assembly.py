"""A recipe that can be assembled: every seed approachable from the floor, in its build order.

solve_recipe is fast (the studio solves one on every edit) and checks a seed's way in by a flood
fill only. Some covers pass that and still cannot be built: in the sofa (48 seeds) the seat and
the back are flat layers one cell thick, and a seed laid into such a layer between neighbours on
three sides has an approach map of a few dozen poses around its own cells, none on the floor,
whatever the order. No reordering helps there; another cover does.

``assembly_recipe`` takes solve_recipe's recipe and looks for an order (approach_order); when
there is none it changes the cover where the search stuck and tries again:

- every seed that was closed in is forbidden together with its neighbours still in place (the
  local configuration that closed it), and so is the whole cover;
- the next cover keeps as many as it can of the seeds that were taken apart before the search
  stuck (CoverModel.prefer), so it differs where it has to and the maps of the rest are mostly
  the ones computed already (on disk).

The sofa needs three covers (docs/assembly.md, "Recipes that can be assembled: the sofa"); a shape
whose first recipe works comes back as approach_order(solve_recipe(...)).

``buildable_recipe`` is what the studio's assembly job runs: a given recipe in an order that
works, else assembly_recipe's recipe for its cells.
"""

from __future__ import annotations

from collections.abc import Callable

from planner.recipes.build_order import MapCheck, disassembly_order, reordered, search_order
from planner.recipes.errors import RecipeError
from planner.recipes.solver import CoverSearch, Recipe

MAX_COVERS = 40
"""Covers tried before giving up."""


def assembly_recipe(
    cells,
    type_name: str,
    time_limit_s: float = 1800.0,
    name: str = "design",
    max_covers: int = MAX_COVERS,
    progress: Callable[[int, str], None] | None = None,
) -> Recipe:
    """A recipe for ``cells`` whose seeds, in its order, all have approach maps that open.

    Raises RecipeError as solve_recipe does, and with code "assembly" when ``max_covers``
    covers or the time ran out first (its cells: the seeds closed in at the last try).
    ``progress(cover, message)`` is called before each cover is checked."""
    search = CoverSearch(cells, type_name, time_limit_s, name)
    found = search.next()
    if found is None:
        # no cover at all (or none in time): solve_recipe says which, and which cells
        from planner.recipes.solver import solve_recipe

        solve_recipe(cells, type_name, time_limit_s, name)
        raise RecipeError("timeout", f"no recipe for {type_name} within {time_limit_s:g} s")
    closed_cells: list = []
    for attempt in range(max_covers):
        recipe, placements = found
        if progress is not None:
            progress(attempt, f"cover {attempt + 1}: checking {len(recipe.seeds)} approach maps")
        check = MapCheck(recipe)
        if attempt == 0:
            order, stuck = search_order(recipe, check)
        else:
            stuck = disassembly_order(recipe, check=check)
            order = stuck.order
        if order is not None:
            return reordered(recipe, order)
        left = set(stuck.left)
        for k in stuck.closed:
            near = [j for j in sorted(left - {k}) if check.touching(k, j)]
            search.forbid([placements[k]] + [placements[j] for j in near])
        search.forbid(placements)
        closed_cells = [c for k in stuck.closed for c in recipe.seeds[k].cells]
        found = search.next([p for k, p in enumerate(placements) if k not in left])
        if found is None:
            break
    raise RecipeError(
        "assembly",
        f"no recipe for {type_name} in which every seed can be reached from the floor was "
        f"found ({attempt + 1} covers tried); the highlighted seeds were closed in by their "
        "neighbours at the last try",
        closed_cells,
    )


def buildable_recipe(
    recipe: Recipe,
    time_limit_s: float = 1800.0,
    progress: Callable[[int, str], None] | None = None,
) -> tuple[Recipe, bool]:
    """``recipe`` in an order in which every seed's approach map opens (approach_order) and
    False; when it has no such order, assembly_recipe's recipe for the same cells (another
    cover, other seeds) and True. Raises RecipeError as assembly_recipe does."""
    order = search_order(recipe, MapCheck(recipe)).order
    if order is not None:
        return reordered(recipe, order), False
    cells = [c for s in recipe.seeds for c in s.cells]
    new = assembly_recipe(cells, recipe.type_name, time_limit_s, recipe.name, progress=progress)
    return new, True
