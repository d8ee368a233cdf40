"""The paper's experiments on the lattice: Table I (docs/assembly.md)."""

from __future__ import annotations

from planner.experiments.table1 import (
    CONDITIONS,
    LONGEST_FIRST,
    MODE_STRATEGIES,
    MODES,
    PAPER,
    STRATEGY_COLUMNS,
    Mode,
    Table1Run,
    goal_recipe,
    prepare_type,
    run_one,
    run_table1,
    table_jobs,
)

__all__ = [
    "CONDITIONS",
    "LONGEST_FIRST",
    "MODES",
    "MODE_STRATEGIES",
    "PAPER",
    "STRATEGY_COLUMNS",
    "Mode",
    "Table1Run",
    "goal_recipe",
    "prepare_type",
    "run_one",
    "run_table1",
    "table_jobs",
]
