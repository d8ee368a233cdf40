"""What an assembly run reports, in every world: its transitions, its result and their JSON."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, TypedDict

from planner.navigation.moves import MetamoduleState


class StateJson(TypedDict):
    """A metamodule's lattice state as JSON."""

    type: str
    config: int
    fixed_end: int
    rot: int
    cell: list[int]


def state_json(s: MetamoduleState) -> StateJson:
    return {
        "type": s.type_name,
        "config": s.config,
        "fixed_end": s.fixed_end,
        "rot": s.rot,
        "cell": [int(v) for v in s.cell],
    }


class TransitionJson(TypedDict):
    """A TransitionRecord as JSON."""

    t_start: float
    t_end: float
    metamodule: int
    kind: str
    start: StateJson
    target: int
    cells_before: list[list[int]]
    cells_after: list[list[int]]
    force: list[float]
    collided: bool


@dataclass
class TransitionRecord:
    """One transition in the trace."""

    t_start: float
    """When it started (s of world time)."""
    t_end: float
    """When it ended: finished, stopped by a collision or driven back (s)."""
    metamodule: int
    kind: str
    """"step", "turn" or "fold" (planner.control.messages.Move.kind)."""
    start: StateJson
    """Where the metamodule stood before it."""
    target: int
    """Configuration it went to."""
    cells_before: list[list[int]]
    cells_after: list[list[int]]
    force: list[float]
    """The controller's force vector (cells), rounded to 4 decimals."""
    collided: bool = False

    def as_json(self) -> TransitionJson:
        return TransitionJson(**self.__dict__)


@dataclass
class AssemblyResult:
    """How a run of the lattice world ended (the MuJoCo world's result extends it)."""

    success: bool
    moves_total: int
    moves_per_metamodule: list[int]
    collisions: int
    deadlock: bool | str
    """False, or why the run stopped without success (dead-lock reason, time limit)."""
    sim_time_s: float
    """World time at the end (s)."""
    wall_time_s: float
    seeds_filled: int
    trace: list[TransitionRecord] = field(default_factory=list, repr=False)
    final_cells: list[list[int]] = field(default_factory=list, repr=False)
    """Cells of the placed metamodules, sorted."""
    starts: list[StateJson] = field(default_factory=list, repr=False)

    def as_json(self, with_trace: bool = False) -> dict[str, Any]:
        """The result fields (and, ``with_trace``, the start states and the trace)."""
        out = self.result_fields()
        if with_trace:
            out.update(self.trace_fields())
        return out

    def result_fields(self) -> dict[str, Any]:
        """The result fields every world reports, times rounded to ms."""
        return {
            "success": self.success,
            "moves_total": self.moves_total,
            "moves_per_metamodule": self.moves_per_metamodule,
            "collisions": self.collisions,
            "deadlock": self.deadlock,
            "sim_time_s": round(self.sim_time_s, 3),
            "wall_time_s": round(self.wall_time_s, 3),
            "seeds_filled": self.seeds_filled,
        }

    def trace_fields(self) -> dict[str, Any]:
        """The start states and the trace, for ``with_trace``."""
        return {"starts": self.starts, "trace": [t.as_json() for t in self.trace]}


__all__ = [
    "AssemblyResult",
    "StateJson",
    "TransitionJson",
    "TransitionRecord",
    "state_json",
]
