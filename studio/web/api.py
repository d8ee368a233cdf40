"""The studio's REST API (FastAPI, OpenAPI at /openapi.json, docs at /docs).

Same operations as the UI: shapes and recipes (generate, validate, import, export), templates,
the design library, assembly and gait jobs; rooms and their jobs (studio.web.room_api). Bad
input answers 422 with a ``detail`` that names the problem; every body passes
studio.web.body_gate first (413 over ``max_body_bytes``, 408 when slow, 422 when not strict
JSON), every request studio.web.guards.HostCheck. Recipe solves run in a solve pool's children
(studio.core.solve_pool).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Annotated, Any, Literal

import anyio
import anyio.to_thread
from fastapi import APIRouter, FastAPI, HTTPException, Path, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse, Response
from pydantic import AfterValidator, Field
from starlette.exceptions import HTTPException as StarletteHTTPException

from planner.geometry.metamodule import TYPE_NAMES
from studio.core import service, strict_json
from studio.core.editor import Cell
from studio.core.jobs import JobManager
from studio.core.library import Library, LibraryError, NotFound
from studio.core.solve_pool import Busy, SolvePool, TimedOut
from studio.web.bodies import Strict
from studio.web.bodies import bad_input as _bad
from studio.web.body_gate import BODY_TIMEOUT_S, BodyLimit
from studio.web.guards import (
    LOOPBACK_HOSTS,
    HostCheck,
    OriginCheck,
    TokenCheck,
    without_paths,
)
from studio.web.job_api import job_routes, job_start_routes
from studio.web.room_api import room_routes

MAX_BODY_BYTES = 2_000_000
MAX_CELLS = 4000
MAX_ERRORS = 20
"""Most validation errors one 422 lists."""

TypeName = Literal["PAR", "PER", "SRS", "SRZ"]
assert set(TYPE_NAMES) == {"PAR", "PER", "SRS", "SRZ"}
Coord = Annotated[int, Field(strict=True, ge=-service.COORD_LIMIT, le=service.COORD_LIMIT)]
"""A strict integer (docs/formats.md: not true, "2" or 1.0) within the files' limit."""
CellT = Annotated[list[Coord], Field(min_length=3, max_length=3)]
Cells = Annotated[list[CellT], Field(max_length=MAX_CELLS)]


def _printable_name(v: str) -> str:
    return strict_json.printable(v, "name")


Name = Annotated[str, Field(min_length=1, max_length=120), AfterValidator(_printable_name)]
"""Printable text only: no control characters, terminal escapes or right-to-left overrides."""


class ShapeIn(Strict):
    name: Name = "design"
    cells: Cells


class GenerateIn(ShapeIn):
    type: TypeName = "SRZ"
    time_limit_s: Annotated[float, Field(gt=0, le=60)] = 5.0


class DesignIn(Strict):
    name: Name
    cells: Cells
    recipe: dict[str, Any] | None = None
    gaits: list[dict[str, Any]] = []
    places: list[dict[str, Any]] = []
    overwrite: bool = False


class DesignPatch(Strict):
    name: Name | None = None
    cells: Cells | None = None
    recipe: dict[str, Any] | None = None
    gaits: list[dict[str, Any]] | None = None
    places: list[dict[str, Any]] | None = None


def _errors(exc: RequestValidationError) -> list[dict[str, Any]]:
    """Pydantic's errors without the input they quote (unbounded, and maybe not renderable):
    type, location and message, each bounded."""
    out = []
    for e in list(exc.errors())[:MAX_ERRORS]:
        loc = [v if isinstance(v, int) else strict_json.safe_text(str(v), 60) for v in e["loc"]]
        out.append(
            {
                "type": strict_json.safe_text(str(e.get("type", "")), 60),
                "loc": loc[:12],
                "msg": strict_json.safe_text(str(e.get("msg", ""))),
            }
        )
    return out


def _cells(cells: list[list[int]]) -> list[tuple[int, int, int]]:
    try:
        return service.parse_cells(cells)
    except service.BadInput as exc:
        raise _bad(exc) from exc


def _check_recipe(doc: dict[str, Any] | None) -> None:
    """A design's recipe, when it has one, is a recipe file (checked before anything is saved)."""
    if doc is None:
        return
    try:
        service.recipe_from_json(doc)
    except service.BadInput as exc:
        raise HTTPException(422, f"recipe: {exc}") from exc


