"""The repertoire of a metamodule type: which shapes and foot-relative placements it reaches."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from planner.geometry.configurations import N_CONFIGS, config_table
from planner.geometry.kinematics import FOOT
from planner.geometry.shapes import SHAPES


@dataclass(frozen=True)
class Repertoire:
    """Counts for one type. A placement is a distinct foot-to-head cell path in the foot's frame."""

    type_name: str
    configurations: int
    shapes: dict[str, int]
    placements: int
    placements_per_shape: dict[str, int]

    def as_json(self) -> dict[str, Any]:
        return {
            "type": self.type_name,
            "configurations": self.configurations,
            "shapes": dict(self.shapes),
            "placements": self.placements,
            "placements_per_shape": dict(self.placements_per_shape),
        }


def repertoire(type_name: str) -> Repertoire:
    """Shapes and placements of ``type_name`` over its 1296 lattice configurations."""
    table = config_table(type_name)
    paths = table.cells[FOOT].reshape(N_CONFIGS, 12)
    unique, first = np.unique(paths, axis=0, return_index=True)
    per_shape = {s: 0 for s in SHAPES}
    for idx in first:
        per_shape[SHAPES[table.shape[idx]]] += 1
    return Repertoire(
        type_name=type_name,
        configurations=N_CONFIGS,
        shapes=table.shape_counts(),
        placements=len(unique),
        placements_per_shape=per_shape,
    )
