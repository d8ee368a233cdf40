"""The assembly in the scene: every part as one batched mesh, the lattice floor under the run,
the outline of the cells it builds, each metamodule's foot trace; the design (and its floor)
hidden while it shows."""

from __future__ import annotations

from typing import Any

import numpy as np
import viser

from studio.ui.metamodules import PartsView, kind_colour
from studio.ui.scene import DesignScene, seed_colour
from studio.ui.view_geometry import (
    FloorRect,
    assembly_floor,
    framing,
    lattice_lines,
    merged_path,
    outline,
    ribbon,
)

PARTS_PER_METAMODULE = 8
"""Parts drawn per metamodule (studio.playback.poses.metamodule_kinds)."""
TRACE_WIDTH = 0.3
"""Width (cells) of a foot trace's ribbon on the floor."""
GOAL_COLOUR = (70, 90, 130)
"""The outline of the cells being built."""
TRACE_LIFT = np.array([0.0, 0.0, 0.02])
"""How far above the floor a trace lies (cells): over the floor lines."""


class AssemblyView:
    """Owns the assembly's scene nodes; ``open`` replaces what an earlier run drew."""

    def __init__(self, server: viser.ViserServer, scene: DesignScene) -> None:
        self.server = server
        self.scene = scene
        self.parts: PartsView | None = None
        """The parts of every metamodule (None while no run is shown)."""
        self.trace_nodes: list[Any] = []
        """One ribbon mesh per metamodule that moved."""
        self._floor: list[Any] = []

    @property
    def light(self) -> bool:
        """The scene is drawn for software-rendered browsers (no shadows, toon shading)."""
        return not self.scene.shadows

    def open(
        self,
        kinds: tuple[str, ...],
        starts: list[dict],
        goal: np.ndarray | None,
        first: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> None:
        """Parts of ``kinds`` in pose ``first`` (positions, wxyz), the floor under the
        ``starts`` (their "cell") and the ``goal`` cells, the cameras framing that floor; the
        design hidden."""
        self.close()
        material = "toon3" if self.light else "standard"
        with self.server.atomic():  # no browser draws the parts before their first pose
            parts = PartsView(self.server, "/assembly/parts", kinds, material=material)
            if first is not None:
                parts.update(*first)
        self.parts = parts
        feet = np.array([s["cell"] for s in starts] or [[0, 0, 0]], dtype=float)
        rect = assembly_floor(feet, goal, self.scene.bounds)
        self._draw_floor(rect)
        if goal is not None and len(goal):
            self._draw_goal(goal)
        if len(starts):
            self.scene.point_cameras(framing(rect.lo, rect.hi))
        self.scene.set_visible(False)
        self.scene.set_floor_visible(False)

    def _draw_floor(self, rect: FloorRect) -> None:
        """The connector floor as cell lines; with shadows also a slab.

        A software renderer pays per pixel covered: a slab under the metamodules (any material)
        or the design floor's grid shader cost it more than all the metamodules together, so
        the light scene draws the lattice lines only, on the white background."""
        lo, hi = rect
        scene = self.server.scene
        if not self.light:
            self._floor.append(
                scene.add_box(
                    "/assembly/floor",
                    color=(215, 218, 222),
                    dimensions=(hi[0] - lo[0], hi[1] - lo[1], 0.08),
                    position=((hi[0] + lo[0]) / 2, (hi[1] + lo[1]) / 2, -0.04),
                    cast_shadow=False,
                )
            )
        self._floor.append(
            scene.add_line_segments(
                "/assembly/floor_lines",
                points=lattice_lines(lo, hi, 0.003),
                colors=(150, 156, 166),
                thickness=1.0,
                thickness_units="screen",
            )
        )

    def _draw_goal(self, goal: np.ndarray) -> None:
        """The outline of the cells the run builds: where the piece will stand."""
        self._floor.append(
            self.server.scene.add_line_segments(
                "/assembly/goal",
                points=outline(np.rint(goal).astype(int).tolist()),
                colors=GOAL_COLOUR,
                thickness=2.0,
                thickness_units="screen",
            )
        )

    def colour_by_seed(self, seed_of: dict[int, int]) -> None:
        """Metamodule ``m``'s outer halves in the colour of seed ``seed_of[m]``, the colour the
        design shows that seed in (its inner halves stay white); a metamodule not placed yet
        keeps its parts' own colours."""
        parts = self.parts
        if parts is None:
            return
        colours = np.array([kind_colour(k) for k in parts.kinds], dtype=np.uint8)
        for m, seed in seed_of.items():
            for p in range(PARTS_PER_METAMODULE * m, PARTS_PER_METAMODULE * (m + 1)):
                if p < len(colours) and parts.kinds[p].endswith("_outer"):
                    colours[p] = seed_colour(seed)
        parts.set_colours(colours)

    def show_traces(self, traces: list[np.ndarray], seed_of: dict[int, int] | None = None) -> None:
        """Each metamodule's foot trace (its polyline, cells) as a ribbon in its seed's colour
        (``seed_of``: metamodule -> the seed it filled; default its own index)."""
        self.remove_traces()
        for m, pts in enumerate(traces):
            if len(pts) < 2:
                continue
            verts, faces = ribbon(merged_path(pts) + TRACE_LIFT, TRACE_WIDTH)
            self.trace_nodes.append(
                self.server.scene.add_mesh_simple(
                    f"/assembly/traces/{m}",
                    verts,
                    faces,
                    color=seed_colour((seed_of or {}).get(m, m)),
                    material="toon3" if self.light else "standard",
                    side="double",
                    cast_shadow=False,
                    receive_shadow=False,
                )
            )

    def remove_traces(self) -> None:
        for node in self.trace_nodes:
            node.remove()
        self.trace_nodes = []

    def close(self) -> None:
        """Remove the parts, the floor and the traces (the design stays hidden)."""
        if self.parts is not None:
            self.parts.remove()
            self.parts = None
        for node in self._floor:
            node.remove()
        self._floor = []
        self.remove_traces()

    def show_design(self) -> None:
        """The design, its floor and its camera back."""
        self.scene.set_visible(True)
        self.scene.set_floor_visible(True)
        self.scene.point_cameras(self.scene.design_view)
