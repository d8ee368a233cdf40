"""The controller's numbers, one frozen record passed to each Controller (docs/assembly.md).

The defaults are the values every Table I run and golden trace was made with. Fields marked
"ours" are read only by our strategy (planner/control/ours/); the others by every strategy.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Iterable
from dataclasses import dataclass


@dataclass(frozen=True)
class ControllerParams:
    """Timings, limits and scores of one metamodule's controller."""

    retry_s: float = 1.0
    """How long to wait before trying again when blocked (s)."""
    memory_s: float = 5.0
    """Ours: how long a neighbour's last status is kept (s); retries come every ~1 s."""
    greet_gap_s: float = 2.0
    """Ours: a neighbour whose status comes with new cells after this long unheard (s) was out
    of range while it moved, and is answered with our status at once (it may not know us)."""
    max_turns: int = 2
    """Turns (foot kept) in a row while looking for a way closer to a seed (count)."""
    unjam_s: float = 40.0
    """Ours: after this long without a step, take a random feasible step (s)."""
    waypoint_cells: float = 7.0
    """Ours, on open floor: steps are counted to a waypoint this far on towards the seed
    (cells)."""
    listen_s: float = 1.5
    """Ours: the first decision waits this long for the neighbours' first status messages
    (s)."""
    revisit_cost: float = 6.0
    """On the approach map, and up on a structure off it, score lost per earlier step onto
    the same pose (score points; one map level is 20)."""
    local_steps: int = 3
    """Within this many steps of an arrival (by the approach map) the controller plans exactly
    (steps)."""
    local_nodes: int = 150
    """Move generations one exact plan may use (count)."""
    local_turns: int = 12
    """Turns (foot kept) tried before the exact plan, besides those the map holds (count)."""
    dead_pose_configs: int = 3
    """A pose from which the exact plan found no way in, in this many configurations, is a dead
    end in every configuration (count): the map counts poses, and a metamodule flipping
    between two poses tried one configuration after another there."""
    chain_bonus: float = 30.0
    """Score of landing in a configuration the approach map holds at that pose (score points;
    one step closer is 20): the map's chain of configurations down to the seed is free step by
    step."""
    off_map: float = 50.0
    """Ours, the priority key of a metamodule off the active seed's approach map: this plus its
    distance in cells (key units = map steps; on the map the key is the map's steps to an
    arrival, at most ~15)."""
    handover_s: float = 45.0
    """Ours: the metamodule with priority that has not lowered its key for this long hands the
    priority over (its key goes up by yield_cost, broadcast with its status) (s). Also how long
    a MakeWay for the same cells is waited for."""
    yield_cost: float = 100.0
    """Ours: added to the priority key per hand-over, until the active seed is taken (key
    units)."""
    standoff_cells: float = 4.0
    """Ours: metamodules without priority keep their fixed end at least this far from the seed
    (cells)."""
    detour_s: float = 20.0
    """Ours: a waypoint round the structure is followed at most this long before a new one
    (s)."""
    standoff_memo: bool = True
    """Ours: skip a stand-off decision whose inputs equal the last one's (tests compare with it
    off)."""
    standoff_wait_s: float = 3.0
    """Time between looks of a metamodule that waits for a seed to activate or stands off (s;
    it is woken when a seed is taken or filled: three quarters of the decisions of 64
    metamodules were stand-offs, looking again every retry_s)."""
    makeway_s: float = 10.0
    """Ours: how long a MakeWay request is honoured unless renewed (s); the sender renews it
    every makeway_s / 2 while it waits for the way in."""
    hold_factor: float = 2.0
    """Ours: a reservation lapses hold_factor x the move's hardware duration plus hold_slack_s
    after it is made, even if its Release never arrives (the sender may have moved out of range
    before releasing) (ratio)."""
    hold_slack_s: float = 2.0
    """Ours: see hold_factor (s)."""
    fold_blocked_s: float | None = 60.0
    """Ours: a taker whose fold neighbours have blocked this long gives the seed up and walks on
    (s; None: it waits for ever, as the paper's do). Making way takes a few seconds; longer,
    the one in the way may have no way out but through the taker (docs/assembly.md, "A taker
    backs off")."""
    fault_watch: bool = False
    """Listen for silence: a neighbour not heard for silence_s is presumed dead (an obstacle
    for good), a seed taken and not refreshed for seed_timeout_s is free again. On in runs with
    faults (--fail); off otherwise, so that the plain runs are the paper's (docs/adaptive.md)."""
    silence_s: float = 20.0
    """A neighbour within range not heard for this long is presumed dead (s)."""
    seed_timeout_s: float = 45.0
    """A taken seed whose taker has not said so again for this long is free again (s)."""
    queue_ahead: int = 8
    """A room: a metamodule leaves storage for its home piece once all but this many of the
    piece's metamodules before it in the plan's queue have taken a seed there (count; a crowd
    of twenty round the shelf's floor seeds dead-locked)."""


DEFAULT_PARAMS = ControllerParams()
"""Today's values: what a Controller gets unless it is given others."""


def with_overrides(params: ControllerParams, overrides: Iterable[str]) -> ControllerParams:
    """``params`` with each ``NAME=VALUE`` of ``overrides`` set (the command line's ``--param``).

    Raises ValueError naming the field when a name is unknown or a value is not a finite number
    of the field's kind (an integer for counts, ``true``/``false`` for switches, not negative)."""
    fields = {f.name: f for f in dataclasses.fields(ControllerParams)}
    changes: dict[str, float | int | bool] = {}
    for item in overrides:
        name, sep, text = item.partition("=")
        name, text = name.strip(), text.strip()
        if not sep or not name:
            raise ValueError(f"controller parameter {item!r}: write NAME=VALUE")
        if name not in fields:
            raise ValueError(
                f"unknown controller parameter {name!r}; valid: {', '.join(sorted(fields))}"
            )
        changes[name] = _parse(name, text, type(getattr(DEFAULT_PARAMS, name)))
    return dataclasses.replace(params, **changes)


def _parse(name: str, text: str, kind: type) -> float | int | bool:
    if kind is bool:
        if text.lower() not in ("true", "false"):
            raise ValueError(f"controller parameter {name}: true or false, got {text!r}")
        return text.lower() == "true"
    try:
        value = int(text) if kind is int else float(text)
    except ValueError:
        what = "an integer" if kind is int else "a number"
        raise ValueError(f"controller parameter {name}: {what}, got {text!r}") from None
    if not math.isfinite(value) or value < 0:
        raise ValueError(f"controller parameter {name}: a finite value >= 0, got {text!r}")
    return value
