"""The Gait tab's Navigate folder: click a spot on the floor, a steerable gait walks there.

A thin adapter: the walker's gait file is web_assets/gaits/<ROBOT>.json (sim.locomotion.steering),
the floor map a roombots-obstacles file (planner.floor_nav). The robot starts at the middle of
the studio's floor; a click (ray on the floor plane) is the target, the planned path is drawn
and redrawn at each replanning, and the physics runs in a thread whose pose samples the view
plays as they come (studio.playback.pose_stream.SampledFrames, as the assembly's physics view).
"""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import viser

from planner.floor_nav import FloorMap, NavError, Obstacles, obstacles_from_json, open_floor
from planner.geometry.lattice import PITCH_M
from studio.playback.player import Player, Tick
from studio.playback.pose_stream import SampledFrames
from studio.ui.metamodules import BodyView
from studio.ui.room_geometry import floor_point, top_view
from studio.ui.room_view import GatedScene

if TYPE_CHECKING:
    from sim.locomotion.steering.rough_floor import RoughFloor

GAITS = Path(__file__).resolve().parents[2] / "web_assets" / "gaits"
WALKERS = ("PER", "PAR", "SRS", "SRZ", "Quad6")
OPEN, WALL = "open floor", "wall"
WALL_FLOOR = {
    "format": "roombots-obstacles",
    "version": 1,
    "name": "a wall across",
    "bounds_m": [-1.5, -1.5, 1.5, 1.5],
    "boxes": [{"min_m": [0.45, -0.55], "max_m": [0.55, 0.55], "height_m": 0.22}],
}
"""The demo floor: a 1.1 m wall 0.5 m in front of the start (+x), 3 m x 3 m of floor."""
BUMPS = {"flat": 0.0, "1 cm bumps": 0.01, "2 cm bumps": 0.02}
"""The Bumps choices: the highest bump of an unstructured floor (m; sim.locomotion.steering
.rough_floor, seed 0), which the predictive navigator's model does not know."""
BUMP_STEP_M = 0.04
"""The drawn bumps' mesh spacing (m; the physics' heightfield is finer)."""
FPS = 25.0
PATH_COLOUR = (230, 120, 20)


