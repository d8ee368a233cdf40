"""The studio's one adapter over planner/ and sim/: every UI panel and API route calls these.

Results are plain JSON-ready dicts, so the viser UI, the REST API and the tests see the same
thing. Planner modules that are not installed yet (recipes, templates, assembly) are imported
lazily and reported as "unavailable" with a clear message, never faked.
"""

from __future__ import annotations

import importlib
import json
import time
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from types import ModuleType
from typing import Any, NamedTuple

from planner.geometry.lattice import PITCH_M
from planner.geometry.metamodule import TYPE_NAMES
from planner.recipes.errors import MAX_COORD
from studio.core.editor import Cell, size_cm
from studio.core.strict_json import safe_text

ROOT = Path(__file__).resolve().parents[2]
TEMPLATE_DIR = ROOT / "web_assets" / "templates"


COORD_LIMIT = MAX_COORD
"""Largest |coordinate| of a cell accepted from outside (files, API, library): the shape and
recipe files' limit, so that whatever the studio accepts it can also export."""


class Unavailable(RuntimeError):
    """A planner/sim feature the studio needs is not installed in this checkout."""


class BadInput(ValueError):
    """Input refused with a message naming the problem (nothing was changed)."""


def optional_module(name: str, what: str) -> ModuleType:
    """Module ``name``, or Unavailable saying that ``what`` is missing from this checkout."""
    try:
        return importlib.import_module(name)
    except ModuleNotFoundError as exc:
        if exc.name and name.startswith(exc.name):
            raise Unavailable(f"{what} is not available: module {name} is missing") from exc
        raise


def feature_status() -> dict[str, bool]:
    """Which optional planner/sim modules are present."""
    out = {}
    for key, mod in (
        ("recipes", "planner.recipes.solver"),
        ("formats", "planner.io.formats"),
        ("templates", "planner.io.templates"),
        ("assembly", "planner.worlds.assemble"),
    ):
        try:
            optional_module(mod, key)
            out[key] = True
        except Unavailable:
            out[key] = False
        except Exception:  # noqa: BLE001 - a module that fails to import is not usable
            out[key] = False
    return out


# --- cells -----------------------------------------------------------------------------------
def parse_cells(value: Any, what: str = "cells") -> list[Cell]:
    """``[[i, j, k], ...]`` with integer entries and k >= 0, else BadInput naming the entry."""
    if not isinstance(value, list | tuple):
        raise BadInput(f"{what} must be a list of [i, j, k] integer triples")
    out: list[Cell] = []
    seen: set[Cell] = set()
    for n, c in enumerate(value):
        if (
            not isinstance(c, list | tuple)
            or len(c) != 3
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in c)
        ):
            got = safe_text(repr(c), 60)
            raise BadInput(f"{what}[{n}] must be [i, j, k] integers, got {got}")
        t = (int(c[0]), int(c[1]), int(c[2]))
        if max(abs(v) for v in t) > COORD_LIMIT:
            raise BadInput(
                f"{what}[{n}] = {list(t)} is too far out (|coordinate| <= {COORD_LIMIT})"
            )
        if t[2] < 0:
            raise BadInput(f"{what}[{n}] = {list(t)} is below the floor (k must be >= 0)")
        if t in seen:
            raise BadInput(f"{what}[{n}] = {list(t)} appears twice")
        seen.add(t)
        out.append(t)
    return out


def shape_summary(cells: Iterable[Cell]) -> dict[str, Any]:
    cells = list(cells)
    x, y, z = size_cm(cells)
    return {"count": len(cells), "size_cm": [x, y, z], "multiple_of_4": len(cells) % 4 == 0}


def check_type(type_name: Any) -> str:
    if type_name not in TYPE_NAMES:
        raise BadInput(f"unknown metamodule type {type_name!r}; valid: {', '.join(TYPE_NAMES)}")
    return str(type_name)


# --- templates -------------------------------------------------------------------------------
def list_templates() -> list[str]:
    try:
        return list(optional_module("planner.io.templates", "templates").list_templates())
    except Unavailable:
        return sorted(p.stem for p in TEMPLATE_DIR.glob("*.json"))


class NamedShape(NamedTuple):
    """A shape with its name (a template or a shape file)."""

    name: str
    cells: list[Cell]


