"""Adaptive furniture in MuJoCo physics: the engine planner.adaptive's runs use for MuJoCo.

The plans are the lattice world's (planner.adaptive, planner.control.roles), run unchanged by
``MujocoWorld`` (sim.assembly.world). ``mujoco_engine`` has planner.adaptive.engine.Engine's
signature (WorldJob -> WorldRun), so ``run_room``, ``run_pieces``, ``run_reshape`` and
``reshape_in_room`` take it as ``engine=``; ``mujoco_engine_with`` makes one with other
physics or a frame stream. docs/mujoco_assembly.md, "Rooms and reshape".
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from planner.adaptive.engine import Engine, OnTransition, Progress, WorldJob, WorldRun
from sim.assembly.frames import Frame
from sim.assembly.params import AssemblyPhysics
from sim.assembly.world import MujocoWorld


def mujoco_engine_with(
    physics: AssemblyPhysics | None = None,
    frame_rate_hz: float = 30.0,
    on_frame: Callable[[Frame], None] | None = None,
) -> Engine:
    """An Engine that runs each job in a MujocoWorld with ``physics``, giving every Frame to
    ``on_frame`` (every 1 / ``frame_rate_hz`` s of physics time)."""

    def engine(
        job: WorldJob, progress: Progress | None = None, on_transition: OnTransition | None = None
    ) -> WorldRun:
        world = MujocoWorld(
            job.recipe,
            list(job.starts),
            job.strategy,
            np.random.default_rng(job.seed),
            physics,
            job.obstacles,
            frame_rate_hz,
            job.params,
            job.plan,
            job.floor,
            job.around,
        )
        world.set_faults(job.faults)
        world.on_transition = on_transition
        seen = 0
        for frame in world.stream():
            if on_frame is not None:
                on_frame(frame)
            if progress is not None and len(world.trace) > seen:
                seen = len(world.trace)
                progress(len(world.filled), len(job.recipe.seeds), world.now)
        assert world.result is not None
        ctl = world.ctl
        return WorldRun(
            result=world.result,
            states=tuple(c.state for c in ctl),
            dead=dict(world.dead),
            takers={k: set(v) for k, v in world.takers.items()},
            done=tuple(i for i, c in enumerate(ctl) if c.done),
            seed_of={i: c.seed for i, c in enumerate(ctl) if c.done and c.seed is not None},
            parked=frozenset(i for i, c in enumerate(ctl) if c.parked),
        )

    return engine


mujoco_engine: Engine = mujoco_engine_with()
"""planner.adaptive's runs in MuJoCo with the default physics (no frames)."""


__all__ = ["mujoco_engine", "mujoco_engine_with"]
