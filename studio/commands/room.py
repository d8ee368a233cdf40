"""`roombots room ROOM.json`: assemble every piece of a room at once from its storage area.

Bad input (an unreadable or invalid room file, a piece the room's type cannot build, too small
a storage area) exits with status 2 and a message naming the field, the piece and the cells.
"""

from __future__ import annotations

import argparse

from studio.cli import UsageError
from studio.commands import adaptive


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("room", help="assemble every piece of a room at once")
    p.add_argument("room", help="room file (roombots-room JSON)")
    adaptive.add_arguments(p)
    p.set_defaults(func=run)


def load(path: str):
    """The room in ``path`` (library designs are not available headless); UsageError."""
    from planner.adaptive import RoomError
    from planner.io.room_format import load_room

    try:
        return load_room(path)
    except RoomError as exc:
        raise UsageError(f"{path}: {exc}" + _cells(exc.cells)) from exc
    except OSError as exc:
        raise UsageError(f"cannot read {path}: {exc.strerror or exc}") from exc


def _cells(cells) -> str:
    return (
        f" (cells {[list(c) for c in cells[:12]]}{' ...' if len(cells) > 12 else ''})"
        if cells
        else ""
    )


def run(args: argparse.Namespace) -> int:
    from planner.adaptive import RoomError, piece_recipes, run_room

    args = adaptive.checked(args)
    room = load(args.room)
    try:
        recipes = piece_recipes(room)
    except RoomError as exc:
        raise UsageError(f"{args.room}: {exc}" + _cells(exc.cells)) from exc
    engine = adaptive.engine(args.world)

    def one(seed: int, progress):
        try:
            return run_room(
                room, args.strategy, seed, args.fail, engine, args.params, progress, recipes=recipes
            )
        except RoomError as exc:
            raise UsageError(f"{args.room}: {exc}" + _cells(exc.cells)) from exc

    return adaptive.run_seeds(args, one)
