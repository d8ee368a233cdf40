"""The room and reshape jobs: planner.adaptive's run_room and run_reshape as studio jobs.

Parameters are JSON (a room document whose designs are all inline, studio.core.rooms
.inline_designs); the result is the AdaptiveResult's JSON with the run's start states and
trace, so the Room tab replays it as the Assemble tab replays an assembly. While the run is
computed the job streams what an assembly job streams in the lattice world (studio.core
.job_kinds): a header ``{"stream": "lattice", "type", "starts"}``, then ``{"record": ...}`` per
TransitionRecord, whichever world runs it (the MuJoCo world reports the same records).
studio.core.job_kinds runs these functions (in a forked child for the lattice world).
"""

from __future__ import annotations

from typing import Any, Literal, get_args

from studio.core import rooms, service
from studio.core.jobs import JobContext

ADAPTIVE = "planner.adaptive"
"""Where run_room and run_reshape live."""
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


def design_target(design: Any, type_name: str) -> Any:
    """What run_reshape takes as ``to`` for a design form: the Recipe of a recipe design, the
    cells of a template or shape design (library designs are inline by now)."""
    if not isinstance(design, dict) or len(design) != 1:
        raise service.BadInput(
            "to: a design is one of {template: name}, {shape: ...}, {recipe: ...}"
        )
    ((kind, value),) = design.items()
    if kind == "recipe":
        recipe = service.recipe_from_json(value)
        if recipe.type_name != type_name:
            raise service.BadInput(
                f"to: the recipe is for {recipe.type_name} metamodules, the room's are {type_name}"
            )
        return recipe
    if kind == "template":
        return service.load_template(str(value)).cells
    if kind == "shape":
        return service.shape_from_json(value).cells
    raise service.BadInput(f"to: {kind!r} designs are not known here (template, shape, recipe)")


class _Streamer:
    """The job's progress and stream callbacks for the engine."""

    def __init__(self, ctx: JobContext, type_name: str) -> None:
        self.ctx = ctx
        self.type_name = type_name
        self.header_sent = False

    def header(self, starts: list[dict[str, Any]]) -> None:
        self.ctx.stream({"stream": "lattice", "type": self.type_name, "starts": starts})
        self.header_sent = True

    def progress(self, *args: Any, **kwargs: Any) -> None:
        fraction, message, data = service.assembly_progress_args(args, kwargs)
        self.ctx.progress(fraction, message, data)

    def record(self, rec: Any) -> None:
        self.ctx.stream({"record": rec.as_json()})


def _result(res: Any, type_name: str, options: dict[str, Any]) -> dict[str, Any]:
    """The AdaptiveResult as the job's result: its JSON, the total run's starts and trace, the
    room's type and the options it ran with."""
    out = dict(res.to_json())
    total = res.result
    if "trace" not in out or "starts" not in out:
        out.update(total.trace_fields())
    for key, value in total.result_fields().items():
        out.setdefault(key, value)
    out["type"] = type_name
    out.update(options)
    return out


def room_run(params: dict[str, Any], ctx: JobContext) -> dict[str, Any]:
    """params: room (a room document, designs inline), strategy, seed, fail, world.
    Builds every piece of the room from the storage area (planner.adaptive.run_room)."""
    options = _common(params)
    room = rooms.parse_room(params.get("room"))
    if not room.pieces:
        raise service.BadInput("room.pieces: the room has no piece to build")
    adaptive = service.optional_module(ADAPTIVE, "adaptive furniture")
    out = _Streamer(ctx, room.type_name)
    out.header(_room_starts(room))
    res = adaptive.run_room(room, progress=out.progress, on_transition=out.record, **options)
    result = _result(res, room.type_name, options)
    result["room"] = params["room"]
    return result


def reshape_run(params: dict[str, Any], ctx: JobContext) -> dict[str, Any]:
    """params: room (designs inline) and piece (its name), to (a design form, or None to move
    the piece as it is), at ([i, j, yaw], or None for in place), strategy, seed, fail, world.
    Rebuilds the built piece as ``to`` at ``at`` while the others stay
    (planner.adaptive.run_reshape)."""
    options = _common(params)
    room = rooms.parse_room(params.get("room"))
    name = params.get("piece")
    names = [p.name for p in room.pieces]
    if name not in names:
        raise service.BadInput(f"piece: the room has no piece named {name!r}; it has {names}")
    index = names.index(name)
    piece = room.pieces[index]
    at = check_at(params.get("at"))
    design = params.get("to") or piece.design
    target = design_target(design, room.type_name)
    adaptive = service.optional_module(ADAPTIVE, "adaptive furniture")
    from_recipe = service.optional_module(rooms.ROOM_MODULE, "rooms").piece_recipes(room)[index]
    out = _Streamer(ctx, room.type_name)
    out.header(_room_starts(room))
    res = adaptive.run_reshape(
        from_recipe,
        target,
        at=at,
        room=room,
        piece=name,
        progress=out.progress,
        on_transition=out.record,
        **options,
    )
    result = _result(res, room.type_name, options)
    result.update(room=params["room"], piece=name, to=params.get("to"), at=params.get("at"))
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


def _room_starts(room: Any) -> list[dict[str, Any]]:
    raise NotImplementedError("waiting for planner.adaptive")
