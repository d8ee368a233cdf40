"""Ours: the ``reserve`` strategy and its parts (docs/assembly.md, "Our strategy: reserve")."""

from planner.control.ours.makeway import MakeWayRequests
from planner.control.ours.open_floor import OpenFloor
from planner.control.ours.priority import Priority
from planner.control.ours.reservations import Reservations
from planner.control.ours.reserve import ReserveStrategy
from planner.control.ours.standoff import StandOff

__all__ = [
    "MakeWayRequests",
    "OpenFloor",
    "Priority",
    "ReserveStrategy",
    "Reservations",
    "StandOff",
]
