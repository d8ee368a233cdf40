"""The REST API's rooms: the rooms of the library, and the room and reshape jobs.

A room is checked before it is saved or run (studio.core.rooms.parse_room): a bad one answers
422 with ``detail`` (the message, naming the field and the piece) and the ``field``, ``piece``
and ``cells`` at fault, and nothing is saved or started.
"""

from __future__ import annotations

from typing import Annotated, Any

from fastapi import APIRouter, HTTPException, Path
from fastapi.responses import JSONResponse
from pydantic import AfterValidator, Field

from studio.core import room_jobs, rooms, service, strict_json
from studio.core.job_kinds import WorldName
from studio.core.jobs import JobError, JobManager
from studio.core.library import Library, LibraryError, NotFound
from studio.core.strict_json import printable
from studio.web.bodies import Strict as _Strict

Name = Annotated[
    str, Field(min_length=1, max_length=120), AfterValidator(lambda v: printable(v, "name"))
]
RoomId = Annotated[int, Path(ge=1, le=2**62)]
Yawed = Annotated[list[int], Field(min_length=3, max_length=3)]


class RoomIn(_Strict):
    room: dict[str, Any]
    """A room file (format roombots-room); its designs may name library designs."""
    name: Name | None = None
    """The name to save it as (default: the room's own "name")."""
    overwrite: bool = False


class RoomPatch(_Strict):
    name: Name | None = None
    room: dict[str, Any] | None = None


class RoomJobIn(_Strict):
    room: dict[str, Any] | None = None
    """A room file, or ``room_id``: a room of the library."""
    room_id: Annotated[int, Field(ge=1, le=2**62)] | None = None
    strategy: Annotated[str, Field(min_length=1, max_length=40)] = "reserve"
    world: WorldName = "lattice"
    seed: Annotated[int, Field(ge=0, le=2**31 - 1)] = 0
    fail: Annotated[int, Field(ge=0, le=room_jobs.MAX_FAIL)] = 0
    """Metamodules that fail during the run (the engine's --fail N)."""


class ReshapeIn(RoomJobIn):
    piece: Name
    """The piece of the room to reshape or move."""
    to: dict[str, Any] | None = None
    """The design to turn it into ({template}, {library}, {shape}, {recipe}); None: itself."""
    at: Yawed | None = None
    """Where it goes, [i, j, yaw]; None: where it stands."""
    baseline: bool = False
    """Also measure moves_from_scratch (take the piece apart, build the new one from storage)
    by running it: the job takes about three times as long."""


def refusal(exc: service.BadInput | LibraryError) -> JSONResponse:
    """A 422 answer naming what is wrong (and, for a room, its field, piece and cells)."""
    body: dict[str, Any] = {"detail": strict_json.safe_text(str(exc), 2000)}
    if isinstance(exc, rooms.RoomRefused):
        body.update(field=exc.field, piece=exc.piece, cells=exc.cells)
    return JSONResponse(body, status_code=422)


def _checked(doc: dict[str, Any], library: Library) -> dict[str, Any]:
    """``doc`` once parse_room accepted it (RoomRefused otherwise)."""
    rooms.parse_room(doc, library)
    return doc


