"""`roombots loadtest`: will the finished furniture of a recipe hold its load? (docs/loadtest.md)

    roombots loadtest RECIPE.json [--load person|table|shelf|FILE] [--json]
    roombots loadtest RECIPE.json --load point --at I,J,K --force FX,FY,FZ

--load FILE reads a ``roombots-load`` v1 file (docs/formats.md, "Load case"); ``point`` is a force
(N, world frame) at the centre of one cell.

Prints the verdict (holds / overloaded / tips), max_torque_ratio, max_connector_ratio,
max_deflection_mm, tipped and the overloaded joints and connectors with their cells, worst
first. A bad recipe file, or a load the shape has no place for (a shelf load on a stool), exits
with status 2 and one line saying what is wrong.
"""

from __future__ import annotations

import argparse
import json
from typing import Any

from planner.io.formats import FormatError, load_recipe_file
from sim.assembly.load_format import load_load_file
from sim.assembly.loads import BUILTIN_LOADS, LoadCase, builtin_load, point_load
from sim.assembly.loadtest import LoadResult, PartLoad, Ratings, load_test
from sim.assembly.stands import recipe_states
from studio.cli import UsageError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "loadtest",
        help="load test of the finished furniture of a recipe (MuJoCo)",
        description="Will it hold? The recipe's finished piece in MuJoCo under a load case.",
    )
    p.add_argument("recipe", help="recipe file (roombots-recipe JSON)")
    p.add_argument(
        "--load",
        default="person",
        metavar="person|table|shelf|point|FILE",
        help="a built-in load case, point (with --at and --force) or a roombots-load file",
    )
    p.add_argument("--at", metavar="I,J,K", help="with --load point: the cell")
    p.add_argument("--force", metavar="FX,FY,FZ", help="with --load point: the force (N)")
    p.add_argument(
        "--holding-factor",
        type=float,
        default=1.0,
        help="servo holding torque / rated torque (default 1)",
    )
    p.add_argument(
        "--latched-floor",
        action="store_true",
        help="the feet are latched to floor connectors: the piece cannot tip",
    )
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.set_defaults(func=run)


def _part(p: PartLoad) -> dict[str, Any]:
    return {
        "kind": p.kind,
        "name": p.name,
        "what": p.what,
        "ratio": round(p.ratio, 3),
        "value": round(p.value, 3),
        "rated": p.rated,
        "cells": [list(c) for c in p.cells],
    }


def result_json(res: LoadResult) -> dict[str, Any]:
    """The result as the JSON ``--json`` prints."""
    return {
        "load": res.load,
        "verdict": res.verdict,
        "max_torque_ratio": round(res.max_torque_ratio, 3),
        "max_connector_ratio": round(res.max_connector_ratio, 3),
        "max_deflection_mm": round(res.max_deflection_mm, 2),
        "tipped": res.tipped,
        "overloaded": [_part(p) for p in res.overloaded],
        "wall_s": round(res.wall_s, 2),
    }


def _triple(text: str | None, flag: str, kind: type) -> tuple:
    if text is None:
        raise UsageError(f"--load point needs {flag}")
    parts = text.split(",")
    try:
        vals = tuple(kind(v) for v in parts)
    except ValueError:
        vals = ()
    if len(vals) != 3 or not all(abs(float(v)) <= (1000 if kind is int else 10_000) for v in vals):
        what = "integers" if kind is int else "numbers within +-10000 N"
        raise UsageError(f"{flag} must be three {what} separated by commas, not {text[:40]!r}")
    return vals


def load_case(args: argparse.Namespace, cells) -> LoadCase:
    """The load case ``--load`` (with ``--at``/``--force``) names for a piece of ``cells``."""
    if args.load != "point" and (args.at is not None or args.force is not None):
        raise UsageError("--at and --force go with --load point")
    if args.load == "point":
        at = _triple(args.at, "--at", int)
        force = _triple(args.force, "--force", float)
        if at not in {tuple(c) for c in cells}:
            raise UsageError(f"--at: cell {list(at)} is not in the piece")
        return point_load(at, force)
    if args.load in BUILTIN_LOADS:
        return builtin_load(args.load, cells)
    if not args.load.endswith(".json") and "/" not in args.load:
        raise UsageError(
            f"--load: {args.load!r} is not a load case ({', '.join(BUILTIN_LOADS)}, point) "
            "nor a .json file"
        )
    try:
        return load_load_file(args.load)
    except FormatError as exc:
        raise UsageError(f"{args.load}: {exc}") from None


def run(args: argparse.Namespace) -> int:
    if not args.holding_factor > 0 or args.holding_factor == float("inf"):
        raise UsageError(f"--holding-factor must be a positive number, not {args.holding_factor}")
    try:
        recipe = load_recipe_file(args.recipe)
    except FormatError as exc:
        raise UsageError(f"{args.recipe}: {exc}") from None
    try:
        case = load_case(args, recipe.cells)
        res = load_test(
            recipe_states(recipe),
            case,
            ratings=Ratings(holding_factor=args.holding_factor),
            floor_latched=args.latched_floor,
        )
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    out = result_json(res)
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    for key in ("load", "verdict", "max_torque_ratio", "max_connector_ratio"):
        print(f"{key}: {out[key]}")
    print(f"max_deflection_mm: {out['max_deflection_mm']}")
    print(f"tipped: {'yes' if res.tipped else 'no'}")
    if res.overloaded:
        print(f"overloaded ({len(res.overloaded)}):")
    for p in res.overloaded:
        cells = " ".join(str(tuple(c)) for c in p.cells)
        print(f"  {p.kind} {p.name}: {p.what} x{p.ratio:.2f} of {p.rated:g} at {cells}")
    return 0