class NavigatePanel:
    """The Navigate folder; ``start_cells`` is where the robot's start stands in the scene."""

    def __init__(
        self, server: viser.ViserServer, scene: GatedScene, start_cells: tuple[float, float]
    ) -> None:
        self.server = server
        self.scene = scene
        self.start = np.array(start_cells[:2], dtype=np.float64)
        gui = server.gui
        with gui.add_folder("Navigate"):
            self.walker = gui.add_dropdown("Walker", WALKERS, initial_value="PER")
            self.floor = gui.add_dropdown("Floor", (OPEN, WALL), initial_value=WALL)
            self.bumps = gui.add_dropdown("Bumps", tuple(BUMPS), initial_value="flat")
            self.pick = gui.add_button("Pick target")
            self.stop_button = gui.add_button("Stop walking")
            self.message = gui.add_markdown("")
        self.armed = False
        self.frames: SampledFrames | None = None
        self.view: BodyView | None = None
        self.offset = np.zeros(3)
        self.path: list[tuple[float, float]] = []
        """The latest planned path (m, from the start)."""
        self.paths_drawn = 0
        self.frames_shown = 0
        self.drawn_floor: RoughFloor | None = None
        """The bumps drawn on the map (None: none)."""
        self.walk_floor: RoughFloor | None = None
        """The bumps of the latest walk's world (None: flat)."""
        self.result: dict[str, Any] | None = None
        self._nodes: dict[str, Any] = {}
        """Scene nodes of the path and the map, by name."""
        self._stop = threading.Event()
        self._worker: threading.Thread | None = None
        self._t0 = 0.0
        self.player = Player(self._new_loop, FPS, name="navigate-player")
        self.pick.on_click(lambda _: self.arm())
        self.stop_button.on_click(lambda _: self.stop())
        server.scene.on_click()(lambda ev: self.click(ev.ray_origin, ev.ray_direction))

    def say(self, text: str) -> None:
        self.message.content = text

    def obstacles(self) -> Obstacles:
        return obstacles_from_json(WALL_FLOOR) if self.floor.value == WALL else open_floor([])

    def rough(self) -> RoughFloor | None:
        """The Bumps choice's floor over the map (None: flat)."""
        height = BUMPS[self.bumps.value]
        if height <= 0:
            return None
        from sim.locomotion.steering.rough_floor import RoughFloor

        half = max(abs(v) for v in self.obstacles().bounds)
        return RoughFloor(height_m=height, half_m=half, seed=0)

    def record(self) -> dict[str, Any]:
        return json.loads((GAITS / f"{self.walker.value}.json").read_text())

    # --- picking ----------------------------------------------------------------------------
    def arm(self) -> None:
        """The next click on the floor is the target: the design hides (and is not edited),
        the floor map and the camera from above show."""
        self.stop()
        self.armed = True
        self.scene.editing = False
        self.scene.set_visible(False)
        self._draw_map(self.obstacles())
        self._draw_bumps(self.rough())
        x0, y0, x1, y1 = (np.array(self.obstacles().bounds) / PITCH_M).tolist()
        rect = (self.start[0] + x0, self.start[1] + y0, self.start[0] + x1, self.start[1] + y1)
        self.scene.point_cameras(top_view(rect, 1.0))
        self.say(f"Click the floor where the **{self.walker.value}** should walk to.")

    def click(self, origin: Any, direction: Any) -> None:
        if not self.armed:
            return
        p = floor_point(origin, direction)
        if p is None:
            return
        target = ((np.array(p) - self.start) * PITCH_M).round(3)
        self.go((float(target[0]), float(target[1])))

    def go(self, target: tuple[float, float]) -> bool:
        """Plan to ``target`` (m from the start) and walk there; False (with the reason) when
        the target is refused (the pick stays armed)."""
        from sim.locomotion.steering.navigate import plan_to

        obstacles = self.obstacles()
        try:
            record = self.record()
            fmap = FloorMap.build(obstacles, float(record["steering"]["radius_m"]))
            path = plan_to(fmap, (0.0, 0.0), np.array(target), None)
        except (NavError, OSError, KeyError, ValueError) as exc:
            self.say(f"**Target refused:** {exc}")
            return False
        self.armed = False
        self.result = None
        floor = self.rough()
        if floor != self.drawn_floor:  # Bumps changed since the pick: draw what is walked
            self._draw_bumps(floor)
        self._show_path(path)
        self._stop.clear()
        self._worker = threading.Thread(
            target=self._walk, args=(record, obstacles, target, floor), daemon=True
        )
        self.say(f"Walking to ({target[0]:.2f}, {target[1]:.2f}) m ...")
        self._worker.start()
        return True

    def stop(self) -> None:
        """Stop a walk and the view; the design shows again."""
        self._stop.set()
        if self._worker is not None:
            self._worker.join(timeout=30)
            self._worker = None
        self.player.stop()
        for handle in self._nodes.values():
            handle.remove()
        self._nodes.clear()
        self.drawn_floor = None
        if self.view is not None:
            self.view.remove()
        self.view = None
        self.armed = False
        self.scene.editing = True
        self.scene.set_visible(True)

    # --- the walk ---------------------------------------------------------------------------
    def _walk(
        self,
        record: dict[str, Any],
        obstacles: Obstacles,
        target: tuple,
        floor: RoughFloor | None,
    ) -> None:
        import mujoco

        from sim.locomotion.robots import get_robot
        from sim.locomotion.steering.navigate import NavParams, navigate
        from sim.locomotion.steering.optimize import law_from_record
        from sim.locomotion.steering.world import WalkWorld
        from sim.model_builder import PhysicsParams

        robot = get_robot(str(record["robot"]))
        world = WalkWorld(
            robot, PhysicsParams(**record.get("physics", {})), obstacles, nthread=1, floor=floor
        )
        self.walk_floor = world.floor
        data = mujoco.MjData(world.model)
        pos0, q0 = world.part_poses(world.state0, data)
        self.offset = np.array([*(self.start - world.origin / PITCH_M), 0.0])
        kinds = tuple(n.rsplit(".", 1)[-1] for n in world.part_names)
        self.frames = SampledFrames(kinds, (pos0 / PITCH_M, q0))
        self.view = BodyView(self.server, "/navigate/robot", kinds)
        self._t0 = time.monotonic()
        self.player.start()
        frames = self.frames

        def on_frames(times: np.ndarray, states: np.ndarray) -> None:
            for t, s in zip(times, states, strict=True):
                pos, quat = world.part_poses(s, data)
                frames.add(float(t), pos, quat)

        try:
            with world:
                res = navigate(
                    world,
                    law_from_record(record, robot),
                    record["steering"],
                    obstacles,
                    np.array([target]),
                    np.random.default_rng(0),
                    NavParams(max_time_s=90.0),
                    on_frames=on_frames,
                    on_path=lambda _p, path: self._show_path(path),
                    should_stop=self._stop.is_set,
                )[0]
        except Exception as exc:  # noqa: BLE001 - a failed walk is said in the panel
            self.say(f"**The walk failed:** {exc}")
            frames.finish()
            return
        frames.finish()
        self.result = res.as_json()
        if not self._stop.is_set():
            self.say(
                f"**{'Reached' if res.reached else 'Not reached'}**: {res.final_error_m:.2f} m "
                f"from the target after {res.time_s:.1f} s, {res.path_length_m:.2f} m walked, "
                f"{res.collisions} collisions."
            )

    def _new_loop(self) -> Tick:
        def tick(_dt: float) -> bool:
            f, view = self.frames, self.view
            if f is None or view is None:
                return True
            t = min(time.monotonic() - self._t0, f.safe_until())
            pos, wxyz = f.frame(t)
            view.update(pos + self.offset, wxyz)
            self.frames_shown += 1
            return not (f.finished and t >= f.duration)

        return tick

    # --- drawing ----------------------------------------------------------------------------
    def _to_scene(self, xy: np.ndarray) -> np.ndarray:
        return np.asarray(xy, dtype=np.float64) / PITCH_M + self.start

    def _show_path(self, path: list[tuple[float, float]]) -> None:
        self.path = list(path)
        pts = self._to_scene(np.array(path))
        seg = np.stack([pts[:-1], pts[1:]], axis=1)
        seg = np.concatenate([seg, np.full(seg.shape[:2] + (1,), 0.05)], axis=2)
        self._nodes["path"] = self.server.scene.add_line_segments(
            "/navigate/path",
            points=seg.astype(np.float32),
            colors=PATH_COLOUR,
            thickness=4.0,
            thickness_units="screen",
        )
        self.paths_drawn += 1

    def _draw_bumps(self, floor: RoughFloor | None) -> None:
        """Draw ``floor``'s bumps in place of those drawn before (None: none)."""
        old = self._nodes.pop("bumps", None)
        if old is not None:
            old.remove()
        self.drawn_floor = floor
        if floor is None:
            return
        import trimesh

        verts, faces = bump_mesh(floor)
        # a little above the studio's floor plane, which would show through the flat patch
        scene_v = np.c_[self._to_scene(verts[:, :2]), verts[:, 2] / PITCH_M + 0.005]
        # shaded by height (pale: flat, brown: the highest bumps): from above they do not show
        u = (verts[:, 2] / floor.height_m)[:, None]
        rgb = (1 - u) * np.array([225, 220, 205]) + u * np.array([140, 100, 60])
        mesh = trimesh.Trimesh(
            scene_v, faces, vertex_colors=np.c_[rgb, np.full(len(u), 255)].astype(np.uint8)
        )
        self._nodes["bumps"] = self.server.scene.add_mesh_trimesh("/navigate/map/bumps", mesh)

    def _draw_map(self, obstacles: Obstacles) -> None:
        for k, b in enumerate(obstacles.boxes):
            lo, hi = self._to_scene(np.array(b.lo)), self._to_scene(np.array(b.hi))
            h = b.height / PITCH_M
            self._nodes[f"box{k}"] = self.server.scene.add_box(
                f"/navigate/map/box{k}",
                color=(150, 110, 80),
                dimensions=(float(hi[0] - lo[0]), float(hi[1] - lo[1]), float(h)),
                position=(float(lo[0] + hi[0]) / 2, float(lo[1] + hi[1]) / 2, float(h) / 2),
            )


def bump_mesh(floor: RoughFloor, step_m: float = BUMP_STEP_M) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (V, 3) m from the start, faces (F, 3)) of the floor's bumps, every ``step_m``."""
    full = floor.heights()
    k = max(1, int(round(step_m / floor.cell_m)))
    h = full[::k, ::k] * floor.height_m
    n = h.shape[0]
    c = np.linspace(-floor.half_m, floor.half_m, full.shape[0])[::k]
    gx, gy = np.meshgrid(c, c, indexing="xy")
    verts = np.stack([gx.ravel(), gy.ravel(), h.ravel()], axis=1)
    i = np.arange(n - 1)
    a = (i[:, None] * n + i[None, :]).ravel()
    faces = np.concatenate(
        [np.stack([a, a + 1, a + n + 1], 1), np.stack([a, a + n + 1, a + n], 1)], axis=0
    )
    return verts, faces


def floor_middle(bounds: Any) -> tuple[float, float]:
    """The middle of the studio's floor (cells): where the walker starts."""
    return float(bounds.nx) / 2, float(bounds.ny) / 2
