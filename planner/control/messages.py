"""Broadcast messages between metamodules (paper §IV-c) and the decisions a controller returns.

Status messages are heard within force.RANGE_CELLS; seed messages by every metamodule. Our
extension: a status message carries the sender's four cells (its shape, which a metamodule can
sense from its joint angles), not only its foot, so that cloud checks can use it.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, NamedTuple

import numpy as np

from planner.navigation.moves import MetamoduleState

Cell = tuple[int, int, int]
MoveKind = Literal["step", "turn", "fold"]
"""A step (the free end latches, roles swap), a turn (foot kept, before a fold) or the fold."""


@dataclass(frozen=True)
class Status:
    """Sent before each transition (and each retry): who and where."""

    sender: int
    time: float
    foot: Cell
    cells: tuple[Cell, ...]
    seed_distance: float
    """Distance (cells) from the sender's fixed end to the active seed; inf when done. Our
    strategy sends its priority key here instead (ours.priority.Priority.key: steps on the
    seed's approach map, or ControllerParams.off_map + cells, plus yield_cost per hand-over)."""
    done: bool = False
    target: int | None = None
    """A room or a reshape: the seed (order) it goes for, whose key ``seed_distance`` is
    (keys of different seeds do not compare); None in a plain assembly (one active seed)."""


@dataclass(frozen=True)
class SeedTaken:
    """The sender stands on the seed's connector and folds in; it needs ``clear`` kept free
    (the clouds of its fold, planned against the structure alone)."""

    sender: int
    time: float
    seed: int
    clear: frozenset = frozenset()


@dataclass(frozen=True)
class SeedFilled:
    sender: int
    time: float
    seed: int
    cells: tuple[Cell, ...]


@dataclass(frozen=True)
class Reserve:
    """Our strategy: the cells of the cloud the sender is about to sweep, until ``until``."""

    sender: int
    time: float
    cells: frozenset[Cell]
    until: float


@dataclass(frozen=True)
class Release:
    sender: int
    time: float


@dataclass(frozen=True)
class MakeWay:
    """Our strategy: the metamodule with priority, a few steps from the active seed, has a way
    in that only its neighbours block: the cells that way sweeps, to be left free until
    ``until`` by every metamodule whose priority key is worse than ``key``."""

    sender: int
    time: float
    seed: int
    cells: frozenset[Cell]
    until: float
    key: float


@dataclass(frozen=True)
class Leaving:
    """Adaptive furniture: the sender, folded into the structure, starts to leave it: its
    ``cells`` are no longer the structure's (heard by everyone, as seed news is)."""

    sender: int
    time: float
    cells: tuple[Cell, ...]


@dataclass(frozen=True)
class Left:
    """Adaptive furniture: the sender has left the structure and stands on the floor clear of
    it (heard by everyone)."""

    sender: int
    time: float


@dataclass(frozen=True)
class Parked:
    """Adaptive furniture: the sender, with no seed left for it, stands in its storage slot
    in ``cells`` for good (heard by everyone: an obstacle from now on)."""

    sender: int
    time: float
    cells: tuple[Cell, ...]


@dataclass(frozen=True)
class Freed:
    """The fault watch: ``seed``'s taker, or the one the plan gave it to, has fallen silent
    near the sender and is presumed dead: the seed is anyone's (heard by everyone)."""

    sender: int
    time: float
    seed: int


Message = (
    Status | SeedTaken | SeedFilled | Reserve | Release | MakeWay | Leaving | Left | Parked | Freed
)


@dataclass(frozen=True)
class Move:
    """Decision: make a transition to configuration ``target`` (end fixed)."""

    target: int
    kind: MoveKind
    """"step" (the free end latches, roles swap), "turn" (foot kept, before a fold) or "fold"."""
    cloud: np.ndarray = field(repr=False)
    """(n, 3) world cells the transition sweeps."""
    duration_s: float
    after: MetamoduleState
    """Where the metamodule stands afterwards (roles swapped unless it is a fold)."""
    force: np.ndarray = field(repr=False)
    confirm: bool = False
    """Our strategy: wait for the reservation round before moving."""

    @property
    def fold(self) -> bool:
        return self.kind == "fold"


@dataclass(frozen=True)
class Wait:
    """Decision: do nothing for ``seconds`` (or until a new message arrives)."""

    seconds: float
    reason: str
    wake: bool = False
    """Wake early when a seed is taken or filled (a stand-off has nothing to do until then
    but follow the crowd, so it looks less often)."""


class Decided(NamedTuple):
    """What Controller.decide returns: the decision, and what to broadcast before acting."""

    decision: Move | Wait
    messages: list[Message]


class Confirmed(NamedTuple):
    """What Controller.confirm returns: whether to go ahead, and what to broadcast."""

    go: bool
    messages: list[Message]
