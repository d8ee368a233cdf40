"""`roombots recipe`: seeding recipes from a shape file or a template, and recipe file checks.

    roombots recipe SHAPE.json --type T -o RECIPE.json
    roombots recipe --template NAME --type T -o RECIPE.json
    roombots recipe --template sofa --type SRZ --for-assembly -o sofa.json
    roombots recipe --check RECIPE.json [--shape SHAPE.json]
    roombots recipe --list-templates
    roombots recipe SHAPE.json --suggest [--json]
    roombots recipe --template chair --type SRZ --strength [--load person|table|shelf|FILE]

--strength: the covers that score best under the strength model (planner.recipes.strength:
both ends latched, feet on what is below, columns, no hanging metamodules) are load-tested in
MuJoCo (sim.assembly.strong, docs/loadtest.md) until one holds --load (default person), at most
--max-candidates (default 24) within --time-limit (default 600 s); the first that holds is the
recipe. Exits 2 when none held, naming the weakest cells (and saying whether every cover was
tested).

--suggest: for a shape no type can build, the fewest cells to add or remove (at most
--max-edits, default 6) after which a type can (planner.recipes.suggest), within --time-limit
(default 10 s); exits 2 when none was found.

--for-assembly also checks that every seed can be reached from the floor in the recipe's order (its
approach map, planner.recipes.for_assembly) and changes the cut where one cannot: seconds to minutes
the first time (the maps are cached on disk), what `roombots assemble` needs for the sofa.
--json prints a summary (or the error) as JSON. A shape without a recipe, a bad file or a time-out
exits with status 2 and says what to fix; the cells to fix are listed too.
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from planner.geometry.metamodule import TYPE_NAMES
from planner.io.formats import (
    FormatError,
    dump_json,
    load_recipe_file,
    load_shape_file,
    recipe_to_json,
)
from planner.io.templates import list_templates, load_template, template_description
from planner.recipes.errors import RecipeError
from planner.recipes.solver import Recipe, solve_recipe
from studio.cli import UsageError
from studio.commands.outputs import writable_file, write_text


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser(
        "recipe",
        help="seeding recipe of a shape (or check a recipe file)",
        description="Cut a voxel shape into metamodule seeds in a buildable order.",
    )
    p.add_argument("shape", nargs="?", help="shape file (roombots-shape JSON)")
    p.add_argument("--template", help="use a furniture template instead of a shape file")
    p.add_argument("--type", choices=TYPE_NAMES, help="metamodule type")
    p.add_argument("-o", "--output", help="write the recipe file here")
    p.add_argument(
        "--time-limit",
        type=float,
        default=None,
        help="solver time limit (s; default 10, with --for-assembly 1800)",
    )
    p.add_argument(
        "--for-assembly",
        action="store_true",
        help="a recipe every seed of which can be reached from the floor (slower)",
    )
    p.add_argument("--check", metavar="RECIPE", help="validate a recipe file")
    p.add_argument(
        "--shape-file",
        dest="shape_file",
        metavar="SHAPE",
        help="with --check: the recipe must cover exactly this shape",
    )
    p.add_argument("--list-templates", action="store_true", help="list the templates")
    p.add_argument(
        "--suggest",
        action="store_true",
        help="the fewest cells to add or remove after which a type builds the shape",
    )
    p.add_argument("--max-edits", type=int, default=6, help="with --suggest: at most this many")
    p.add_argument(
        "--strength",
        action="store_true",
        help="a recipe that holds --load in the MuJoCo load test (slower)",
    )
    p.add_argument(
        "--load",
        default="person",
        metavar="person|table|shelf|FILE",
        help="with --strength: the load case (a built-in or a roombots-load file)",
    )
    p.add_argument(
        "--max-candidates", type=int, default=24, help="with --strength: covers load-tested"
    )
    p.add_argument(
        "--holding-factor",
        type=float,
        default=1.0,
        help="with --strength: servo holding torque / rated torque (default 1)",
    )
    p.add_argument("--json", action="store_true", help="print a JSON summary")
    p.set_defaults(func=run)


def _summary(recipe: Recipe, **extra: Any) -> dict[str, Any]:
    return {
        "name": recipe.name,
        "type": recipe.type_name,
        "seeds": len(recipe.seeds),
        "cells": len(recipe.seeds) * 4,
        "shapes": recipe.shapes_used(),
        "solve_time_s": round(recipe.solve_time_s, 4),
        **extra,
    }


def _fail(args, kind: str, message: str, data: dict[str, Any]) -> int:
    if args.json:
        print(json.dumps({"ok": False, "error": kind, **data}))
    else:
        print(f"roombots recipe: error: {message}", file=sys.stderr)
        cells = data.get("cells") or []
        if cells:
            shown = ", ".join(str(list(c)) for c in cells[:20])
            more = f" and {len(cells) - 20} more" if len(cells) > 20 else ""
            print(f"  cells: {shown}{more}", file=sys.stderr)
    return 2


def _fail_format(args, exc: FormatError) -> int:
    return _fail(
        args, "format", str(exc), {"field": exc.field, "seed": exc.seed, "message": str(exc)}
    )


def run(args: argparse.Namespace) -> int:
    if args.list_templates:
        names = list_templates()
        if args.json:
            print(json.dumps({n: template_description(n) for n in names}))
        else:
            for n in names:
                print(f"{n:8s} {template_description(n)}")
        return 0
    if args.check:
        return _check(args)
    if bool(args.shape) == bool(args.template):
        return _fail(args, "usage", "give a shape file or --template NAME (one of them)", {})
    if args.suggest:
        return _suggest(args)
    if not args.type:
        return _fail(args, "usage", f"--type is required ({', '.join(TYPE_NAMES)})", {})
    if args.output:
        try:
            writable_file(args.output, "-o")
        except UsageError as exc:
            return _fail(args, "usage", str(exc), {})
    try:
        name, cells = load_template(args.template) if args.template else load_shape_file(args.shape)
    except FormatError as exc:
        return _fail_format(args, exc)
    if args.strength:
        return _strength(args, name, cells)
    try:
        if args.for_assembly:
            from planner.recipes.for_assembly import assembly_recipe
            from studio.commands.map_bar import map_bar

            def note(cover: int, message: str) -> None:
                if not args.json:
                    print(message, file=sys.stderr, flush=True)

            limit = 1800.0 if args.time_limit is None else args.time_limit
            with map_bar(len(cells) // 4, "approach maps"):
                recipe = assembly_recipe(cells, args.type, limit, name, progress=note)
        else:
            limit = 10.0 if args.time_limit is None else args.time_limit
            recipe = solve_recipe(cells, args.type, limit, name)
    except RecipeError as exc:
        return _fail(args, exc.code, exc.message, exc.as_json())
    if args.output:
        try:
            write_text(args.output, dump_json(recipe_to_json(recipe)), "-o")
        except UsageError as exc:
            return _fail(args, "usage", str(exc), {})
    if args.json:
        print(json.dumps({"ok": True, **_summary(recipe, output=args.output)}))
    else:
        shapes = ", ".join(f"{n} {s}" for s, n in recipe.shapes_used().items())
        print(
            f"{recipe.name}: {len(recipe.seeds)} {recipe.type_name} seeds ({shapes}) "
            f"in {recipe.solve_time_s:.2f} s" + (f" -> {args.output}" if args.output else "")
        )
    return 0


def _strength_load(args: argparse.Namespace):
    """The load case of ``--strength`` (a built-in name or a load file), or a usage message."""
    from sim.assembly.load_format import load_load_file
    from sim.assembly.loads import BUILTIN_LOADS

    if args.for_assembly:
        return None, "--strength and --for-assembly do not go together"
    if not 1 <= args.max_candidates <= 200:
        return None, f"--max-candidates must be 1 to 200, not {args.max_candidates}"
    if not 0 < args.holding_factor < float("inf"):
        return None, f"--holding-factor must be a positive number, not {args.holding_factor}"
    if args.load in BUILTIN_LOADS:
        return args.load, ""
    try:
        return load_load_file(args.load), ""
    except FormatError as exc:
        return None, f"--load {args.load}: {exc}"


def _strength(args: argparse.Namespace, name: str, cells) -> int:
    from sim.assembly.loadtest import Ratings
    from sim.assembly.strong import Candidate, strong_recipe
    from studio.commands.loadtest import result_json

    load, usage = _strength_load(args)
    if load is None:
        return _fail(args, "usage", usage, {})

    def note(k: int, c: Candidate) -> None:
        if not args.json:
            r = c.result
            print(
                f"cover {k} (strength score {c.score}): {r.verdict}, torque "
                f"x{r.max_torque_ratio:.2f}, connector x{r.max_connector_ratio:.2f}, "
                f"{r.max_deflection_mm:.1f} mm ({r.wall_s:.1f} s)",
                file=sys.stderr,
                flush=True,
            )

    limit = 600.0 if args.time_limit is None else args.time_limit
    try:
        found = strong_recipe(
            cells,
            args.type,
            load,
            time_limit_s=limit,
            max_candidates=args.max_candidates,
            ratings=Ratings(holding_factor=args.holding_factor),
            name=name,
            progress=note,
        )
    except RecipeError as exc:
        return _fail(args, exc.code, exc.message, exc.as_json())
    except ValueError as exc:  # a load the shape has no place for
        return _fail(args, "usage", str(exc), {})
    if not found.tried:
        # no cover at all (or none in time): solve_recipe says which, and which cells
        try:
            solve_recipe(cells, args.type, min(limit, 30.0), name)
        except RecipeError as exc:
            return _fail(args, exc.code, exc.message, exc.as_json())
        return _fail(args, "timeout", f"no cover found within {limit:g} s", {})
    tried = [
        {"score": c.score, **{k: v for k, v in result_json(c.result).items() if k != "overloaded"}}
        for c in found.tried
    ]
    if found.recipe is None:
        why = (
            "every cover was load-tested"
            if found.exhausted
            else f"{len(found.tried)} covers load-tested in {found.wall_s:.0f} s"
        )
        return _fail(
            args,
            "strength",
            f"no recipe found that holds the {found.tried[0].result.load if found.tried else args.load} "
            f"load ({why}); the weakest cells are those the least overloaded one overloads",
            {
                "cells": [list(c) for c in found.weakest_cells],
                "exhausted": found.exhausted,
                "tried": tried,
            },
        )
    assert found.result is not None
    return _strong_found(args, found.recipe, result_json(found.result), tried, len(found.tried))


def _strong_found(
    args: argparse.Namespace, recipe, res: dict, tried: list[dict], covers: int
) -> int:
    """Write and print the recipe that held the load."""
    if args.output:
        try:
            write_text(args.output, dump_json(recipe_to_json(recipe)), "-o")
        except UsageError as exc:
            return _fail(args, "usage", str(exc), {})
    if args.json:
        print(
            json.dumps(
                {
                    "ok": True,
                    **_summary(recipe, output=args.output),
                    "load_test": res,
                    "tried": tried,
                }
            )
        )
    else:
        print(
            f"{recipe.name}: {len(recipe.seeds)} {recipe.type_name} seeds hold the {res['load']} "
            f"load (cover {covers}): torque x{res['max_torque_ratio']}, connector "
            f"x{res['max_connector_ratio']}, {res['max_deflection_mm']} mm"
            + (f" -> {args.output}" if args.output else "")
        )
    return 0


def _check(args: argparse.Namespace) -> int:
    try:
        shape_path = args.shape_file or args.shape
        shape = load_shape_file(shape_path)[1] if shape_path else None
        recipe = load_recipe_file(args.check, shape)
    except FormatError as exc:
        return _fail_format(args, exc)
    if args.json:
        print(json.dumps({"ok": True, "valid": True, **_summary(recipe, file=args.check)}))
    else:
        print(
            f"{args.check}: valid {recipe.type_name} recipe, {len(recipe.seeds)} seeds, "
            "buildable in order"
        )
    return 0


def _suggest(args: argparse.Namespace) -> int:
    from planner.recipes.suggest import suggest_fix

    if not 1 <= args.max_edits <= 32:
        return _fail(args, "usage", f"--max-edits must be 1..32, got {args.max_edits}", {})
    limit = 10.0 if args.time_limit is None else args.time_limit
    if not 0 < limit <= 3600:
        return _fail(args, "usage", f"--time-limit must be in (0, 3600] s, got {limit:g}", {})
    try:
        name, cells = load_template(args.template) if args.template else load_shape_file(args.shape)
    except FormatError as exc:
        return _fail_format(args, exc)
    try:
        found = suggest_fix(cells, limit, args.max_edits, name=name)
    except RecipeError as exc:
        return _fail(args, exc.code, exc.message, exc.as_json())
    if found is None:
        return _fail(
            args,
            "no-suggestion",
            f"no edit of at most {args.max_edits} cells found in {limit:g} s that a type can "
            "build (allow more time or edits)",
            {},
        )
    if args.json:
        print(
            json.dumps(
                {"ok": True, "name": name, **found.as_json(), "seeds": len(found.recipe.seeds)}
            )
        )
        return 0
    if found.size == 0:
        print(f"{name}: {found.type_name} builds it as it is ({len(found.recipe.seeds)} seeds)")
        return 0
    parts = []
    if found.add:
        parts.append(f"add {len(found.add)}: " + ", ".join(str(list(c)) for c in found.add))
    if found.remove:
        parts.append(
            f"remove {len(found.remove)}: " + ", ".join(str(list(c)) for c in found.remove)
        )
    print(f"{name}: {found.type_name} builds it after {'; '.join(parts)}")
    return 0
