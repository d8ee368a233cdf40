"""Furniture templates: shape files in web_assets/templates/ (one per piece of furniture)."""

from __future__ import annotations

import pathlib

from planner.io.formats import (
    FormatError,
    Shape,
    load_json_file,
    shape_description,
    shape_from_json,
)

TEMPLATE_DIR = pathlib.Path(__file__).resolve().parents[2] / "web_assets" / "templates"


def list_templates() -> list[str]:
    """Names of the templates, sorted."""
    return sorted(p.stem for p in TEMPLATE_DIR.glob("*.json"))


def template_path(name: str) -> pathlib.Path:
    """The shape file of template ``name``; FormatError when there is none."""
    if name not in list_templates():
        raise FormatError(
            "template", f"no template {name!r}; templates: {', '.join(list_templates())}"
        )
    return TEMPLATE_DIR / f"{name}.json"


def load_template(name: str) -> Shape:
    """(name, cells) of template ``name``."""
    return shape_from_json(load_json_file(template_path(name)))


def template_description(name: str) -> str:
    return shape_description(load_json_file(template_path(name)))