def room_routes(library: Library, jobs: JobManager) -> APIRouter:
    """GET/POST /api/rooms, GET/PATCH/DELETE /api/rooms/{id}, POST /api/jobs/room|reshape."""
    router = APIRouter()
    store = rooms.RoomStore(library)

    @router.get("/api/rooms")
    def list_rooms() -> list[dict[str, Any]]:
        return [r.summary() for r in store.list()]

    @router.post("/api/rooms", status_code=201, response_model=None)
    def save_room(body: RoomIn) -> dict[str, Any] | JSONResponse:
        try:
            doc = _checked(body.room, library)
            return store.save(doc, name=body.name, overwrite=body.overwrite).as_json()
        except LibraryError as exc:
            if "exists" in str(exc):
                raise HTTPException(409, str(exc)) from exc
            return refusal(exc)
        except service.BadInput as exc:
            return refusal(exc)

    @router.get("/api/rooms/{room_id}")
    def get_room(room_id: RoomId) -> dict[str, Any]:
        try:
            return store.get(room_id).as_json()
        except NotFound as exc:
            raise HTTPException(404, str(exc)) from exc

    @router.patch("/api/rooms/{room_id}", response_model=None)
    def patch_room(room_id: RoomId, body: RoomPatch) -> dict[str, Any] | JSONResponse:
        try:
            doc = None if body.room is None else _checked(body.room, library)
            return store.update(room_id, name=body.name, doc=doc).as_json()
        except NotFound as exc:
            raise HTTPException(404, str(exc)) from exc
        except LibraryError as exc:
            if "exists" in str(exc):
                raise HTTPException(409, str(exc)) from exc
            return refusal(exc)
        except service.BadInput as exc:
            return refusal(exc)

    @router.delete("/api/rooms/{room_id}", status_code=204)
    def delete_room(room_id: RoomId) -> None:
        try:
            store.delete(room_id)
        except NotFound as exc:
            raise HTTPException(404, str(exc)) from exc

    router.include_router(_room_job_routes(library, jobs, store))
    return router


def _job_room(body: RoomJobIn, library: Library, store: rooms.RoomStore) -> dict[str, Any]:
    """The job's room: the given document or the stored one, designs inline, checked; the
    options checked as well."""
    if (body.room is None) == (body.room_id is None):
        raise service.BadInput("room: give either room (a room file) or room_id, not both")
    if body.room_id is not None:
        try:
            doc = store.get(body.room_id).room
        except NotFound as exc:
            raise service.BadInput(f"room_id: {exc}") from exc
    else:
        doc = body.room
    assert doc is not None
    doc = rooms.inline_designs(doc, library)
    rooms.parse_room(doc)
    strategies = service.assembly_strategies()
    if body.strategy not in strategies:
        raise service.BadInput(
            f"strategy: unknown {body.strategy!r}; valid: {', '.join(strategies)}"
        )
    if body.world == "mujoco" and not room_jobs.mujoco_rooms_available():
        raise service.BadInput(
            f"world: 'mujoco' is not available in this build ({room_jobs.MUJOCO_ENGINE} is missing)"
        )
    return doc


def _room_job_routes(library: Library, jobs: JobManager, store: rooms.RoomStore) -> APIRouter:
    router = APIRouter()

    def submit(kind: str, params: dict[str, Any]) -> dict[str, Any]:
        try:
            return jobs.submit(kind, params).status()
        except JobError as exc:
            raise HTTPException(429 if "too many" in str(exc) else 422, str(exc)) from exc

    def options(body: RoomJobIn) -> dict[str, Any]:
        return {
            "strategy": body.strategy,
            "world": body.world,
            "seed": body.seed,
            "fail": body.fail,
        }

    @router.post("/api/jobs/room", status_code=202, response_model=None)
    def start_room(body: RoomJobIn) -> dict[str, Any] | JSONResponse:
        """Build every piece of a room from its storage area (planner.adaptive.run_room)."""
        try:
            doc = _job_room(body, library, store)
            if not doc.get("pieces"):
                raise service.BadInput("room.pieces: the room has no piece to build")
        except service.BadInput as exc:
            return refusal(exc)
        return submit("room", {"room": doc, **options(body)})

    @router.post("/api/jobs/reshape", status_code=202, response_model=None)
    def start_reshape(body: ReshapeIn) -> dict[str, Any] | JSONResponse:
        """Rebuild a built piece of a room as another design (``to``) and/or at another place
        (``at``) while the others stay (planner.adaptive.reshape_in_room)."""
        try:
            doc = _job_room(body, library, store)
            to = None if body.to is None else rooms.inline_design(body.to, library, "to")
            room_jobs.reshaped_room(doc, body.piece, to, body.at)  # it fits there
        except service.BadInput as exc:
            return refusal(exc)
        params = {"room": doc, "piece": body.piece, "to": to, "at": body.at}
        return submit("reshape", {**params, "baseline": body.baseline, **options(body)})

    return router