def load_template(name: str) -> NamedShape:
    """Template ``name``'s cells; BadInput when there is no such template."""
    if name not in list_templates():
        raise BadInput(f"unknown template {name!r}; valid: {', '.join(list_templates())}")
    try:
        mod = optional_module("planner.io.templates", "templates")
    except Unavailable:
        return shape_from_json((TEMPLATE_DIR / f"{name}.json").read_bytes())
    tname, cells = mod.load_template(name)
    return NamedShape(name=str(tname), cells=[(int(c[0]), int(c[1]), int(c[2])) for c in cells])


# --- recipes ---------------------------------------------------------------------------------
@dataclass
class RecipeOutcome:
    """A solve's result: ``recipe`` (the Recipe object) or ``error``, always JSON-describable."""

    cells: list[Cell]
    type_name: str
    recipe: Any = None
    recipe_json: dict[str, Any] | None = None
    error: dict[str, Any] | None = None
    wall_s: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.recipe is not None

    def as_json(self) -> dict[str, Any]:
        return {
            "ok": self.ok,
            "type": self.type_name,
            "shape": shape_summary(self.cells),
            "recipe": self.recipe_json,
            "error": self.error,
            "wall_s": round(self.wall_s, 4),
        }


def _error_dict(exc: Exception) -> dict[str, Any]:
    cells = getattr(exc, "cells", None) or []
    return {
        "code": str(getattr(exc, "code", "invalid")),
        "message": str(getattr(exc, "message", None) or exc),
        "cells": [[int(v) for v in c] for c in cells],
        "other_types": list(getattr(exc, "other_types", None) or []),
    }


def generate_recipe(
    cells: Iterable[Cell], type_name: str, time_limit_s: float = 5.0, name: str = "design"
) -> RecipeOutcome:
    """Solve the seeding recipe of ``cells`` for ``type_name``; errors become ``outcome.error``."""
    cells = sorted(tuple(int(v) for v in c) for c in cells)  # type: ignore[misc]
    type_name = check_type(type_name)
    t0 = time.perf_counter()
    out = RecipeOutcome(cells, type_name)  # type: ignore[arg-type]
    if not cells:
        out.error = {
            "code": "count",
            "message": "the design is empty: add some cells",
            "cells": [],
            "other_types": [],
        }
        return out
    try:
        recipes = optional_module("planner.recipes.solver", "the recipe solver")
    except Unavailable as exc:
        out.error = {"code": "unavailable", "message": str(exc), "cells": [], "other_types": []}
        return out
    try:
        recipe = recipes.solve_recipe(cells, type_name, time_limit_s=time_limit_s, name=name)
    except recipes.RecipeError as exc:
        out.error = _error_dict(exc)
    else:
        out.recipe = recipe
        try:
            out.recipe_json = recipe_to_json(recipe)
        except Unavailable:
            out.recipe_json = None  # shown in the UI; files need planner.io.formats
    out.wall_s = time.perf_counter() - t0
    return out


def recipe_to_json(recipe: Any) -> dict[str, Any]:
    fmt = optional_module("planner.io.formats", "recipe files")
    data = fmt.recipe_to_json(recipe)
    return json.loads(data) if isinstance(data, str) else data


def recipe_from_json(data: Any) -> Any:
    """Parse and validate a recipe document (dict or JSON text); BadInput with the reason."""
    fmt = optional_module("planner.io.formats", "recipe files")
    if isinstance(data, bytes | str):
        try:
            data = json.loads(data)
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise BadInput(f"not a JSON file: {exc}") from exc
    try:
        return fmt.recipe_from_json(data)
    except fmt.FormatError as exc:
        raise BadInput(str(exc)) from exc
    except (TypeError, ValueError, KeyError) as exc:
        raise BadInput(f"invalid recipe: {exc}") from exc


def shape_to_json(name: str, cells: Iterable[Cell]) -> dict[str, Any]:
    cells = sorted(cells)
    try:
        fmt = optional_module("planner.io.formats", "shape files")
    except Unavailable:
        return {
            "format": "roombots-shape",
            "version": 1,
            "name": name,
            "pitch_m": PITCH_M,
            "cells": [list(c) for c in cells],
        }
    data = fmt.shape_to_json(name, cells)
    return json.loads(data) if isinstance(data, str) else data


