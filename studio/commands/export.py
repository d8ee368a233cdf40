"""`roombots export RECIPE.json --format glb|stl|plan [-o FILE]`: the furniture as meshes, or
its build plan.

glb: one watertight solid, each seed's metamodule in its studio colour (metres); stl: the same
solid, no colours, in millimetres; plan: the build plan from a lattice assembly run (JSON,
docs/formats.md) with beside it a Markdown page (FILE's stem + .md) and a picture per seed
(FILE's stem + _pictures/). -o defaults to the recipe file's name with the format's extension.
Bad input (unknown format, a recipe that does not load, an -o that cannot be written, a run that
does not finish) exits with status 2 and one line saying so; nothing is written.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import sys

from planner.control.force import STRATEGIES
from studio.cli import UsageError
from studio.core.exports import FORMATS

EXTENSIONS = {"glb": ".glb", "stl": ".stl", "plan": ".plan.json"}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "export",
        help="a recipe as a mesh (GLB, STL) or as a build plan (JSON + Markdown)",
        description="Export a recipe as a watertight mesh or as a build plan.",
    )
    p.add_argument("recipe", help="recipe file (roombots-recipe JSON)")
    p.add_argument("--format", required=True, help=f"one of {', '.join(FORMATS)}")
    p.add_argument("-o", "--output", help="file to write (default: beside the recipe's name)")
    p.add_argument("--strategy", default="reserve", help="plan: the assembly's strategy")
    p.add_argument("--seed", type=int, default=0, help="plan: the assembly's random seed")
    p.set_defaults(func=run)


def _default_output(recipe_path: str, fmt: str) -> pathlib.Path:
    name = pathlib.Path(recipe_path).name
    for suffix in (".json", ".recipe"):
        name = name.removesuffix(suffix)
    return pathlib.Path(name + EXTENSIONS[fmt])


def _writable(path: pathlib.Path) -> None:
    """Refuses, before any work, an output that cannot be written."""
    parent = path.parent if str(path.parent) else pathlib.Path(".")
    if path.is_dir():
        raise UsageError(f"-o {path}: is a folder")
    if parent.exists() and not parent.is_dir():
        raise UsageError(f"-o {path}: {parent} is not a folder")
    if not parent.is_dir():
        raise UsageError(f"-o {path}: folder {parent} does not exist")
    if not os.access(parent, os.W_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise UsageError(f"-o {path}: not writable")


def _write(files: dict[pathlib.Path, bytes]) -> None:
    try:
        for path, data in files.items():
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(data)
    except OSError as exc:
        raise UsageError(f"cannot write {exc.filename}: {exc.strerror or exc}") from exc


def run(args: argparse.Namespace) -> int:
    from studio.commands.assemble import load_recipe

    if args.format not in FORMATS:
        raise UsageError(f"unknown --format {args.format!r}; valid: {', '.join(FORMATS)}")
    if args.strategy not in STRATEGIES:
        raise UsageError(f"unknown --strategy {args.strategy!r}; valid: {', '.join(STRATEGIES)}")
    if not 0 <= args.seed <= 2**31:
        raise UsageError(f"--seed must be 0..{2**31}, got {args.seed}")
    out = pathlib.Path(args.output) if args.output else _default_output(args.recipe, args.format)
    _writable(out)
    recipe = load_recipe(args.recipe)
    if args.format == "plan":
        files = _plan(args, recipe, out)
    else:
        from studio.core.exports import glb_of, stl_of

        files = {out: glb_of(recipe) if args.format == "glb" else stl_of(recipe)}
    _write(files)
    print(f"{recipe.name}: {args.format} -> " + ", ".join(str(p) for p in list(files)[:2]))
    return 0


def _plan(args: argparse.Namespace, recipe, out: pathlib.Path) -> dict[pathlib.Path, bytes]:
    from planner.recipes.errors import RecipeError
    from studio.core.exports import plan_files, plan_of

    def note(message: str) -> None:
        print(f"{args.recipe}: {message}", file=sys.stderr, flush=True)

    try:
        plan = plan_of(recipe, args.strategy, args.seed, note)
    except RecipeError as exc:
        raise UsageError(f"{args.recipe}: no buildable order: {exc.message}") from exc
    except ValueError as exc:
        raise UsageError(f"{args.recipe}: {exc}") from exc
    stem = out.name.removesuffix(".json")
    named = plan_files(plan, stem)
    files = {out: named.pop(f"{stem}.json")}
    files.update({out.parent / name: data for name, data in named.items()})
    return files
