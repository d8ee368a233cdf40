"""The paper's experiments on the lattice: Table I (docs/assembly.md)."""

from __future__ import annotations

from planner.experiments.table1 import (
    CONDITIONS,
    LONGEST_FIRST,
    PAPER,
    STRATEGY_COLUMNS,
    Table1Run,
    goal_recipe,
    prepare_type,
    run_one,
    run_table1,
    table1_markdown,
)

__all__ = [
    "CONDITIONS",
    "LONGEST_FIRST",
    "PAPER",
    "STRATEGY_COLUMNS",
    "Table1Run",
    "goal_recipe",
    "prepare_type",
    "run_one",
    "run_table1",
    "table1_markdown",
]
