"""`roombots assemble RECIPE.json`: assemble a recipe by the distributed controllers.

The recipe is built in an order in which every seed can be reached from the floor
(planner.recipes.build_order); a recipe with no such order (solve_recipe's sofa) is replaced by
another cover of its cells (planner.recipes.for_assembly), said on stderr.

Bad input (unreadable or invalid recipe or start file, unknown strategy) exits with status 2
and a message naming the problem; nothing is written.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from planner.control.force import STRATEGIES
from planner.control.params import DEFAULT_PARAMS, with_overrides
from planner.io.formats import FormatError, load_json_file, recipe_from_json
from planner.worlds.assemble import run_assembly
from planner.worlds.starts import load_starts
from studio.cli import UsageError
from studio.commands import adaptive, assemble_mujoco
from studio.commands.outputs import writable_file
from studio.commands.report import print_result
from studio.core.job_kinds import WORLDS


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("assemble", help="assemble a recipe by force-field guided metamodules")
    p.add_argument("recipe", help="recipe file (roombots-recipe JSON)")
    p.add_argument("--strategy", default="reserve", choices=STRATEGIES)
    p.add_argument("--world", default="lattice", choices=WORLDS)
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--seeds", type=int, default=None, help="run seeds 0..N-1 and summarise")
    p.add_argument("--start", help="start file (roombots-start JSON); default: rows at -x")
    p.add_argument("--condition", type=int, default=0, help="shift of the default start rows")
    p.add_argument("--trace", help="write the trace (every transition) to this JSON file")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="set a controller parameter (a ControllerParams field, e.g. handover_s=60); repeatable",
    )
    p.add_argument(
        "--fail", type=int, default=0, help="N metamodules stop for good (faults; N spares)"
    )
    assemble_mujoco.add_arguments(p)
    p.set_defaults(func=run)


def load_recipe(path: str):
    try:
        return recipe_from_json(load_json_file(path))
    except FormatError as exc:
        raise UsageError(f"{path}: {exc}") from exc
    except OSError as exc:
        raise UsageError(f"cannot read {path}: {exc.strerror or exc}") from exc


def run(args: argparse.Namespace) -> int:
    try:
        args.params = with_overrides(DEFAULT_PARAMS, args.param)
    except ValueError as exc:
        raise UsageError(f"--param: {exc}") from exc
    writable_file(args.trace, "--trace")
    writable_file(args.frames, "--frames")
    recipe = load_recipe(args.recipe)
    starts = None
    if args.start:
        try:
            starts = load_starts(args.start, recipe.type_name)
        except ValueError as exc:
            raise UsageError(str(exc)) from exc
        if len(starts) < len(recipe.seeds):
            raise UsageError(
                f"start file has {len(starts)} metamodules; the recipe's {len(recipe.seeds)} "
                "seeds need at least as many"
            )
    if args.seeds is not None and not 1 <= args.seeds <= 10000:
        raise UsageError(f"--seeds must be 1..10000, got {args.seeds}")
    recipe = _buildable(recipe, args.recipe)
    if args.fail:
        return _with_faults(args, recipe, starts)
    if args.world == "mujoco":
        return assemble_mujoco.run(args, recipe, starts)
    try:
        if args.seeds is None:
            result = run_assembly(
                recipe,
                args.strategy,
                args.seed,
                starts,
                args.condition,
                progress=adaptive.progress_bar(),
                reorder=False,
                params=args.params,
            )
        else:
            return _many(args, recipe, starts)
    except ValueError as exc:
        raise UsageError(str(exc)) from exc
    return print_result(args, result)


def _with_faults(args: argparse.Namespace, recipe, starts) -> int:
    """--fail N: the run with N faults and N spares in the start rows (planner.adaptive)."""
    from planner.adaptive import run_pieces
    from planner.worlds.starts import default_starts

    if not 0 <= args.fail <= 64:
        raise UsageError(f"--fail must be 0..64, got {args.fail}")
    need = len(recipe.seeds) + args.fail
    if starts is not None and len(starts) < need:
        raise UsageError(f"--fail {args.fail}: the start file needs {need} metamodules")
    pool = starts if starts is not None else default_starts(recipe, need, args.condition)
    engine = adaptive.engine(args.world)

    def one(seed: int, progress):
        return run_pieces(
            [recipe],
            [recipe.name],
            pool,
            args.strategy,
            seed,
            args.fail,
            args.params,
            engine,
            progress=progress,
        )

    return adaptive.run_seeds(args, one)


def _buildable(recipe, path: str):
    """The recipe in an order in which every seed can be reached from the floor; when it has
    none, another cover of its cells (planner.recipes.for_assembly, said on stderr)."""
    from planner.recipes.errors import RecipeError
    from planner.recipes.for_assembly import buildable_recipe
    from studio.commands.map_bar import map_bar

    def note(cover: int, message: str) -> None:
        print(f"{path}: no order in which every seed can be reached; {message}", file=sys.stderr)

    try:
        with map_bar(len(recipe.seeds), "build order: approach maps"):
            built, changed = buildable_recipe(recipe, progress=note)
    except RecipeError as exc:
        raise UsageError(f"{path}: no buildable recipe: {exc}") from exc
    if changed:
        print(
            f"{path}: assembling another cover of the same cells ({len(built.seeds)} seeds; "
            "`roombots recipe --for-assembly` writes it)",
            file=sys.stderr,
        )
    return built


def _many(args, recipe, starts) -> int:
    from tqdm import tqdm

    results = []
    for seed in tqdm(range(args.seeds), desc="assemblies", file=sys.stderr, leave=False):
        results.append(
            run_assembly(
                recipe,
                args.strategy,
                seed,
                starts,
                args.condition,
                reorder=False,
                params=args.params,
            )
        )
    ok = np.array([r.success for r in results])
    moves = np.array([r.moves_total for r in results], dtype=float)
    coll = np.array([r.collisions for r in results], dtype=float)
    summary = {
        "runs": len(results),
        "strategy": args.strategy,
        "success_rate": float(ok.mean()),
        "moves_mean": float(moves.mean()),
        "moves_std": float(moves.std()),
        "collisions_mean": float(coll.mean()),
        "collisions_std": float(coll.std()),
        "collision_free_rate": float((coll == 0).mean()),
        "deadlocks": [r.deadlock for r in results if r.deadlock],
    }
    if args.json:
        print(json.dumps(summary))
    else:
        print(f"{summary['runs']} runs, strategy {args.strategy}")
        print(f"  success rate: {100 * summary['success_rate']:.1f} %")
        print(f"  moves: {summary['moves_mean']:.1f} +- {summary['moves_std']:.1f}")
        print(f"  collisions: {summary['collisions_mean']:.2f} +- {summary['collisions_std']:.2f}")
    return 0
