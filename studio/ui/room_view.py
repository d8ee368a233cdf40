"""The room in the scene: its floor, walls and obstacles as boxes, the storage area as a coloured
floor patch, each piece as voxels in its colour with its name; the design (and its floor) hidden
and its editing off while the room shows.

The scene is in cell units (one unit = one 110 mm cell), +z up, as the design scene's.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import viser

from studio.ui.room_geometry import Rect, box_edges, box_size, floor_corners, room_view, top_view
from studio.ui.scene import BOX_FACES, BOX_VERTICES, PROBLEM_COLOUR, DesignScene, seed_colour
from studio.ui.view_geometry import lattice_lines

WALL_COLOUR = (160, 164, 172)
OBSTACLE_COLOUR = (150, 120, 95)
STORAGE_COLOUR = (250, 214, 150)
SELECTED_COLOUR = (255, 190, 0)
FLOOR_COLOUR = (226, 229, 233)
Cell = tuple[int, int, int]


class GatedScene(DesignScene):
    """The design scene whose clicks reach the design's editor only while ``editing``: the
    Room tab turns it off while the room shows, so a click on the room never edits the
    design."""

    editing = True

    def on_ray_click(self, handler: Callable[[tuple, tuple, bool], object]) -> None:
        def gated(origin: tuple, direction: tuple, shift: bool) -> object:
            return handler(origin, direction, shift) if self.editing else None

        super().on_ray_click(gated)


@dataclass(frozen=True)
class RoomPicture:
    """What the view draws of a room (from planner.adaptive.room.Room: ``of_room``)."""

    floor: Rect
    walls: tuple[tuple[Cell, Cell], ...]
    """Each wall's lowest and highest cells (inclusive)."""
    obstacles: tuple[tuple[Cell, Cell], ...]
    storage: Rect
    pieces: tuple[tuple[str, tuple[Cell, ...]], ...]
    """Each piece's name and world cells."""

    @classmethod
    def of_room(cls, room: Any) -> RoomPicture:
        return cls(
            floor=tuple(room.floor),
            walls=tuple((tuple(b.lo), tuple(b.hi)) for b in room.walls),
            obstacles=tuple((tuple(b.lo), tuple(b.hi)) for b in room.obstacles),
            storage=tuple(room.storage),
            pieces=tuple((p.name, tuple(tuple(c) for c in p.cells)) for p in room.pieces),
        )  # type: ignore[arg-type]

    def piece_cells(self, name: str) -> tuple[Cell, ...]:
        return next((cells for n, cells in self.pieces if n == name), ())


def _voxels(
    scene: viser.SceneApi,
    name: str,
    cells: Sequence[Sequence[int]],
    colour: tuple[int, int, int],
    scale: float,
    material: str,
    **options: Any,
) -> Any:
    """One batched node of unit cubes (``scale`` of a cell) on ``cells``, all in ``colour``."""
    n = len(cells)
    return scene.add_batched_meshes_simple(
        name,
        vertices=BOX_VERTICES,
        faces=BOX_FACES,
        batched_wxyzs=np.tile(np.array([1.0, 0.0, 0.0, 0.0], np.float32), (n, 1)),
        batched_positions=np.asarray(cells, np.float32).reshape(-1, 3) + 0.5,
        batched_scales=np.full(n, scale, np.float32),
        batched_colors=np.tile(np.array(colour, np.uint8), (n, 1)),
        lod="off",
        material=material,  # type: ignore[arg-type]
        **options,
    )


