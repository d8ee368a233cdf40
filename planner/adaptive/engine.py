"""The worlds an adaptive run can use, behind one call (dm_control's Physics, revolve2's
Simulator): the lattice world here, MuJoCo's in sim.assembly (its ``mujoco_engine``)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from planner.control.force import StrategyName
from planner.control.params import DEFAULT_PARAMS, ControllerParams
from planner.control.roles import Plan
from planner.navigation.moves import MetamoduleState
from planner.recipes.solver import Recipe
from planner.worlds.assemble import assembly_world
from planner.worlds.results import AssemblyResult, TransitionRecord


@dataclass(frozen=True)
class WorldJob:
    """One run of a world: what to build, who starts where, and what each one's part is."""

    recipe: Recipe
    starts: tuple[MetamoduleState, ...]
    plan: Plan
    strategy: StrategyName = "reserve"
    seed: int = 0
    params: ControllerParams = DEFAULT_PARAMS
    faults: dict[int, float] = field(default_factory=dict)
    """Metamodule -> when it stops for good (s)."""
    around: np.ndarray | None = None
    """More cells the world box must hold (storage slots, the old piece)."""
    obstacles: np.ndarray | None = None
    """Walls and obstacles (M, 3) cells."""
    floor: tuple[int, int, int, int] | None = None
    """The connector floor (i0, j0, i1, j1), else the whole world box."""


@dataclass(frozen=True)
class WorldRun:
    """What an adaptive run reads back from a world."""

    result: AssemblyResult
    states: tuple[MetamoduleState, ...]
    """Every metamodule's state at the end."""
    dead: dict[int, float]
    """Metamodules that stopped (a fault), and when (s)."""
    takers: dict[int, set[int]]
    """Seed order -> every metamodule that took it."""
    done: tuple[int, ...]
    """Metamodules folded into the furniture at the end."""
    seed_of: dict[int, int]
    """Metamodule folded into the furniture -> its seed (order)."""
    parked: frozenset[int]
    """Metamodules parked in storage at the end."""


Progress = Callable[[int, int, float], None]
OnTransition = Callable[[TransitionRecord], None]


class Engine(Protocol):
    def __call__(
        self,
        job: WorldJob,
        progress: Progress | None = None,
        on_transition: OnTransition | None = None,
    ) -> WorldRun: ...


def lattice_engine(
    job: WorldJob, progress: Progress | None = None, on_transition: OnTransition | None = None
) -> WorldRun:
    """``job`` in the lattice world (planner.worlds.lattice)."""
    world = assembly_world(
        job.recipe,
        job.strategy,
        job.seed,
        list(job.starts),
        obstacles=job.obstacles,
        params=job.params,
        plan=job.plan,
        floor=job.floor,
        around=job.around,
    )
    world.set_faults(job.faults)
    result = world.run(progress, on_transition)
    return WorldRun(
        result=result,
        states=tuple(c.state for c in world.ctl),
        dead=dict(world.dead),
        takers={k: set(v) for k, v in world.takers.items()},
        done=tuple(i for i, c in enumerate(world.ctl) if c.done),
        seed_of={i: c.seed for i, c in enumerate(world.ctl) if c.done and c.seed is not None},
        parked=frozenset(i for i, c in enumerate(world.ctl) if c.parked),
    )


def stacked(parts: Sequence[np.ndarray | None]) -> np.ndarray | None:
    """The non-empty (M, 3) cell arrays of ``parts`` in one, or None."""
    got = [np.asarray(p, dtype=np.int64).reshape(-1, 3) for p in parts if p is not None and len(p)]
    return np.concatenate(got) if got else None


__all__ = ["Engine", "WorldJob", "WorldRun", "lattice_engine", "stacked"]
