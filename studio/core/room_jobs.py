"""The room and reshape jobs: planner.adaptive's run_room and reshape_in_room as studio jobs.

Parameters are JSON (a room document whose designs are all inline, studio.core.rooms
.inline_designs); the result is the AdaptiveResult's JSON with the run's start states and
trace, so the Room tab replays it as the Assemble tab replays an assembly. While the run is
computed the job streams what an assembly job streams in the lattice world (studio.core
.job_kinds): a header ``{"stream": "lattice", "type", "starts"}``, then ``{"record": ...}`` per
TransitionRecord, whichever world runs it (every engine reports the same records). The header
comes when the engine is handed the run's world job (planner.adaptive.engine.WorldJob), whose
starts are every metamodule's, those already built into the furniture among them.
studio.core.job_kinds runs these functions (in a forked child for the lattice world).
"""

from __future__ import annotations

import copy
from typing import Any, Literal, get_args

from studio.core import rooms, service
from studio.core.jobs import JobContext

ADAPTIVE = "planner.adaptive"
"""Where run_room and reshape_in_room live."""
MUJOCO_ENGINE = "sim.assembly.adaptive"
"""Where sim's MuJoCo engine for adaptive runs lives (mujoco_engine)."""
MAX_FAIL = 4
"""The most metamodules a run may fail on purpose (``fail``: the engine's --fail N)."""
World = Literal["lattice", "mujoco"]


def mujoco_rooms_available() -> bool:
    """True when this build can run a room in the MuJoCo world (sim.assembly.adaptive)."""
    try:
        module = service.optional_module(MUJOCO_ENGINE, "the MuJoCo engine for rooms")
    except Exception:  # noqa: BLE001 - a module that fails to import is not usable
        return False
    return hasattr(module, "mujoco_engine")


def _common(params: dict[str, Any]) -> dict[str, Any]:
    """The run options every room job takes: strategy, seed, fail, world (checked)."""
    strategy = str(params.get("strategy", "reserve"))
    strategies = service.assembly_strategies()
    if strategy not in strategies:
        raise service.BadInput(f"strategy: unknown {strategy!r}; valid: {', '.join(strategies)}")
    world = str(params.get("world", "lattice"))
    if world not in get_args(World):
        raise service.BadInput(f"world: must be one of lattice, mujoco, got {world!r}")
    fail = int(params.get("fail", 0))
    if not 0 <= fail <= MAX_FAIL:
        raise service.BadInput(f"fail: must be 0..{MAX_FAIL} metamodules, got {fail}")
    return {"strategy": strategy, "seed": int(params.get("seed", 0)), "fail": fail, "world": world}


def design_cells(design: Any, type_name: str, field: str = "to") -> list[tuple[int, int, int]]:
    """The cells of a design form, as run_reshape's new shape takes them: a recipe's (of the
    room's type), a template's, a shape's (library designs are inline by now); BadInput
    naming ``field``."""
    if not isinstance(design, dict) or len(design) != 1:
        raise service.BadInput(
            f"{field}: a design is one of {{template: name}}, {{shape: ...}}, {{recipe: ...}}"
        )
    ((kind, value),) = design.items()
    try:
        if kind == "recipe":
            recipe = service.recipe_from_json(value)
            if recipe.type_name != type_name:
                raise service.BadInput(
                    f"the recipe is for {recipe.type_name} metamodules, the room's are {type_name}"
                )
            return [tuple(int(v) for v in c) for c in recipe.cells]  # type: ignore[misc]
        if kind == "template":
            return service.load_template(str(value)).cells
        if kind == "shape":
            return service.shape_from_json(value).cells
    except service.BadInput as exc:
        raise service.BadInput(f"{field}.{kind}: {exc}") from exc
    raise service.BadInput(
        f"{field}: {kind!r} designs are not known here (template, shape, recipe)"
    )


class _Streamer:
    """The job's callbacks for the engine: the stream header once the run's starts are known
    (the engine is handed the world job, starts and all, before the world runs), progress,
    records."""

    def __init__(self, ctx: JobContext, type_name: str, world: str) -> None:
        self.ctx = ctx
        self.type_name = type_name
        self.base = _engine(world)
        self.streaming = False

    def engine(self, job: Any, progress: Any = None, on_transition: Any = None) -> Any:
        """The world's engine, the header streamed first for the run that reports its
        transitions (a reshape's from-scratch baseline runs the engine again, silently)."""
        if on_transition is not None and not self.streaming:
            from planner.worlds.results import state_json

            self.streaming = True
            starts = [state_json(s) for s in job.starts]
            self.ctx.stream({"stream": "lattice", "type": self.type_name, "starts": starts})
        return self.base(job, progress, on_transition)

    def progress(self, *args: Any, **kwargs: Any) -> None:
        fraction, message, data = service.assembly_progress_args(args, kwargs)
        self.ctx.progress(fraction, message, data)

    def record(self, rec: Any) -> None:
        self.ctx.stream({"record": rec.as_json()})


