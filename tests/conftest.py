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


@pytest.fixture(scope="session", autouse=True)
def cloud_tables():
    """Build the collision-cloud tables once, before any test times a solve or an assembly
    (a fresh clone has no cache; building them takes ~20 s on two cores)."""
    from planner.geometry.clouds import build_tables

    build_tables(workers=2)
