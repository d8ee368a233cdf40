"""Adaptive furniture in MuJoCo physics: a room of several pieces built at once.

The plans are the lattice world's (planner.adaptive, planner.control.roles), run unchanged by
``MujocoWorld`` (sim.assembly.world): this module only puts a room's recipe, starts and plan
together the way the lattice world's callers do. docs/mujoco_assembly.md, "Rooms and reshape".
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from planner.adaptive.pieces import joined, room_plan
from planner.control.force import StrategyName
from planner.navigation.moves import MetamoduleState
from planner.worlds.starts import default_starts
from sim.assembly.frames import Frame
from sim.assembly.params import AssemblyPhysics
from sim.assembly.results import MujocoAssemblyResult
from sim.assembly.world import run_mujoco_assembly

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe


def run_mujoco_room(
    pieces: Sequence[Recipe],
    strategy: StrategyName = "reserve",
    seed: int = 0,
    starts: list[MetamoduleState] | None = None,
    physics: AssemblyPhysics | None = None,
    frame_rate_hz: float = 30.0,
    on_frame: Callable[[Frame], None] | None = None,
    floor: tuple[int, int, int, int] | None = None,
) -> MujocoAssemblyResult:
    """Build every piece of ``pieces`` (each recipe placed where it stands in the room, e.g. by
    planner.adaptive.pieces.translated) at once in MuJoCo physics: one recipe of them all
    (``joined``, each piece in its own order), a home piece for each metamodule (``room_plan``)
    and, without ``starts``, one metamodule per seed in the default rows."""
    room = joined(pieces)
    starts = default_starts(room, n=len(room.seeds)) if starts is None else starts
    plan = room_plan(pieces, starts)
    return run_mujoco_assembly(
        room,
        strategy,
        seed,
        starts=starts,
        physics=physics,
        frame_rate_hz=frame_rate_hz,
        on_frame=on_frame,
        plan=plan,
        floor=floor,
    )


__all__ = ["run_mujoco_room"]
