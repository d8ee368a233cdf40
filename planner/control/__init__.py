"""One metamodule's distributed controller, in parts (docs/assembly.md).

``Controller`` runs one decision procedure; a ``Strategy`` holds the rules in which the paper's
force-field controller (``PaperStrategy``: greedy, slope, step, slope-as-printed) and ours
(``ReserveStrategy``, planner/control/ours/) differ. ``ControllerParams`` holds its numbers.
"""

from planner.control.cells import cell_distance, cell_tuples, pose_config, pose_of
from planner.control.controller import Controller, make_strategy
from planner.control.folding import Folding, fold_cloud
from planner.control.force import (
    OUR_STRATEGY,
    PAPER_STRATEGIES,
    PAUSE_CELLS,
    RANGE_CELLS,
    STRATEGIES,
    StrategyName,
    alpha,
    force_vector,
)
from planner.control.hearing import Hearing
from planner.control.knowledge import Knowledge, SeedMaps
from planner.control.local_plan import LocalPlanner, WayIn
from planner.control.messages import (
    Cell,
    Confirmed,
    Decided,
    MakeWay,
    Message,
    Move,
    MoveKind,
    Release,
    Reserve,
    SeedFilled,
    SeedTaken,
    Status,
    Wait,
)
from planner.control.ours.reserve import ReserveStrategy
from planner.control.paper import PaperStrategy
from planner.control.params import DEFAULT_PARAMS, ControllerParams, with_overrides
from planner.control.strategy import NoPlan, Strategy

__all__ = [
    "with_overrides",
    "DEFAULT_PARAMS",
    "OUR_STRATEGY",
    "PAPER_STRATEGIES",
    "PAUSE_CELLS",
    "RANGE_CELLS",
    "STRATEGIES",
    "Cell",
    "Confirmed",
    "Controller",
    "ControllerParams",
    "Decided",
    "Folding",
    "Hearing",
    "Knowledge",
    "LocalPlanner",
    "MakeWay",
    "Message",
    "Move",
    "MoveKind",
    "NoPlan",
    "PaperStrategy",
    "Release",
    "Reserve",
    "ReserveStrategy",
    "SeedFilled",
    "SeedMaps",
    "SeedTaken",
    "Status",
    "Strategy",
    "StrategyName",
    "Wait",
    "WayIn",
    "alpha",
    "cell_distance",
    "cell_tuples",
    "fold_cloud",
    "force_vector",
    "make_strategy",
    "pose_config",
    "pose_of",
]
