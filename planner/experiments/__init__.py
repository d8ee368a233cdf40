"""The paper's experiments on the lattice: Table I (docs/assembly.md)."""

from __future__ import annotations

from planner.experiments.table1 import (
    CONDITIONS,
    PAPER,
    STRATEGY_COLUMNS,
    Table1Run,
    goal_recipe,
    run_table1,
    table1_markdown,
)

__all__ = [
    "CONDITIONS",
    "PAPER",
    "STRATEGY_COLUMNS",
    "Table1Run",
    "goal_recipe",
    "run_table1",
    "table1_markdown",
]
