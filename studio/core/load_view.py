"""What the studio shows of a load test (docs/loadtest.md): each metamodule's worst load ratio as
a colour, the legend, the deflected shape exaggerated, and the verdict in words. No GUI here."""

from __future__ import annotations

import re
from collections.abc import Sequence

import numpy as np

from planner.geometry.lattice import PITCH_M
from sim.assembly.loadtest import LoadResult

Cell = tuple[int, int, int]

STOPS: tuple[tuple[float, tuple[int, int, int]], ...] = (
    (0.0, (40, 160, 70)),
    (0.5, (120, 190, 60)),
    (0.8, (240, 200, 40)),
    (1.0, (245, 130, 30)),
)
"""Ratio -> colour, interpolated: green (little load) to orange at the rating."""
OVER = (215, 30, 30)
"""Above 1 (overloaded): red."""

DEFLECTION_SHOWN_CELLS = 1.0
"""The largest displacement is drawn this long (cells): 1 mm is invisible at a chair's size."""
MAX_EXAGGERATION = 200.0

_MM = re.compile(r"mm(\d+)\.")


def ratio_colour(ratio: float) -> tuple[int, int, int]:
    """The colour of a worst load ratio (red above 1)."""
    if ratio > 1.0:
        return OVER
    for (r0, c0), (r1, c1) in zip(STOPS, STOPS[1:], strict=False):
        if ratio <= r1:
            t = (max(ratio, r0) - r0) / (r1 - r0)
            return tuple(int(round(a + t * (b - a))) for a, b in zip(c0, c1, strict=True))  # type: ignore[return-value]
    return STOPS[-1][1]


def metamodule_ratios(n_metamodules: int, res: LoadResult) -> list[float]:
    """Each metamodule's worst ratio over its joints and the connectors at its ends (a connector
    between two metamodules counts for both)."""
    out = [0.0] * n_metamodules
    for part in res.joints + res.connectors:
        for m in {int(k) for k in _MM.findall(part.name)}:
            if m < n_metamodules:
                out[m] = max(out[m], part.ratio)
    return out


def cell_colours(seeds: Sequence[Sequence[Cell]], res: LoadResult) -> tuple[list[Cell], np.ndarray]:
    """The cells of ``seeds`` (each metamodule's four, in recipe order) and an (n, 3) colour
    each, by its metamodule's worst ratio."""
    ratios = metamodule_ratios(len(seeds), res)
    cells, colours = [], []
    for m, seed in enumerate(seeds):
        for c in seed:
            cells.append((int(c[0]), int(c[1]), int(c[2])))
            colours.append(ratio_colour(ratios[m]))
    return cells, np.array(colours, dtype=np.uint8).reshape(-1, 3)


def deflected_cells(res: LoadResult) -> tuple[list[Cell], np.ndarray, float]:
    """The cells, their deflected centres (cell units, exaggerated) and the exaggeration."""
    if not res.displacement:
        return [], np.zeros((0, 3)), 1.0
    cells = [c for c, _ in res.displacement]
    d = np.array([v for _, v in res.displacement], dtype=np.float64) / PITCH_M
    top = float(np.linalg.norm(d, axis=1).max())
    k = MAX_EXAGGERATION if top <= 0 else min(MAX_EXAGGERATION, DEFLECTION_SHOWN_CELLS / top)
    return cells, np.array(cells, dtype=np.float64) + 0.5 + k * d, k


def legend_markdown() -> str:
    """The colour legend of the load view."""
    swatch = " ".join(f"<span style='color:rgb{c}'>&#9632;</span> {r:g}" for r, c in STOPS)
    return f"Worst load ratio per metamodule: {swatch} <span style='color:rgb{OVER}'>&#9632;</span> above 1 (overloaded)"


def verdict_markdown(res: LoadResult, n_metamodules: int, exaggeration: float) -> str:
    """The verdict and figures in words, the worst overloaded parts first."""
    head = {"holds": "**Holds**", "overloaded": "**Overloaded**", "tips": "**Tips over**"}
    lines = [
        f"{head[res.verdict]} under the {res.load} load: torque x{res.max_torque_ratio:.2f}, "
        f"connector x{res.max_connector_ratio:.2f} of their ratings, "
        f"deflection {res.max_deflection_mm:.1f} mm (drawn x{exaggeration:.0f})"
        f"{', tips' if res.tipped else ''}; {n_metamodules} metamodules, {res.wall_s:.1f} s."
    ]
    for p in res.overloaded[:5]:
        cells = " ".join(str(list(c)) for c in p.cells)
        lines.append(f"- {p.name}: {p.what} x{p.ratio:.2f} at {cells}")
    if len(res.overloaded) > 5:
        lines.append(f"- and {len(res.overloaded) - 5} more")
    return "\n".join(lines)


__all__ = [
    "cell_colours",
    "deflected_cells",
    "legend_markdown",
    "metamodule_ratios",
    "ratio_colour",
    "verdict_markdown",
]
