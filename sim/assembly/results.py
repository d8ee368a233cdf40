"""What a physical assembly reports: the lattice world's result plus the physics figures."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from planner.worlds.results import AssemblyResult, StateJson


@dataclass(kw_only=True)
class MujocoAssemblyResult(AssemblyResult):
    """The lattice world's result fields plus the physics figures."""

    physics_time_s: float
    real_time_factor: float
    """Physics time / wall time of the whole run (controllers included)."""
    max_weld_error_mm: float
    """Largest distance between a latched end and its connector pose seen at any check (mm)."""
    failed_latches: int = 0
    servo_failures: int = 0
    failure: str | None = None
    """Why the run was stopped by a physical failure (toppled metamodule), else None."""
    placement_error_mm: float | None = None
    """Largest distance of a placed metamodule's cube centre from its recipe cell (mm)."""
    physics_wall_s: float = 0.0
    """Wall time spent stepping the physics (s); the rest is controllers and the world."""
    final_states: list[StateJson] = field(default_factory=list, repr=False)
    collision_log: list[dict] = field(default_factory=list, repr=False)
    events: list[dict] = field(default_factory=list, repr=False)
    """The world's events (sim.assembly.frames.Frame.events), in order."""

    def result_fields(self) -> dict[str, Any]:
        return super().result_fields() | {
            "physics_time_s": round(self.physics_time_s, 3),
            "real_time_factor": round(self.real_time_factor, 2),
            "max_weld_error_mm": round(self.max_weld_error_mm, 3),
            "failed_latches": self.failed_latches,
            "servo_failures": self.servo_failures,
            "failure": self.failure,
            "placement_error_mm": (
                None if self.placement_error_mm is None else round(self.placement_error_mm, 3)
            ),
            "physics_wall_s": round(self.physics_wall_s, 3),
        }

    def trace_fields(self) -> dict[str, Any]:
        return super().trace_fields() | {
            "collision_log": self.collision_log,
            "events": self.events,
        }


__all__ = ["MujocoAssemblyResult"]
