"""The `roombots` command line: one sub-command per module in studio.commands.

Each command module exposes ``register(subparsers)``, which adds its parser and sets
``func(args) -> int``. Bad arguments exit with status 2 (argparse's convention) and a message
that lists the valid values.
"""

from __future__ import annotations

import argparse
import importlib
import sys

COMMAND_MODULES: tuple[str, ...] = (
    "studio.commands.shapes",
    "studio.commands.studio",
    "studio.commands.clouds",
    "studio.commands.assemble",
    "studio.commands.room",
    "studio.commands.reshape",
    "studio.commands.table1",
    "studio.commands.recipe",
    "studio.commands.loadtest",
    "studio.commands.gait",
    "studio.commands.replay",
    "studio.commands.navigate",
    "studio.commands.fig10",
    "studio.commands.export",
)
"""Modules that register sub-commands, in the order they appear in --help."""


class UsageError(Exception):
    """A bad argument found after parsing; the command exits with status 2."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="roombots", description="Roombots Studio: modular-robot furniture, headless."
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except UsageError as exc:
        parser.exit(2, f"roombots {args.command}: error: {exc}\n")
    return 0


if __name__ == "__main__":
    # run the imported module's main, so that commands and this entry share one UsageError
    from studio.cli import main as _main

    sys.exit(_main())
