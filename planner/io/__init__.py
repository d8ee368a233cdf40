"""Shape and recipe files (docs/formats.md) and the furniture templates."""

from __future__ import annotations

from planner.io.formats import (
    RECIPE_FORMAT,
    SHAPE_FORMAT,
    VERSION,
    FormatError,
    Shape,
    dump_json,
    load_json_file,
    load_recipe_file,
    load_shape_file,
    loads,
    recipe_from_json,
    recipe_to_json,
    save_json_file,
    shape_description,
    shape_from_json,
    shape_to_json,
)
from planner.io.templates import (
    TEMPLATE_DIR,
    list_templates,
    load_template,
    template_description,
    template_path,
)

__all__ = [
    "FormatError",
    "RECIPE_FORMAT",
    "SHAPE_FORMAT",
    "Shape",
    "TEMPLATE_DIR",
    "VERSION",
    "dump_json",
    "list_templates",
    "load_json_file",
    "load_recipe_file",
    "load_shape_file",
    "load_template",
    "loads",
    "recipe_from_json",
    "recipe_to_json",
    "save_json_file",
    "shape_description",
    "shape_from_json",
    "shape_to_json",
    "template_description",
    "template_path",
]
