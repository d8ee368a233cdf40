"""The job kinds the studio runs: assembly, gait optimisation, and a room's assembly and reshape
(studio.core.room_jobs), as adapters over planner/sim.

Each takes JSON parameters and a JobContext, reports progress through it, and returns a JSON
result. A missing engine makes the job fail with a message naming the missing module.

An assembly job streams its poses while it runs (``ctx.stream``), first a header, then items:

- lattice world: ``{"stream": "lattice", "type", "starts"}``, then ``{"record": <the
  TransitionRecord as JSON>}`` as each transition is computed;
- MuJoCo world: ``{"stream": "frames", "type", "parts", "starts"}``, then ``{"frame": (time s,
  pos (P, 3) m, quat (P, 4) w x y z)}`` for each frame of sim's pose stream (numpy arrays).

The room and reshape jobs stream as a lattice assembly does, in either world.
"""

from __future__ import annotations

import contextlib
import multiprocessing
import os
from collections.abc import Callable
from typing import Any, Literal, get_args

from studio.core import forked, room_jobs, service
from studio.core.jobs import Cancelled, JobContext, JobManager

WorldName = Literal["lattice", "mujoco"]
"""The assembly worlds: planner.worlds' lattice world, sim.assembly's MuJoCo one."""
WORLDS: tuple[WorldName, ...] = get_args(WorldName)
MUJOCO_MODULE = "sim.assembly.world"
"""Where sim's physical assembly world lives (run_mujoco_assembly, issue 6)."""


def mujoco_world_available() -> bool:
    try:
        return hasattr(
            service.optional_module(MUJOCO_MODULE, "the MuJoCo assembly world"),
            "run_mujoco_assembly",
        )
    except Exception:  # noqa: BLE001 - a module that fails to import is not usable
        return False


IN_PROCESS = os.environ.get("ROOMBOTS_STUDIO_JOBS_IN_PROCESS") == "1"
"""Run assembly and room jobs in the studio's own process (thread) instead of a forked child."""


class _PipeContext:
    """The JobContext a forked child sees: reports go up the pipe, cancel comes down it."""

    def __init__(self, conn: Any) -> None:
        self.conn = conn
        self._cancelled = False

    @property
    def cancelled(self) -> bool:
        if not self._cancelled and self.conn.poll():
            self._cancelled = self.conn.recv() == "cancel"
        return self._cancelled

    def progress(self, fraction: float, message: str = "", data: Any = None) -> None:
        if self.cancelled:
            raise Cancelled()
        self.conn.send(("progress", fraction, message, data))

    def stream(self, item: Any) -> None:
        if self.cancelled:
            raise Cancelled()
        self.conn.send(("stream", item))


CHILD_NICE = int(os.environ.get("ROOMBOTS_STUDIO_CHILD_NICE", "10"))
"""The planner child runs this much nicer than the studio, so that on few cores its loop does
not take the core that the player thread and viser's sender need (docs/studio.md, "Figures")."""


Run = Callable[[dict[str, Any], JobContext], dict[str, Any]]
"""What a forked child runs: a job function (params, context) -> result."""


def _child(run: Run, params: dict[str, Any], conn: Any, parent: int) -> None:
    forked.die_with(parent)
    forked.drop_sockets(conn.fileno())
    with contextlib.suppress(OSError):  # not allowed here: run at the studio's priority
        os.nice(CHILD_NICE)
    try:
        out = run(params, _PipeContext(conn))  # type: ignore[arg-type]
    except Cancelled:
        conn.send(("cancelled",))
    except BaseException as exc:  # noqa: BLE001 - reported to the parent, which raises it
        conn.send(("error", type(exc).__name__, str(exc), isinstance(exc, service.BadInput)))
    else:
        conn.send(("done", out))
    conn.close()


def _in_child(params: dict[str, Any], ctx: JobContext, run: Run | None = None) -> dict[str, Any]:
    """Run the assembly (or ``run``) in a forked child (it inherits the studio's warm planner
    caches), so the planner does not share this process's interpreter lock with viser's
    websocket sender while poses stream; its reports reach ``ctx`` here, cancellation kills it."""
    mp = multiprocessing.get_context("fork")
    here, there = mp.Pipe()
    args = (run or _assembly, params, there, os.getpid())
    child = mp.Process(target=_child, args=args, daemon=True)
    child.start()
    there.close()
    try:
        while True:
            if ctx.cancelled:
                raise Cancelled()
            if not here.poll(0.05):
                if not child.is_alive() and not here.poll():
                    raise RuntimeError(f"the job process ended ({child.exitcode})")
                continue
            msg = here.recv()
            if msg[0] == "progress":
                ctx.progress(*msg[1:])
            elif msg[0] == "stream":
                ctx.stream(msg[1])
            elif msg[0] == "done":
                return msg[1]
            elif msg[0] == "cancelled":
                raise Cancelled()
            else:
                _, name, text, bad = msg
                raise (service.BadInput if bad else RuntimeError)(
                    text if bad else f"{name}: {text}"
                )
    finally:
        if child.is_alive():
            child.kill()
        child.join(timeout=5)
        here.close()


def assembly_job(params: dict[str, Any], ctx: JobContext) -> dict[str, Any]:
    """params: recipe (a recipe document), strategy, world, seed. Result: figures + trace.

    Either world runs in a forked child process (``_in_child``) unless
    ``ROOMBOTS_STUDIO_JOBS_IN_PROCESS=1``: cancel kills it at once (a MuJoCo run in a thread
    here stopped only at its next report, and finding a build order reports nothing for
    seconds)."""
    return _forked(_assembly, params, ctx)


