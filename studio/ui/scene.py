"""Drawing the design in the viser scene: floor, voxels, seeds, problem cells, box anchor, and
the cameras of every connected browser.

The scene is in cell units (one unit = one 110 mm cell), +z up, matching docs/conventions.md.
Voxels of one kind are a single batched mesh node, so hundreds of cells cost one draw call.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence

import numpy as np
import trimesh
import viser

from studio.core.editor import Bounds, Cell
from studio.core.palette import seed_colour
from studio.core.service import RecipeOutcome, seed_view
from studio.ui.view_geometry import CameraPose, design_view, floor_sockets, lattice_lines

VOXEL_COLOUR = (170, 178, 190)
PROBLEM_COLOUR = (235, 40, 40)
ANCHOR_COLOUR = (255, 170, 0)
FIX_ADD_COLOUR = (40, 190, 70)
FIX_REMOVE_COLOUR = (235, 40, 40)
FLOOR_COLOUR = (205, 210, 215)


_BOX = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
_BOX.unmerge_vertices()  # a vertex per face corner: face normals without flat shading, whose
# screen-space derivatives speckle toon bands in software renderers
BOX_VERTICES = np.asarray(_BOX.vertices, dtype=np.float32)
BOX_FACES = np.asarray(_BOX.faces, dtype=np.uint32)


def _centres(cells: Sequence[Cell]) -> np.ndarray:
    return np.asarray(cells, dtype=np.float32).reshape(-1, 3) + 0.5


def _centre(cell: Sequence[int]) -> tuple[float, float, float]:
    return (float(cell[0]) + 0.5, float(cell[1]) + 0.5, float(cell[2]) + 0.5)


class DesignScene:
    """Owns the design's scene nodes; every ``show_*`` call replaces what it drew before."""

    def __init__(self, server: viser.ViserServer, bounds: Bounds, shadows: bool = True) -> None:
        self.server = server
        self.bounds = bounds
        self.shadows = shadows
        """Off for software-rendered (headless) browsers: shadow maps cost most of a frame."""
        self._labels: dict[str, tuple[tuple, viser.LabelHandle]] = {}
        self._visible = True
        self._nodes: dict[str, object] = {}
        self._floor: list[object] = []
        self.design_view = design_view(bounds)
        """The camera of the design view, restored when the assembly view closes."""
        self.draw_floor()

    def draw_floor(self) -> None:
        b = self.bounds
        scene = self.server.scene
        scene.set_up_direction("+z")
        if self.shadows:  # a solid slab under viser's grid
            slab = scene.add_box(
                "/floor/slab",
                color=FLOOR_COLOUR,
                dimensions=(b.nx, b.ny, 0.1),
                position=(b.nx / 2, b.ny / 2, -0.05),
                cast_shadow=False,
            )
            grid = scene.add_grid(
                "/floor/grid",
                width=b.nx,
                height=b.ny,
                cell_size=1.0,
                section_size=5.0,
                position=(b.nx / 2, b.ny / 2, 0.002),
                shadow_opacity=0.2,
                plane_color=FLOOR_COLOUR,
                plane_opacity=0.0,
            )
            self._floor += [slab, grid]
        else:
            # software renderers pay per pixel covered: a floor surface (slab or viser's grid
            # shader) costs them more than everything on it, so the light floor is lines only
            self._floor += [
                scene.add_line_segments(
                    f"/floor/{name}",
                    points=lattice_lines((0, 0), (b.nx, b.ny), 0.002, step),
                    colors=colour,
                    thickness=width,
                    thickness_units="screen",
                )
                for name, step, colour, width in (
                    ("cells", 1, (190, 195, 202), 1.0),
                    ("sections", 5, (140, 146, 156), 1.5),
                )
            ]
        dots = scene.add_point_cloud(
            "/floor/connectors",
            points=floor_sockets(b.nx, b.ny),
            colors=(120, 130, 140),
            point_size=0.08,
            point_shape="circle",
        )
        self._floor.append(dots)

    def _batched(
        self,
        name: str,
        cells: Sequence[Cell],
        colours: np.ndarray | tuple[int, int, int],
        scale: float,
        opacity: float | None = None,
    ) -> None:
        old = self._nodes.get(name)
        if not cells:
            if old is not None:
                del self._nodes[name]
                old.remove()  # type: ignore[attr-defined]
            return
        n = len(cells)
        wxyzs = np.tile(np.array([1.0, 0.0, 0.0, 0.0], np.float32), (n, 1))
        scales = np.full(n, scale, np.float32)
        rgb = np.broadcast_to(np.asarray(colours, dtype=np.uint8), (n, 3)).copy()
        if old is not None:
            # moving the instances of the node there is costs a browser far less than a new
            # node (geometry upload, a new instanced mesh): the edit shows sooner
            with self.server.atomic():
                old.batched_wxyzs = wxyzs  # type: ignore[attr-defined]
                old.batched_positions = _centres(cells)  # type: ignore[attr-defined]
                old.batched_scales = scales  # type: ignore[attr-defined]
                old.batched_colors = rgb  # type: ignore[attr-defined]
            return
        self._nodes[name] = self.server.scene.add_batched_meshes_simple(
            name,
            vertices=BOX_VERTICES,
            faces=BOX_FACES,
            batched_wxyzs=wxyzs,
            batched_positions=_centres(cells),
            batched_scales=scales,
            batched_colors=rgb,
            opacity=opacity,
            lod="off",
            flat_shading=self.shadows,
            # toon shading halves a software renderer's cost per covered pixel
            material="standard" if self.shadows else "toon3",
            cast_shadow=self.shadows,
            receive_shadow=self.shadows,
            visible=self._visible,
        )

    def show_cells(self, cells: Iterable[Cell], seeds: list[dict] | None = None) -> None:
        """Voxels, coloured by seed (with the seed order on its foot) when a recipe exists."""
        cells = sorted(cells)
        colour_of: dict[Cell, tuple[int, int, int]] = {}
        for s in seeds or []:
            for c in s["cells"]:
                colour_of[tuple(c)] = seed_colour(s["order"])  # type: ignore[index]
        colours = np.array([colour_of.get(c, VOXEL_COLOUR) for c in cells], dtype=np.uint8)
        self._batched("/design/voxels", cells, colours.reshape(-1, 3), 0.97)
        wanted = {
            f"/design/seed_labels/{s['order']}": (
                f"{s['order'] + 1} {s['shape']}",
                _centre(s["cells"][0]),
            )
            for s in seeds or []
        }
        for name in list(self._labels):  # labels are DOM nodes: only those that changed
            if self._labels[name][0] != wanted.get(name):
                self._labels.pop(name)[1].remove()
        for name, (text, foot) in wanted.items():
            if name not in self._labels:
                handle = self.server.scene.add_label(
                    name, text, position=foot, anchor="center-center"
                )
                handle.visible = self._visible
                self._labels[name] = ((text, foot), handle)

    def show_design(self, cells: Iterable[Cell], outcome: RecipeOutcome | None) -> None:
        """The design's voxels, coloured by the seeds of its recipe, or with the cells of its
        problem in red (``outcome`` None: the recipe is still being solved)."""
        seeds = None
        problems: list[Cell] = []
        if outcome is not None and outcome.ok:
            seeds = seed_view(outcome.recipe)
        elif outcome is not None and outcome.error:
            problems = [tuple(c) for c in outcome.error.get("cells", [])]  # type: ignore[misc]
        self.show_cells(cells, seeds)
        self.show_problems(problems)
        self.show_deflected([], np.zeros((0, 3)))

    def show_loads(self, cells: Sequence[Cell], colours: np.ndarray) -> None:
        """The voxels coloured by load (studio.core.load_view.cell_colours); the next
        ``show_design`` puts the seed colours back."""
        self._batched("/design/voxels", cells, colours, 0.97)

    def show_deflected(self, cells: Sequence[Cell], centres: np.ndarray) -> None:
        """Small translucent cubes at ``centres`` (cell units): the deflected shape; none for
        no cells."""
        name = "/design/deflected"
        old = self._nodes.pop(name, None)
        if old is not None:
            old.remove()  # type: ignore[attr-defined]
        if not len(cells):
            return
        n = len(cells)
        self._nodes[name] = self.server.scene.add_batched_meshes_simple(
            name,
            vertices=BOX_VERTICES,
            faces=BOX_FACES,
            batched_wxyzs=np.tile(np.array([1.0, 0.0, 0.0, 0.0], np.float32), (n, 1)),
            batched_positions=np.asarray(centres, dtype=np.float32),
            batched_scales=np.full(n, 0.6, np.float32),
            batched_colors=np.full((n, 3), (40, 40, 170), np.uint8),
            opacity=0.55,
            lod="off",
            visible=self._visible,
        )

    def show_problems(self, cells: Iterable[Cell]) -> None:
        self._batched("/design/problems", sorted(cells), PROBLEM_COLOUR, 1.06, opacity=0.55)

    def show_fix(self, add: Iterable[Cell], remove: Iterable[Cell]) -> None:
        """A suggested fix: ghost cells to add in green, the cells to remove in red over them
        (empty: none shown)."""
        self._batched("/design/fix_add", sorted(add), FIX_ADD_COLOUR, 0.9, opacity=0.45)
        self._batched("/design/fix_remove", sorted(remove), FIX_REMOVE_COLOUR, 1.07, opacity=0.6)

    def show_anchor(self, cell: Cell | None) -> None:
        self._batched(
            "/design/anchor", [] if cell is None else [cell], ANCHOR_COLOUR, 1.08, opacity=0.5
        )

    def set_floor_visible(self, visible: bool) -> None:
        """The design floor (hidden under the assembly view, which brings its own)."""
        for node in self._floor:
            node.visible = visible  # type: ignore[attr-defined]

    def set_visible(self, visible: bool) -> None:
        self._visible = visible
        for node in self._nodes.values():
            node.visible = visible  # type: ignore[attr-defined]
        for _, lab in self._labels.values():
            lab.visible = visible

    def on_ray_click(self, handler: Callable[[tuple, tuple, bool], object]) -> None:
        """Call ``handler(ray origin, ray direction, shift held)`` (cells) for every click on
        the scene."""

        def click(ev: viser.SceneClickEvent) -> None:
            handler(ev.ray_origin, ev.ray_direction, False)

        def shift_click(ev: viser.SceneClickEvent) -> None:
            handler(ev.ray_origin, ev.ray_direction, True)

        self.server.scene.on_click()(click)
        self.server.scene.on_click(modifier="shift")(shift_click)

    def point_cameras(self, pose: CameraPose) -> None:
        """Move every connected browser's camera (and new browsers' first one) to ``pose``."""
        server = self.server
        server.initial_camera.position = pose.position
        server.initial_camera.look_at = pose.look_at
        for client in list(server.get_clients().values()):
            with client.atomic():
                client.camera.position = pose.position
                client.camera.look_at = pose.look_at
