"""`roombots reshape FROM TO`: turn a built piece into another in place, or move it (`--at`).

FROM is a recipe (or a shape, solved) taken as fully assembled where its cells are; TO a shape
or a recipe, placed at FROM's place (the min (i, j) corner of its cells) unless ``--at X,Y[,YAW]``.
Storage, without a room, is the strip of floor where `roombots assemble` starts its metamodules:
rows of 8, 3 cells apart, 18 cells in -x of the two pieces. In a room (``--room R --piece P``)
the piece P is FROM, TO is optional (P's own shape: a move), the other pieces stay, and the
room's storage area lends and takes metamodules.

Bad input exits with status 2 and a message naming the file, the field or the piece.
"""

from __future__ import annotations

import argparse

from studio.cli import UsageError
from studio.commands import adaptive


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("reshape", help="reshape a built piece into another, or move it")
    p.add_argument("designs", nargs="*", metavar="FROM TO", help="FROM recipe and TO shape/recipe")
    p.add_argument("--at", help="where TO goes: X,Y[,YAW] (min corner, yaw 0/90/180/270)")
    p.add_argument("--room", help="room file: reshape or move one of its pieces")
    p.add_argument("--piece", help="with --room: the piece to reshape or move")
    p.add_argument("--no-baseline", action="store_true", help="skip moves_from_scratch")
    p.add_argument("--type", default="SRZ", help="metamodule type when FROM is a shape")
    adaptive.add_arguments(p)
    p.set_defaults(func=run)


def parse_at(text: str | None) -> tuple[tuple[int, int] | None, int]:
    """(at, yaw) from "X,Y[,YAW]"; UsageError naming --at."""
    if text is None:
        return None, 0
    parts = text.split(",")
    try:
        values = [int(v) for v in parts]
    except ValueError:
        raise UsageError(f"--at must be X,Y or X,Y,YAW with integers, got {text!r}") from None
    if len(values) not in (2, 3) or any(abs(v) > 1000 for v in values[:2]):
        raise UsageError(f"--at must be X,Y or X,Y,YAW with |X|, |Y| <= 1000, got {text!r}")
    yaw = values[2] if len(values) == 3 else 0
    if yaw not in (0, 90, 180, 270):
        raise UsageError(f"--at: yaw must be 0, 90, 180 or 270, got {yaw}")
    return (values[0], values[1]), yaw


def load_design(path: str):
    """A shape's cells or a recipe from ``path``; UsageError naming the file."""
    from planner.io.formats import FormatError, load_json_file, recipe_from_json, shape_from_json

    try:
        obj = load_json_file(path)
        if isinstance(obj, dict) and obj.get("format") == "roombots-recipe":
            return recipe_from_json(obj)
        return shape_from_json(obj).cells
    except FormatError as exc:
        raise UsageError(f"{path}: {exc}") from exc
    except OSError as exc:
        raise UsageError(f"cannot read {path}: {exc.strerror or exc}") from exc


def _cells(design) -> list:
    return list(design.cells) if hasattr(design, "seeds") else [tuple(c) for c in design]


def _old_recipe(design, path: str, type_name: str):
    from planner.recipes.errors import RecipeError
    from planner.recipes.for_assembly import assembly_recipe, buildable_recipe

    try:
        if hasattr(design, "seeds"):
            return buildable_recipe(design)[0]
        return assembly_recipe(design, type_name, name=path)
    except RecipeError as exc:
        raise UsageError(f"{path}: no buildable recipe: {exc}") from exc


def run(args: argparse.Namespace) -> int:
    args = adaptive.checked(args)
    at, yaw = parse_at(args.at)
    engine = adaptive.engine(args.world)
    if args.room:
        return _in_room(args, at, yaw, engine)
    if len(args.designs) != 2 or args.piece:
        raise UsageError("reshape needs FROM and TO files (or --room ROOM --piece NAME [TO])")
    import numpy as np

    from planner.adaptive import ReshapeError, place_cells, run_reshape, storage_beside

    old = _old_recipe(load_design(args.designs[0]), args.designs[0], args.type)
    new = _cells(load_design(args.designs[1]))
    lo = np.array(old.cells).min(axis=0)
    place = (int(lo[0]), int(lo[1])) if at is None else at
    placed = list(place_cells(new, place, yaw))
    pool = storage_beside(old, placed, args.fail)

    def one(seed: int, progress):
        try:
            return run_reshape(
                old,
                placed,
                pool,
                args.strategy,
                seed,
                args.fail,
                args.params,
                engine,
                not args.no_baseline,
                progress=progress,
            )
        except ReshapeError as exc:
            raise UsageError(f"reshape: {exc}") from exc

    return adaptive.run_seeds(args, one)


def _in_room(args: argparse.Namespace, at, yaw: int, engine) -> int:
    from planner.adaptive import ReshapeError, RoomError, reshape_in_room
    from studio.commands.room import load

    if not args.piece or len(args.designs) > 1:
        raise UsageError("with --room: --piece NAME and at most one TO file")
    room = load(args.room)
    new = _cells(load_design(args.designs[0])) if args.designs else None

    def one(seed: int, progress):
        try:
            return reshape_in_room(
                room,
                args.piece,
                new,
                at,
                yaw,
                args.strategy,
                seed,
                args.fail,
                engine,
                args.params,
                not args.no_baseline,
                progress,
            )
        except (RoomError, ReshapeError) as exc:
            raise UsageError(f"{args.room}: {exc}") from exc

    return adaptive.run_seeds(args, one)
