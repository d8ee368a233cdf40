"""The `roombots` sub-commands, one module each (``register(subparsers)`` adds its parser and
``run(args) -> int`` runs it; studio.cli.COMMAND_MODULES lists them in --help order), and their
shared report and plot helpers.

The modules are imported on first use (``studio.commands.recipe`` or an attribute of this
package): each pulls in its part of planner/ and sim/, and table1_plots loads matplotlib.
"""

from __future__ import annotations

import importlib
from types import ModuleType
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from studio.commands import (
        adaptive,
        assemble,
        assemble_mujoco,
        clouds,
        fig10,
        gait,
        recipe,
        replay,
        report,
        reshape,
        room,
        shapes,
        studio,
        table1,
        table1_plots,
    )

__all__ = [
    "adaptive",
    "assemble",
    "assemble_mujoco",
    "clouds",
    "fig10",
    "gait",
    "recipe",
    "replay",
    "reshape",
    "report",
    "room",
    "shapes",
    "studio",
    "table1",
    "table1_plots",
]


def __getattr__(name: str) -> ModuleType:
    if name in __all__:
        return importlib.import_module(f"studio.commands.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
