"""The strategy interface: every rule in which the paper's force-field controller
(planner/control/paper.py) and ours (planner/control/ours/) differ. The Controller runs one
decision procedure for all of them (planner/control/controller.py) and asks its strategy at
each of these points; what every strategy shares (the approach maps, the exact last steps,
folding, stepping out of a seed taker's fold) is in the modules beside this one."""

from __future__ import annotations

from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, NamedTuple

import numpy as np

from planner.control.force import StrategyName
from planner.control.messages import Cell, Confirmed, Message, Move, Status, Wait

if TYPE_CHECKING:
    from planner.control.candidates import Candidates
    from planner.control.ours.standoff import StandOff


class NoPlan(NamedTuple):
    """What to do when no exact way in was found close to a seed."""

    decision: Move | Wait | None
    """A decision instead, or None to go on deciding."""
    dead: bool
    """Remember this configuration at this pose as a dead end."""


class Strategy(ABC):
    """The rules of one strategy, for one metamodule."""

    name: StrategyName
    alpha: StrategyName
    """Whose alpha (eq. 2) weighs the neighbours in the force."""
    confirms: bool
    """Its moves wait for the reservation round (Controller.confirm) before they start."""
    looks_ahead_evacuating: bool
    """Stepping out of cells, when no step gets all of it out, it looks one step further."""
    backs_off: bool
    """A taker whose fold neighbours block for ControllerParams.fold_blocked_s gives the seed
    up (ours; the paper's takers wait)."""

    # ------------------------------------------------------------ hearing
    @abstractmethod
    def memory_start(self, now: float, last_decide: float) -> float:
        """The oldest status still known at ``now`` (s; ``last_decide``: the previous
        decision)."""

    @abstractmethod
    def greets(self, unheard_s: float, moved_unheard_s: float) -> bool:
        """Whether to answer the status of a neighbour not heard for ``unheard_s`` (s; inf:
        never) with its own; ``moved_unheard_s``: how long it was unheard if its cells changed
        since (s; 0: unchanged, inf: never heard; Hearing.unheard_moved)."""

    @abstractmethod
    def status_key(self) -> float:
        """What its status sends as ``seed_distance`` while not done."""

    @abstractmethod
    def reserved_cells(self, now: float) -> list[Cell]:
        """Cells reserved by others at ``now``, blocked besides the neighbours' bodies."""

    # ------------------------------------------------------------ deciding
    @abstractmethod
    def first_look(self) -> Wait | None:
        """A wait instead of the decision (before the first move), or None."""

    @abstractmethod
    def asked_to_clear(self, target: int | None, now: float) -> set[Cell]:
        """Cells to keep out of besides the seed takers' folds (``target`` None: one with no
        seed left keeps out of every seed's)."""

    @abstractmethod
    def may_take(self, target: int, targets: tuple) -> bool:
        """Whether an arrival on seed ``target``'s connector, with fold ``targets`` from its
        pose, may take the seed."""

    @abstractmethod
    def pause(self, neighbours: list[Status]) -> Wait | None:
        """A pause for the ``neighbours``, or None."""

    @abstractmethod
    def stand_off(self, target: int, neighbours: list[Status], now: float) -> StandOff | None:
        """The stand-off to keep while another metamodule goes into ``target`` first, or None
        when this one may go in."""

    @abstractmethod
    def score_off_map(self, c: Candidates, target: int, now: float) -> np.ndarray:
        """The scores of ``c`` when neither here nor any landing is on the approach map."""

    @abstractmethod
    def no_local_plan(
        self,
        target: int,
        steps: dict,
        poses: dict,
        chain_here: tuple,
        now: float,
        out: list[Message],
    ) -> NoPlan:
        """Close to the seed, no exact way in from here: what then."""

    @abstractmethod
    def when_stuck(
        self, target: int, steps: dict, here_d: int, poses: dict, now: float, out: list[Message]
    ) -> Wait | None:
        """On the approach map with no step and no turn closer: a wait, or None."""

    @abstractmethod
    def unjams(self, now: float) -> bool:
        """Whether to take a random feasible step instead of the best one."""

    # ------------------------------------------------------------ after deciding
    @abstractmethod
    def announce(self, decision: Move | Wait, now: float) -> list[Message]:
        """What to broadcast about ``decision`` besides the status."""

    @abstractmethod
    def confirm(self, move: Move, now: float) -> Confirmed:
        """After the reservation round: whether ``move`` goes ahead."""

    @abstractmethod
    def moved(self, move: Move, now: float) -> list[Message]:
        """What to broadcast when ``move`` finished, besides the seed and the status."""

    @abstractmethod
    def bumped(self, now: float) -> list[Message]:
        """What to broadcast when the world stopped a move, besides the status."""