def _engine(world: str) -> Any:
    adaptive = service.optional_module(ADAPTIVE, "adaptive furniture")
    if world == "lattice":
        return adaptive.lattice_engine
    module = service.optional_module(MUJOCO_ENGINE, "the MuJoCo engine for rooms")
    return module.mujoco_engine


def _result(res: Any, type_name: str, options: dict[str, Any]) -> dict[str, Any]:
    """The AdaptiveResult as the job's result: its JSON with the run's starts and trace, the
    room's type and the options it ran with."""
    out = dict(res.to_json(with_trace=True))
    out["type"] = type_name
    out.update(options)
    return out


def _run(fn: Any, *args: Any, **kwargs: Any) -> Any:
    """An adaptive run; the planner's refusals (a room, a reshape plan) as BadInput."""
    adaptive = service.optional_module(ADAPTIVE, "adaptive furniture")
    try:
        return fn(*args, **kwargs)
    except (adaptive.RoomError, adaptive.ReshapeError) as exc:
        raise rooms.refused(exc) from exc


def room_run(params: dict[str, Any], ctx: JobContext) -> dict[str, Any]:
    """params: room (a room document, designs inline), strategy, seed, fail, world.
    Builds every piece of the room at once from its storage area (planner.adaptive.run_room)."""
    options = _common(params)
    room = rooms.parse_room(params.get("room"))
    if not room.pieces:
        raise service.BadInput("room.pieces: the room has no piece to build")
    adaptive = service.optional_module(ADAPTIVE, "adaptive furniture")
    out = _Streamer(ctx, room.type_name, options["world"])
    res = _run(
        adaptive.run_room,
        room,
        strategy=options["strategy"],
        seed=options["seed"],
        fail=options["fail"],
        engine=out.engine,
        progress=out.progress,
        on_transition=out.record,
    )
    result = _result(res, room.type_name, options)
    result["room"] = params["room"]
    return result


def reshaped_room(doc: dict[str, Any], piece: Any, to: Any, at: Any) -> tuple[dict[str, Any], Any]:
    """(the room document after piece ``piece`` was rebuilt as design ``to`` (None: its own) at
    ``at`` ([i, j, yaw]; None: where it stands, with its yaw), the planner Room of it);
    BadInput (RoomRefused) naming the field when the piece, ``to`` or ``at`` is bad or the
    piece would not fit there."""
    names = [p.get("name") for p in doc.get("pieces") or [] if isinstance(p, dict)]
    if piece not in names:
        raise service.BadInput(f"piece: the room has no piece named {piece!r}; it has {names}")
    if to is None and at is None:
        raise service.BadInput("to, at: give the design to turn the piece into, or where it goes")
    yawed = check_at(at)
    after = copy.deepcopy(doc)
    entry = after["pieces"][names.index(piece)]
    if to is not None:
        design_cells(to, str(doc.get("type")))
        entry["design"] = copy.deepcopy(to)
    if yawed is not None:
        entry["at"], entry["yaw"] = [yawed[0], yawed[1]], yawed[2]
    return after, rooms.parse_room(after)


def reshape_run(params: dict[str, Any], ctx: JobContext) -> dict[str, Any]:
    """params: room (designs inline) and piece (its name), to (a design form, or None to move
    the piece as it is), at ([i, j, yaw], or None where it stands), baseline (also measure
    moves_from_scratch, by running it), strategy, seed, fail, world. Rebuilds the built piece
    while the others stay (planner.adaptive.reshape_in_room)."""
    options = _common(params)
    room = rooms.parse_room(params.get("room"))
    name, to, at = params.get("piece"), params.get("to"), params.get("at")
    after, _ = reshaped_room(params["room"], name, to, at)
    piece = next(p for p in room.pieces if p.name == name)
    new_cells = None if to is None else design_cells(to, room.type_name)
    i, j, yaw = check_at(at) or (piece.at[0], piece.at[1], piece.yaw)
    if new_cells is None:  # its own cells, already turned by its yaw: turn them the difference
        yaw = (yaw - piece.yaw) % 360
    adaptive = service.optional_module(ADAPTIVE, "adaptive furniture")
    out = _Streamer(ctx, room.type_name, options["world"])
    res = _run(
        adaptive.reshape_in_room,
        room,
        name,
        new_cells,
        (i, j),
        yaw,
        strategy=options["strategy"],
        seed=options["seed"],
        fail=options["fail"],
        engine=out.engine,
        baseline=bool(params.get("baseline", False)),
        progress=out.progress,
        on_transition=out.record,
    )
    result = _result(res, room.type_name, options)
    result.update(room=params["room"], piece=name, to=to, at=at, room_after=after)
    return result


def check_at(value: Any) -> tuple[int, int, int] | None:
    """``at`` of a reshape: (i, j, yaw) or None; BadInput naming it when malformed."""
    if value is None:
        return None
    if (
        not isinstance(value, list | tuple)
        or len(value) != 3
        or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)
    ):
        raise service.BadInput(f"at: must be [i, j, yaw] integers or null, got {value!r}")
    if value[2] not in (0, 90, 180, 270):
        raise service.BadInput(f"at: yaw must be 0, 90, 180 or 270 degrees, got {value[2]}")
    return (int(value[0]), int(value[1]), int(value[2]))