def _assembly(params: dict[str, Any], ctx: JobContext) -> dict[str, Any]:
    recipe = service.recipe_from_json(params["recipe"])
    asm = service.optional_module("planner.worlds.assemble", "assembly")
    from planner.worlds.results import state_json

    world = params.get("world", "lattice")
    if world not in WORLDS:
        raise service.BadInput(f"world must be one of {', '.join(WORLDS)}, got {world!r}")
    strategy = str(params.get("strategy", "greedy"))
    seed = int(params.get("seed", 0))
    recipe, recipe_changed = _buildable(recipe, ctx)
    starts = asm.default_starts(recipe)
    fraction = [0.0]

    def progress(*args: Any, **kwargs: Any) -> None:
        fraction[0], message, data = service.assembly_progress_args(args, kwargs)
        ctx.progress(fraction[0], message, data)

    if world == "lattice":
        ctx.stream(
            {
                "stream": "lattice",
                "type": recipe.type_name,
                "starts": [state_json(s) for s in starts],
            }
        )
        result = asm.run_assembly(
            recipe,
            strategy=strategy,
            seed=seed,
            starts=starts,
            progress=progress,
            on_transition=lambda rec: ctx.stream({"record": rec.as_json()}),
            reorder=False,
        )
    else:
        mj = service.optional_module(MUJOCO_MODULE, "the MuJoCo assembly world")
        from planner.geometry.metamodule import PART_NAMES

        filled = [0]

        def on_frame(frame: Any) -> None:
            for ev in getattr(frame, "events", ()):
                if ev.get("kind") == "seed_filled":
                    filled[0] += 1
                    progress(filled[0], len(recipe.seeds), float(frame.time))
            ctx.stream({"frame": (float(frame.time), frame.pos, frame.quat)})

        ctx.stream(
            {
                "stream": "frames",
                "type": recipe.type_name,
                "parts": [p.split(".")[-1] for _ in starts for p in PART_NAMES],
                "starts": [state_json(s) for s in starts],
            }
        )
        result = mj.run_mujoco_assembly(recipe, strategy, seed, starts=starts, on_frame=on_frame)
    out = result.as_json(with_trace=True)
    out["type"] = recipe.type_name
    out["strategy"] = strategy
    out["seed"] = seed
    out["world"] = world
    out["recipe_changed"] = recipe_changed
    if recipe_changed:
        out["recipe"] = service.recipe_to_json(recipe)
    return out


def _buildable(recipe: Any, ctx: JobContext) -> tuple[Any, bool]:
    """The recipe in an order in which every seed can be reached from the floor; another
    cover of the same cells when it has none (planner.recipes.for_assembly; minutes for a sofa with
    an empty map cache, reported as progress)."""
    rec = service.optional_module("planner.recipes.for_assembly", "assembly recipes")
    from planner.navigation.seeds import watch_map_searches

    ctx.progress(0.0, "finding a build order (approach maps)")
    watch = MapProgress(len(recipe.seeds), ctx)

    def note(cover: int, message: str) -> None:
        watch.phase = f"the recipe's seeds cannot all be reached: {message}"
        ctx.progress(0.0, watch.phase)

    try:
        with watch_map_searches(watch.searched):
            return rec.buildable_recipe(recipe, progress=note)
    except rec.RecipeError as exc:
        raise service.BadInput(f"no buildable recipe: {exc}") from exc


class MapProgress:
    """The build-order search's progress while it searches approach maps (a cold cache): maps
    searched of about one per seed, and the time left at the mean time per map so far (a
    reorder or another cover searches more: the estimate is a lower bound)."""

    def __init__(self, seeds: int, ctx: JobContext) -> None:
        self.seeds = max(seeds, 1)
        self.ctx = ctx
        self.phase = "finding a build order"
        self.count = 0
        self.seconds = 0.0

    def searched(self, seconds: float) -> None:
        self.count += 1
        self.seconds += seconds
        left = max(self.seeds - self.count, 0) * self.seconds / self.count
        self.ctx.progress(
            min(self.count / self.seeds, 1.0),
            f"{self.phase}: {self.count} approach maps searched in {self.seconds:.0f} s, "
            f"about {left:.0f} s left",
        )


def gait_job(params: dict[str, Any], ctx: JobContext) -> dict[str, Any]:
    """params: robot, mode, particles, iterations, seed, duration (see service). Runs in a
    forked child (unless IN_PROCESS): an iteration of a big swarm takes tens of seconds, and a
    cancel kills the child at once instead of waiting for the iteration's progress report."""
    if IN_PROCESS:
        return _gait(params, ctx)
    return _in_child(params, ctx, _gait)


def _gait(params: dict[str, Any], ctx: JobContext) -> dict[str, Any]:
    return service.run_gait_optimisation(params, ctx.progress)


def _forked(run: Run, params: dict[str, Any], ctx: JobContext) -> dict[str, Any]:
    """``run`` in a forked child (here when IN_PROCESS)."""
    if not IN_PROCESS:
        return _in_child(params, ctx, run)
    return run(params, ctx)


def room_job(params: dict[str, Any], ctx: JobContext) -> dict[str, Any]:
    """params: room (designs inline), strategy, seed, fail, world (studio.core.room_jobs)."""
    return _forked(room_jobs.room_run, params, ctx)


def reshape_job(params: dict[str, Any], ctx: JobContext) -> dict[str, Any]:
    """params: room, piece, to, at, strategy, seed, fail, world (studio.core.room_jobs)."""
    return _forked(room_jobs.reshape_run, params, ctx)


def register_default_kinds(jobs: JobManager) -> JobManager:
    jobs.register("assembly", assembly_job)
    jobs.register("gait", gait_job)
    jobs.register("room", room_job)
    jobs.register("reshape", reshape_job)
    return jobs