def create_app(
    library: Library,
    jobs: JobManager,
    max_body_bytes: int = MAX_BODY_BYTES,
    allowed_hosts: Iterable[str] = LOOPBACK_HOSTS,
    body_timeout_s: float = BODY_TIMEOUT_S,
    solve_pool: SolvePool | None = None,
    token: str | None = None,
) -> FastAPI:
    """The API over ``library`` and ``jobs``: one router per resource; requests must name one
    of ``allowed_hosts`` in their Host header (studio.web.guards.HostCheck), come from no other
    site's page when they change anything (OriginCheck) and, with a ``token``, carry it
    (TokenCheck)."""
    app = FastAPI(
        title="Roombots Studio API",
        version="1",
        description="Design furniture from Roombots metamodules: recipes, library, jobs.",
    )
    app.state.library = library
    app.state.jobs = jobs
    from studio.web.offline_docs import serve_docs_offline  # /docs and /redoc with no CDN

    serve_docs_offline(app)

    @app.exception_handler(service.Unavailable)
    async def _unavailable(_: Request, exc: service.Unavailable) -> JSONResponse:
        return JSONResponse({"detail": str(exc)}, status_code=503)

    @app.exception_handler(RequestValidationError)
    async def _invalid(_: Request, exc: RequestValidationError) -> JSONResponse:
        return JSONResponse({"detail": _errors(exc)}, status_code=422)

    @app.exception_handler(StarletteHTTPException)
    async def _http(_: Request, exc: StarletteHTTPException) -> JSONResponse:
        detail = exc.detail if isinstance(exc.detail, str) else str(exc.detail)
        return JSONResponse(
            {"detail": without_paths(strict_json.safe_text(detail, 2000))},
            status_code=exc.status_code,
            headers=exc.headers,
        )

    app.include_router(_health_routes())
    app.include_router(_shape_routes())
    app.include_router(_recipe_routes(solve_pool or SolvePool()))
    app.include_router(_library_routes(library))
    app.include_router(job_start_routes(jobs))
    app.include_router(room_routes(library, jobs))
    app.include_router(job_routes(jobs))
    app.add_middleware(BodyLimit, limit=max_body_bytes, timeout_s=body_timeout_s)
    if token:
        app.add_middleware(TokenCheck, token=token)
    app.add_middleware(OriginCheck, allowed=tuple(allowed_hosts))
    app.add_middleware(HostCheck, allowed=tuple(allowed_hosts))
    return app


def _health_routes() -> APIRouter:
    router = APIRouter()

    @router.get("/api/health")
    def health() -> dict[str, Any]:
        return {"ok": True, "features": service.feature_status()}

    return router


def _shape_routes() -> APIRouter:
    """Templates and shapes."""
    router = APIRouter()

    @router.get("/api/templates")
    def templates() -> list[str]:
        return service.list_templates()

    @router.get("/api/templates/{name}")
    def template(name: Annotated[str, Path(max_length=80)]) -> dict[str, Any]:
        try:
            tname, cells = service.load_template(name)
        except service.BadInput as exc:
            raise _bad(exc, 404) from exc
        return service.shape_to_json(tname, cells)

    @router.post("/api/shapes/validate")
    def validate_shape(body: ShapeIn) -> dict[str, Any]:
        return service.shape_summary(_cells(body.cells))

    @router.post("/api/shapes/export")
    def export_shape(body: ShapeIn) -> dict[str, Any]:
        return service.shape_to_json(body.name, _cells(body.cells))

    @router.post("/api/shapes/import")
    def import_shape(doc: dict[str, Any]) -> dict[str, Any]:
        try:
            name, cells = service.shape_from_json(doc)
        except service.BadInput as exc:
            raise _bad(exc) from exc
        return {"name": name, "cells": [list(c) for c in cells], **service.shape_summary(cells)}

    return router


def _solve(cells: list[Cell], type_name: str, time_limit_s: float, name: str) -> dict[str, Any]:
    """A recipe solve's answer (run in a solve pool's child)."""
    return service.generate_recipe(cells, type_name, time_limit_s=time_limit_s, name=name).as_json()


