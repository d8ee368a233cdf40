"""A recipe as files to take away: the furniture as meshes (GLB, STL) and its build plan (JSON,
and a Markdown page with a picture per seed), for `roombots export` and the Files tab."""

from __future__ import annotations

import io
import json
import zipfile
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from studio.core.palette import seed_colour

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe
    from sim.design_mesh import DesignMesh

FORMATS = ("glb", "stl", "plan")
"""What `roombots export --format` accepts."""


def recipe_mesh(recipe: Recipe) -> DesignMesh:
    """The recipe's cells as one solid, each seed in its studio colour."""
    from sim.design_mesh import design_mesh

    return design_mesh(
        [s.cells for s in recipe.seeds], [seed_colour(s.order) for s in recipe.seeds]
    )


def glb_of(recipe: Recipe) -> bytes:
    from sim.design_mesh import glb_bytes

    return glb_bytes(recipe_mesh(recipe), recipe.name)


def stl_of(recipe: Recipe) -> bytes:
    from sim.design_mesh import stl_bytes

    return stl_bytes(recipe_mesh(recipe))


def plan_of(
    recipe: Recipe,
    strategy: str = "reserve",
    seed: int = 0,
    note: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """The build plan from a lattice assembly run (planner.worlds.build_plan)."""
    from planner.worlds.build_plan import build_plan

    return build_plan(recipe, strategy, seed, note)[1]  # type: ignore[arg-type]


def plan_json_bytes(plan: dict[str, Any]) -> bytes:
    return (json.dumps(plan, indent=1) + "\n").encode()


def plan_files(plan: dict[str, Any], stem: str) -> dict[str, bytes]:
    """``stem.json``, ``stem.md`` and the pictures ``stem_pictures/seed-NN.png``, by path."""
    from studio.core.plan_page import plan_markdown, seed_pictures

    pictures = f"{stem}_pictures"
    files = {f"{stem}.json": plan_json_bytes(plan)}
    files[f"{stem}.md"] = plan_markdown(plan, pictures).encode()
    files.update({f"{pictures}/{n}": png for n, png in seed_pictures(plan).items()})
    return files


def plan_zip(plan: dict[str, Any], stem: str) -> bytes:
    """plan_files in one zip (a browser downloads one file)."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in plan_files(plan, stem).items():
            z.writestr(name, data)
    return buf.getvalue()


DOWNLOADS = {
    "glb": "Download mesh (GLB)",
    "stl": "Download mesh (STL)",
    "plan": "Download build plan (JSON)",
    "page": "Download build plan (page, zip)",
}
"""The Files tab's export buttons, by kind."""


def download(doc: dict[str, Any], kind: str) -> tuple[str, bytes]:
    """(file name, content) of export ``kind`` (one of DOWNLOADS) of a recipe document."""
    from planner.io.formats import recipe_from_json

    if kind not in DOWNLOADS:
        raise ValueError(f"unknown export {kind!r}; valid: {', '.join(DOWNLOADS)}")
    recipe = recipe_from_json(doc)
    name = recipe.name
    if kind == "glb":
        return f"{name}.glb", glb_of(recipe)
    if kind == "stl":
        return f"{name}.stl", stl_of(recipe)
    plan = plan_of(recipe)
    if kind == "plan":
        return f"{name}.plan.json", plan_json_bytes(plan)
    return f"{name}.plan.zip", plan_zip(plan, f"{name}.plan")


__all__ = [
    "FORMATS",
    "glb_of",
    "plan_files",
    "plan_json_bytes",
    "plan_of",
    "plan_zip",
    "recipe_mesh",
    "stl_of",
]
