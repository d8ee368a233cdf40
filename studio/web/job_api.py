"""The API's job routes: assembly and gait jobs checked and queued, and every job's status,
result, stream and cancel (rooms' jobs start in studio.web.room_api)."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from fastapi import APIRouter, HTTPException, Path, Query
from pydantic import Field

from studio.core import service
from studio.core.design_robot import write_structure
from studio.core.job_kinds import WorldName, mujoco_world_available
from studio.core.jobs import FAILED, Job, JobError, JobManager
from studio.web.bodies import Strict as _Strict
from studio.web.bodies import bad_input as _bad
from studio.web.guards import without_paths


class AssemblyIn(_Strict):
    recipe: dict[str, Any]
    strategy: Annotated[str, Field(min_length=1, max_length=40)] = "greedy"
    world: WorldName = "lattice"
    seed: Annotated[int, Field(ge=0, le=2**31 - 1)] = 0


class GaitIn(_Strict):
    robot: Literal["module", "PAR", "PER", "SRS", "SRZ", "quad6", "design"] = "PER"
    """"design": the structure built from ``recipe`` (studio.core.design_robot)."""
    recipe: dict[str, Any] | None = None
    mode: Literal["rotation", "hybrid-rotation", "oscillation", "hybrid"] = "hybrid"
    optimizer: Literal["pso"] = "pso"
    particles: Annotated[int, Field(ge=2, le=200)] = 12
    iterations: Annotated[int, Field(ge=1, le=500)] = 20
    seed: Annotated[int, Field(ge=0, le=2**31 - 1)] = 0
    duration: Annotated[float, Field(ge=3.0, le=30.0)] = 6.0


def _jsonable(item: Any) -> Any:
    """A stream item with numpy arrays as (rounded) lists."""
    import numpy as np

    if isinstance(item, dict):
        return {k: _jsonable(v) for k, v in item.items()}
    if isinstance(item, list | tuple):
        return [_jsonable(v) for v in item]
    if isinstance(item, np.ndarray):
        return np.round(item.astype(np.float64), 5).tolist()
    return item


def job_start_routes(jobs: JobManager) -> APIRouter:
    """Assembly and gait jobs, checked before they are queued."""
    router = APIRouter()

    def _submit(kind: str, params: dict[str, Any], prepare: Any = None) -> dict[str, Any]:
        try:
            return without_paths(jobs.submit(kind, params, prepare=prepare).status())
        except JobError as exc:
            raise _bad(exc, 429 if "too many" in str(exc) else 422) from exc

    @router.post("/api/jobs/assembly", status_code=202)
    def start_assembly(body: AssemblyIn) -> dict[str, Any]:
        strategies = service.assembly_strategies()
        if body.strategy not in strategies:
            raise HTTPException(
                422, f"unknown strategy {body.strategy!r}; valid: {', '.join(strategies)}"
            )
        try:
            service.recipe_from_json(body.recipe)
        except service.BadInput as exc:
            raise _bad(exc) from exc
        if body.world == "mujoco" and not mujoco_world_available():
            raise HTTPException(
                422, "world 'mujoco' is not available in this build (sim.assembly.world is missing)"
            )
        return _submit("assembly", body.model_dump())

    @router.post("/api/jobs/gait", status_code=202)
    def start_gait(body: GaitIn) -> dict[str, Any]:
        params = body.model_dump()
        recipe = params.pop("recipe")
        if body.robot != "design":
            if recipe is not None:
                raise HTTPException(422, "'recipe' is only for robot 'design'")
            return _submit("gait", params)
        if recipe is None:
            raise HTTPException(422, "robot 'design' needs a 'recipe' (a recipe document)")
        try:
            ds = service.design_robot_structure(recipe, str(recipe.get("name", "design")))
        except (service.BadInput, ValueError) as exc:
            raise _bad(exc) from exc

        def with_structure_file(p: dict[str, Any]) -> dict[str, Any]:
            # written once the job has its place in the queue: a refused one writes nothing
            return {**p, "robot": str(write_structure(ds))}

        return _submit("gait", params, with_structure_file)

    return router


def job_routes(jobs: JobManager) -> APIRouter:
    """The jobs queued: their status, results and streams, and cancelling them."""
    router = APIRouter()

    @router.get("/api/jobs")
    def list_jobs() -> list[dict[str, Any]]:
        return [without_paths(j.status()) for j in jobs.list()]

    def _job(job_id: str) -> Job:
        try:
            return jobs.get(job_id)
        except JobError as exc:
            raise _bad(exc, 404) from exc

    @router.get("/api/jobs/{job_id}")
    def job_status(job_id: Annotated[str, Path(max_length=64)]) -> dict[str, Any]:
        return without_paths(_job(job_id).status())

    @router.get("/api/jobs/{job_id}/result")
    def job_result(job_id: Annotated[str, Path(max_length=64)]) -> dict[str, Any]:
        job = _job(job_id)
        if job.state == FAILED:
            raise HTTPException(409, f"job failed: {job.error}")
        if job.result is None:
            raise HTTPException(409, f"job is {job.state}: no result yet")
        return without_paths(job.result)

    @router.get("/api/jobs/{job_id}/stream")
    def job_stream(
        job_id: Annotated[str, Path(max_length=64)],
        since: Annotated[int, Query(ge=0)] = 0,
        limit: Annotated[int, Query(ge=1, le=2000)] = 500,
    ) -> dict[str, Any]:
        """What the job streamed from index ``since``: an assembly's header, then its lattice
        records or MuJoCo frames (time, pos in m, quat w x y z), while it runs and after."""
        job = _job(job_id)
        items = job.stream[since : since + limit]
        return {
            "since": since,
            "next": since + len(items),
            "state": job.state,
            "items": [_jsonable(it) for it in items],
        }

    @router.post("/api/jobs/{job_id}/cancel")
    def cancel_job(job_id: Annotated[str, Path(max_length=64)]) -> dict[str, Any]:
        _job(job_id)
        return without_paths(jobs.cancel(job_id).status())

    return router