def _recipe_routes(pool: SolvePool) -> APIRouter:
    router = APIRouter()

    # threads of their own to wait for the pool in, so that waiting solves never take the
    # threads that every other route runs in
    waiting = anyio.CapacityLimiter(pool.workers + pool.queued + 1)

    @router.post("/api/recipes/generate")
    async def generate(body: GenerateIn) -> JSONResponse:
        """Solved in a child process of the solve pool (studio.core.solve_pool): 429 when it is
        full, the time limit kept even under load."""
        args = (_cells(body.cells), body.type, body.time_limit_s, body.name)
        try:
            out = await anyio.to_thread.run_sync(
                pool.run, _solve, args, body.time_limit_s, limiter=waiting
            )
        except Busy as exc:
            raise HTTPException(429, str(exc)) from exc
        except TimedOut as exc:
            raise HTTPException(422, str(exc)) from exc
        error = out.get("error") or {}
        if error.get("code") == "unavailable":
            raise HTTPException(503, error["message"])
        return JSONResponse(out, status_code=200 if out["ok"] else 422)

    @router.post("/api/recipes/validate")
    def validate_recipe(doc: dict[str, Any]) -> dict[str, Any]:
        try:
            recipe = service.recipe_from_json(doc)
        except service.BadInput as exc:
            raise _bad(exc) from exc
        return {
            "ok": True,
            "name": recipe.name,
            "type": recipe.type_name,
            "seeds": len(recipe.seeds),
        }

    @router.post("/api/recipes/import")
    def import_recipe(doc: dict[str, Any]) -> dict[str, Any]:
        try:
            recipe = service.recipe_from_json(doc)
        except service.BadInput as exc:
            raise _bad(exc) from exc
        cells = sorted({tuple(int(v) for v in c) for s in recipe.seeds for c in s.cells})
        return {"recipe": service.recipe_to_json(recipe), "cells": [list(c) for c in cells]}

    @router.post("/api/recipes/export")
    def export_recipe(doc: dict[str, Any]) -> dict[str, Any]:
        """Normalise a recipe document to the current file format (validating it)."""
        try:
            return service.recipe_to_json(service.recipe_from_json(doc))
        except service.BadInput as exc:
            raise _bad(exc) from exc

    return router


def _library_routes(library: Library) -> APIRouter:
    """The design library."""
    router = APIRouter()

    @router.get("/api/designs")
    def list_designs() -> list[dict[str, Any]]:
        return [d.summary() for d in library.list()]

    @router.post("/api/designs", status_code=201)
    def save_design(body: DesignIn) -> dict[str, Any]:
        _check_recipe(body.recipe)
        try:
            d = library.save(
                body.name,
                [list(c) for c in _cells(body.cells)],
                body.recipe,
                body.gaits,
                body.places,
                overwrite=body.overwrite,
            )
        except LibraryError as exc:
            raise _bad(exc, 409 if "exists" in str(exc) else 422) from exc
        return d.as_json()

    @router.get("/api/designs/{design_id}")
    def get_design(design_id: Annotated[int, Path(ge=1, le=2**62)]) -> dict[str, Any]:
        try:
            return library.get(design_id).as_json()
        except NotFound as exc:
            raise _bad(exc, 404) from exc

    @router.get(
        "/api/designs/{design_id}/thumbnail.png",
        response_class=Response,
        responses={200: {"content": {"image/png": {}}}},
    )
    def design_thumbnail(design_id: Annotated[int, Path(ge=1, le=2**62)]) -> Response:
        """The design's picture, as the Library tab lists it (studio.core.thumbnails)."""
        from studio.core.thumbnails import design_thumbnail_png

        try:
            d = library.get(design_id)
        except NotFound as exc:
            raise _bad(exc, 404) from exc
        return Response(design_thumbnail_png(d.cells, d.recipe), media_type="image/png")

    @router.patch("/api/designs/{design_id}")
    def patch_design(
        design_id: Annotated[int, Path(ge=1, le=2**62)], body: DesignPatch
    ) -> dict[str, Any]:
        fields = body.model_dump(exclude_unset=True)
        if "cells" in fields and fields["cells"] is not None:
            fields["cells"] = [list(c) for c in _cells(fields["cells"])]
        for key in ("name", "cells", "gaits", "places"):
            if key in fields and fields[key] is None:
                raise HTTPException(422, f"{key} cannot be null")
        _check_recipe(fields.get("recipe"))
        try:
            return library.update(design_id, **fields).as_json()
        except NotFound as exc:
            raise _bad(exc, 404) from exc
        except LibraryError as exc:
            raise _bad(exc, 409 if "exists" in str(exc) else 422) from exc

    @router.delete("/api/designs/{design_id}", status_code=204)
    def delete_design(design_id: Annotated[int, Path(ge=1, le=2**62)]) -> None:
        try:
            library.delete(design_id)
        except NotFound as exc:
            raise _bad(exc, 404) from exc

    return router
