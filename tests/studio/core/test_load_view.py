"""The studio's load view: colours by worst ratio (red above 1), each metamodule's worst ratio
from its joints and its connectors, and the exaggerated deflected shape."""

from __future__ import annotations

import numpy as np

from planner.geometry.lattice import PITCH_M
from sim.assembly.loadtest import LoadResult, PartLoad
from studio.core.load_view import (
    OVER,
    STOPS,
    cell_colours,
    deflected_cells,
    legend_markdown,
    metamodule_ratios,
    ratio_colour,
    verdict_markdown,
)

A = ((0, 0, 0), (0, 0, 1), (0, 0, 2), (0, 0, 3))
B = ((1, 0, 3), (2, 0, 3), (3, 0, 3), (4, 0, 3))


def _result() -> LoadResult:
    joints = (
        PartLoad("joint", "mm0.M1.j1", (A[0],), 3.5, 7.0, 0.5),
        PartLoad("joint", "mm1.M2.j2", (B[2],), 6.0, 5.0, 1.2),
    )
    con = (
        PartLoad("connector", "mm1.foot-mm0.M2.B_outer", (B[0], A[3]), 9.0, 10.0, 0.9, "moment"),
    )
    disp = tuple((c, (0.0, 0.0, -0.001 * k)) for k, c in enumerate(A + B))
    return LoadResult(
        "person", "overloaded", 1.2, 0.9, 7.0, False, (joints[1],), joints, con, 1.0, 0, disp
    )


def test_ratio_colours_run_green_to_orange_and_red_above_one():
    assert ratio_colour(0.0) == STOPS[0][1]
    assert ratio_colour(1.0) == STOPS[-1][1]
    assert ratio_colour(1.0001) == OVER and ratio_colour(5.0) == OVER
    mid = ratio_colour(0.9)
    assert all(
        min(a, b) <= m <= max(a, b) for m, a, b in zip(mid, STOPS[2][1], STOPS[3][1], strict=True)
    )


def test_a_metamodule_takes_its_worst_joint_or_connector():
    res = _result()
    assert metamodule_ratios(2, res) == [0.9, 1.2]  # the shared connector counts for mm0 too
    cells, colours = cell_colours([A, B], res)
    assert cells == list(A + B)
    assert (colours[4:] == OVER).all() and (colours[:4] == ratio_colour(0.9)).all()


def test_the_deflected_shape_is_exaggerated_to_one_cell():
    cells, centres, k = deflected_cells(_result())
    assert cells == list(A + B)
    moved = centres - (np.array(cells) + 0.5)
    assert np.isclose(np.abs(moved).max(), 1.0)
    assert np.isclose(k, PITCH_M / 0.007)
    text = verdict_markdown(_result(), 2, k)
    assert text.startswith("**Overloaded**") and "mm1.M2.j2: torque x1.20" in text
    assert "above 1 (overloaded)" in legend_markdown()
