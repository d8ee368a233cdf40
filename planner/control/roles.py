"""What a plan asks of one metamodule beyond the recipe: adaptive furniture (docs/adaptive.md).

A plain assembly gives every metamodule the default Role: it starts on the floor and takes the
active seed. A room gives it a home piece; a reshape starts some metamodules already folded
into the furniture (``built``), takes others off it along a way planned to the floor
(``leave``, in turns) and sends the extra ones to a storage slot (``park``). Like the recipe,
the plan is known to every controller before the run (``Plan``); what happens during the run
each one learns only from what it hears.
"""

from __future__ import annotations

from dataclasses import dataclass

from planner.control.messages import Cell
from planner.navigation.moves import MetamoduleState


@dataclass(frozen=True)
class Role:
    """One metamodule's part in a plan."""

    built: int | None = None
    """The seed (order) it already fills at the start: it is furniture, and never moves."""
    home: int | None = None
    """A room: the piece (recipe group) whose seeds it takes first."""
    queue: int = 0
    """A room: its place in its home piece's queue (0: nearest the piece); it leaves storage
    once ``queue - ControllerParams.queue_ahead`` of the piece's seeds are taken."""
    claim: int | None = None
    """A reshape: the new seed (order) the plan gives it; nobody else takes it while it lives."""
    leave: tuple[MetamoduleState, ...] = ()
    """A reshape: its way off the structure, state after state from its start (folded in the
    old piece) to a floor pose clear of the structure."""
    turn: int = -1
    """Its place in the leaving order: it starts leaving once it has heard that many leave."""
    park: Cell | None = None
    """A storage slot (its fixed-end cell) to walk to when no seed is left for it."""
    wait: Cell | None = None
    """A reshape: where it waits (its fixed-end cell), once off the structure, until a seed
    is ready for it."""


@dataclass(frozen=True)
class Plan:
    """What every controller knows of the plan: each metamodule's role and how many leave."""

    roles: tuple[Role, ...]
    """By metamodule."""
    leavers: int = 0
    """Metamodules that leave the structure first: the new seeds activate once all have left."""
    clear_of: tuple[tuple[tuple[int, int], tuple[int, int]], ...] = ()
    """Floor boxes ((i0, j0), (i1, j1)) a way off must end outside (the old and new piece)."""

    @property
    def built(self) -> dict[int, int]:
        """Seed order -> the metamodule that fills it at the start."""
        return {r.built: i for i, r in enumerate(self.roles) if r.built is not None}

    @property
    def claims(self) -> dict[int, int]:
        """Seed order -> the metamodule the plan gives it to."""
        return {r.claim: i for i, r in enumerate(self.roles) if r.claim is not None}


def plain_plan(n: int) -> Plan:
    """The plan of a plain assembly of ``n`` metamodules: no roles."""
    return Plan(roles=(Role(),) * n)


__all__ = ["Cell", "Plan", "Role", "plain_plan"]
