"""The job kinds the studio runs: assembly and gait optimisation, as adapters over planner/sim.

Each takes JSON parameters and a JobContext, reports progress through it, and returns a JSON
result. A missing engine makes the job fail with a message naming the missing module.
"""

from __future__ import annotations

from typing import Any

from studio import service
from studio.jobs import JobContext, JobManager


def assembly_job(params: dict[str, Any], ctx: JobContext) -> dict[str, Any]:
    """params: recipe (a recipe document), strategy, world, seed. Result: figures + trace."""
    recipe = service.recipe_from_json(params["recipe"])
    asm = service._module("planner.assembly", "assembly")  # noqa: SLF001
    world = params.get("world", "lattice")
    if world != "lattice":
        raise service.Unavailable(f"the {world} assembly world is not available in this build")

    def progress(*args: Any, **kwargs: Any) -> None:
        fraction, message, data = service.assembly_progress_args(args, kwargs)
        ctx.progress(fraction, message, data)

    result = asm.run_assembly(
        recipe, strategy=str(params.get("strategy", "greedy")),
        seed=int(params.get("seed", 0)), progress=progress,
    )
    out = result.as_json(with_trace=True)
    out["type"] = recipe.type_name
    out["strategy"] = str(params.get("strategy", "greedy"))
    out["seed"] = int(params.get("seed", 0))
    out["world"] = world
    return out


def gait_job(params: dict[str, Any], ctx: JobContext) -> dict[str, Any]:
    """params: robot, mode, particles, iterations, seed, duration (see service)."""
    return service.run_gait_optimisation(params, ctx.progress)


def register_default_kinds(jobs: JobManager) -> JobManager:
    jobs.register("assembly", assembly_job)
    jobs.register("gait", gait_job)
    return jobs
