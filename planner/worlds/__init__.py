"""The assembly worlds of the planner: the lattice world, the event loop it shares with the
MuJoCo world (sim.assembly), the reach of broadcasts, start layouts and the results."""

from planner.worlds.assemble import run_assembly
from planner.worlds.base import Event, EventKind, EventWorld, WorldTiming
from planner.worlds.grid import world_grid
from planner.worlds.lattice import LatticeWorld, WorldConfig
from planner.worlds.reach import (
    RANGE_CELLS,
    REACH_CELLS,
    RELEASE_RANGE_CELLS,
    RESERVE_RANGE_CELLS,
    reach_cells,
)
from planner.worlds.results import (
    AssemblyResult,
    StateJson,
    TransitionJson,
    TransitionRecord,
    state_json,
)
from planner.worlds.sleepers import Sleepers
from planner.worlds.starts import default_starts, load_starts, standing_pose

__all__ = [
    "RANGE_CELLS",
    "REACH_CELLS",
    "RELEASE_RANGE_CELLS",
    "RESERVE_RANGE_CELLS",
    "AssemblyResult",
    "Event",
    "EventKind",
    "EventWorld",
    "LatticeWorld",
    "Sleepers",
    "StateJson",
    "TransitionJson",
    "TransitionRecord",
    "WorldConfig",
    "WorldTiming",
    "default_starts",
    "load_starts",
    "reach_cells",
    "run_assembly",
    "standing_pose",
    "state_json",
    "world_grid",
]
