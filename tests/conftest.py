"""Shared test set-up: a per-session cloud cache so tests never depend on the user's cache."""

from __future__ import annotations

import os
import pathlib

import pytest

_CACHE = pathlib.Path(__file__).resolve().parent.parent / ".cache" / "test-clouds"
os.environ.setdefault("ROOMBOTS_CACHE", str(_CACHE))


@pytest.fixture(scope="session")
def floor_grid():
    """A 40 x 40 connector floor around the origin, 12 cells high, nothing on it."""
    from planner.navigation.occupancy import OccupancyGrid

    grid = OccupancyGrid((-20, -20, 0), (40, 40, 12))
    grid.set_floor(-20, -20, 20, 20)
    return grid


@pytest.fixture(scope="session")
def cloud_tables():
    """The collision-cloud tables of every type, built once on two processes the first time a
    test asks (a fresh clone has no cache; building them takes ~20 s on two cores). Requested
    (``pytestmark = pytest.mark.usefixtures("cloud_tables")``) by the modules whose tests
    build recipes, moves, clouds, approach maps or assemblies, so that none of them times a
    table build; a module that does not ask builds a table it needs on first use, one process.
    A table shipped in web_assets/tables/ that checks is taken instead of built."""
    from planner.geometry import shipped
    from planner.geometry.clouds import build_tables, cloud_table, table_path
    from planner.geometry.metamodule import TYPE_NAMES

    for t in TYPE_NAMES:
        if shipped.cloud_parts(table_path(t).name) is not None:
            cloud_table(t)
    build_tables(workers=2)