def shape_from_json(data: Any) -> NamedShape:
    """Parse a shape document (dict or JSON text) into (name, cells); BadInput with the reason."""
    if isinstance(data, bytes | str):
        try:
            data = json.loads(data)
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise BadInput(f"not a JSON file: {exc}") from exc
    try:
        fmt = optional_module("planner.io.formats", "shape files")
    except Unavailable:
        fmt = None
    if fmt is not None:
        try:
            name, cells = fmt.shape_from_json(data)
        except fmt.FormatError as exc:
            raise BadInput(str(exc)) from exc
        except (TypeError, ValueError, KeyError) as exc:
            raise BadInput(f"invalid shape: {exc}") from exc
        return NamedShape(name=str(name), cells=parse_cells([list(c) for c in cells]))
    if not isinstance(data, dict) or "cells" not in data:
        raise BadInput("a shape file is a JSON object with a 'cells' field")
    return NamedShape(name=str(data.get("name", "design")), cells=parse_cells(data["cells"]))


def seed_view(recipe: Any) -> list[dict[str, Any]]:
    """Per seed, in order: order, shape, the 4 cells foot first (for drawing)."""
    out = []
    for s in recipe.seeds:
        out.append(
            {
                "order": int(s.order),
                "shape": str(s.shape),
                "cells": [[int(v) for v in c] for c in s.cells],
            }
        )
    return out


# --- assembly and gaits -------------------------------------------------------------------------
class Progress(NamedTuple):
    """A job's progress report."""

    fraction: float
    """Done, in [0, 1]."""
    message: str
    data: Any
    """What the job's listeners get with it (JSON-ready)."""


def assembly_progress_args(args: tuple[Any, ...], kwargs: dict[str, Any]) -> Progress:
    """run_assembly's progress(filled, n_seeds, sim_time_s) as (fraction, message, data)."""
    if len(args) >= 2:
        filled, total = int(args[0]), max(int(args[1]), 1)
        t = float(args[2]) if len(args) > 2 else 0.0
        return Progress(
            fraction=filled / total,
            message=f"{filled}/{total} seeds filled at t = {t:.0f} s",
            data={"filled": filled, "seeds": total, "sim_time_s": t},
        )
    fraction = float(args[0]) if args else float(kwargs.get("fraction", 0.0))
    return Progress(
        fraction=fraction, message=str(kwargs.get("message", "")), data=kwargs.get("data")
    )


def assembly_strategies() -> tuple[str, ...]:
    try:
        return tuple(optional_module("planner.control.force", "assembly").STRATEGIES)
    except Unavailable:
        return ("greedy", "slope", "step")


class DesignRobot(NamedTuple):
    """design_robot's answer."""

    path: str
    """The structure file, which gait jobs and records name."""
    structure: Any
    """Its studio.core.design_robot.DesignStructure."""


def design_robot(recipe: Any, name: str = "design") -> DesignRobot:
    """A built recipe (or recipe document) as a gait robot: (structure file path, its
    studio.core.design_robot.DesignStructure). The path is what gait jobs and records name."""
    from studio.core.design_robot import write_structure

    ds = design_robot_structure(recipe, name)
    return DesignRobot(path=str(write_structure(ds)), structure=ds)


def design_robot_structure(recipe: Any, name: str = "design") -> Any:
    """design_robot's structure (studio.core.design_robot.DesignStructure), not written yet:
    BadInput or ValueError for a recipe that builds no robot."""
    from studio.core.design_robot import design_structure

    if isinstance(recipe, dict | str | bytes):
        recipe = recipe_from_json(recipe)
    return design_structure(recipe, name)


def run_gait_optimisation(params: dict[str, Any], progress: Any) -> dict[str, Any]:
    """Optimise a gait with sim.locomotion.optimize.run_gait; ``progress(fraction, message, data)``.
    Returns the gait record (the JSON object of a gait file)."""
    opt = optional_module("sim.locomotion.optimize", "gait optimisation")
    from sim.locomotion.evaluate import EpisodeSpec

    iterations = int(params.get("iterations", 20))

    def report(it: int, best: float) -> None:
        progress(
            (it + 1) / iterations,
            f"iteration {it + 1}/{iterations}: best {best * 100:.2f} cm/s",
            {"iteration": it + 1, "best_cm_s": best * 100},
        )

    try:
        return opt.run_gait(
            str(params.get("robot", "PER")),
            str(params.get("mode", "hybrid")),
            str(params.get("optimizer", "pso")),
            int(params.get("particles", 12)),
            iterations,
            int(params.get("seed", 0)),
            EpisodeSpec(duration=float(params.get("duration", 6.0))),
            nthread=int(params.get("threads", 1)),
            progress=report,
        )
    except ValueError as exc:
        raise BadInput(str(exc)) from exc