class RoomView:
    """Owns the room's scene nodes; ``draw`` replaces what it drew before."""

    def __init__(self, server: viser.ViserServer, scene: GatedScene) -> None:
        self.server = server
        self.scene = scene
        self.is_open = False
        self.picture: RoomPicture | None = None
        self._static: list[Any] = []
        """Floor, storage, walls, obstacles: drawn again only when they change."""
        self._static_of: tuple | None = None
        self._pieces: list[Any] = []
        self._owner: list[str] = []
        """The piece each node of ``_pieces`` draws (its voxels, its label)."""
        self._marks: list[Any] = []
        """The selection and the problem cells."""

    @property
    def material(self) -> str:
        return "standard" if self.scene.shadows else "toon3"

    def open(self) -> None:
        """Hide the design and its floor, turn the design's click editing off."""
        self.is_open = True
        self.scene.editing = False
        self.scene.set_visible(False)
        self.scene.set_floor_visible(False)

    def close(self) -> None:
        """Remove the room; the design, its floor, its camera and its editing come back."""
        self.is_open = False
        for node in self._static + self._pieces + self._marks:
            node.remove()
        self._static, self._pieces, self._marks, self._static_of = [], [], [], None
        self._owner = []
        self.scene.editing = True
        self.scene.set_visible(True)
        self.scene.set_floor_visible(True)
        self.scene.point_cameras(self.scene.design_view)

    def look(self, from_above: bool) -> None:
        """Point every browser's camera at the room: from above, or in 3D."""
        if self.picture is None:
            return
        height = max((c[2] for _, cells in self.picture.pieces for c in cells), default=0)
        floor = self.picture.floor
        self.scene.point_cameras(top_view(floor, height + 1) if from_above else room_view(floor))

    def draw(
        self,
        picture: RoomPicture,
        selected: str | None = None,
        problems: Iterable[Sequence[int]] = (),
        hidden: Collection[str] = (),
    ) -> None:
        """The room; ``selected`` piece outlined, ``problems`` cells in red, the ``hidden``
        pieces' voxels left out (their metamodules show instead)."""
        if not self.is_open:
            self.open()
        self.picture = picture
        key = (picture.floor, picture.walls, picture.obstacles, picture.storage)
        if key != self._static_of:
            for node in self._static:
                node.remove()
            self._static = self._floor(picture) + self._boxes(picture)
            self._static_of = key
        self._draw_pieces(picture, hidden)
        self.mark(selected, problems)

    def _floor(self, picture: RoomPicture) -> list[Any]:
        scene = self.server.scene
        lo, hi = floor_corners(picture.floor)
        nodes = []
        if self.scene.shadows:
            nodes.append(
                scene.add_box(
                    "/room/floor",
                    color=FLOOR_COLOUR,
                    dimensions=(hi[0] - lo[0], hi[1] - lo[1], 0.08),
                    position=((hi[0] + lo[0]) / 2, (hi[1] + lo[1]) / 2, -0.04),
                    cast_shadow=False,
                )
            )
        nodes.append(
            scene.add_line_segments(
                "/room/floor_lines",
                points=lattice_lines(lo, hi, 0.015),  # over the storage patch
                colors=(150, 156, 166),
                thickness=1.0,
                thickness_units="screen",
            )
        )
        s0, t0, s1, t1 = picture.storage
        nodes.append(
            scene.add_box(
                "/room/storage",
                color=STORAGE_COLOUR,
                dimensions=(s1 - s0, t1 - t0, 0.02),
                position=((s0 + s1) / 2, (t0 + t1) / 2, 0.0),
                material=self.material,  # type: ignore[arg-type]
                cast_shadow=False,
            )
        )
        nodes.append(
            scene.add_label("/room/storage_label", "storage", position=(s0 + 0.5, t0 + 0.5, 0.05))
        )
        return nodes

    def _boxes(self, picture: RoomPicture) -> list[Any]:
        nodes = []
        for kind, boxes, colour in (
            ("walls", picture.walls, WALL_COLOUR),
            ("obstacles", picture.obstacles, OBSTACLE_COLOUR),
        ):
            for n, (lo, hi) in enumerate(boxes):
                dims, centre = box_size(lo, hi)
                nodes.append(
                    self.server.scene.add_box(
                        f"/room/{kind}/{n}",
                        color=colour,
                        dimensions=dims,
                        position=centre,
                        material=self.material,  # type: ignore[arg-type]
                        cast_shadow=self.scene.shadows,
                    )
                )
        return nodes

    def _draw_pieces(self, picture: RoomPicture, hidden: Collection[str]) -> None:
        for node in self._pieces:
            node.remove()
        self._pieces, self._owner = [], []
        scene = self.server.scene
        for n, (name, cells) in enumerate(picture.pieces):
            if not cells:
                continue
            visible = name not in hidden
            voxels = _voxels(
                scene,
                f"/room/pieces/{n}",
                cells,
                seed_colour(n),
                0.97,
                self.material,
                flat_shading=self.scene.shadows,
                cast_shadow=self.scene.shadows,
                receive_shadow=self.scene.shadows,
                visible=visible,
            )
            top = np.asarray(cells, dtype=np.float64)
            centre = top.mean(axis=0) + 0.5
            label = scene.add_label(
                f"/room/piece_labels/{n}",
                name,
                position=(float(centre[0]), float(centre[1]), float(top[:, 2].max()) + 1.4),
                anchor="center-center",
            )
            label.visible = visible
            self._pieces += [voxels, label]
            self._owner += [name, name]

    def show_pieces(self, hidden: Collection[str] = ()) -> None:
        """Show the pieces but the ``hidden`` ones (whose metamodules a run shows)."""
        for node, name in zip(self._pieces, self._owner, strict=True):
            node.visible = name not in hidden

    def mark(self, selected: str | None, problems: Iterable[Sequence[int]] = ()) -> None:
        """Outline the ``selected`` piece; the ``problems`` cells in red."""
        for node in self._marks:
            node.remove()
        self._marks = []
        picture = self.picture
        chosen = picture.piece_cells(selected) if picture is not None and selected else ()
        if chosen:
            self._marks.append(
                self.server.scene.add_line_segments(
                    "/room/selected",
                    points=box_edges(chosen),
                    colors=SELECTED_COLOUR,
                    thickness=3.0,
                    thickness_units="screen",
                )
            )
        bad = [tuple(int(v) for v in c) for c in problems]
        if bad:
            self._marks.append(
                _voxels(
                    self.server.scene,
                    "/room/problems",
                    bad,
                    PROBLEM_COLOUR,
                    1.08,
                    self.material,
                    opacity=0.55,
                    cast_shadow=False,
                    receive_shadow=False,
                )
            )
