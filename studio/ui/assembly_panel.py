"""The Assemble tab: strategy, world and seed; Assemble runs a job whose poses stream into the
scene while it is computed; then a timeline to scrub and replay, foot traces, result figures.

The job (studio.core.job_kinds) streams a header and then lattice TransitionRecords or MuJoCo frames;
they fill a frame source (studio.playback.pose_stream) that a player thread draws at up to 80 updates/s,
never ahead of the last final frame. All parts are one batched mesh (studio.ui.metamodules), so
a frame is one node update whatever the number of metamodules.
"""

from __future__ import annotations

import threading
import time
from collections import deque
from typing import TYPE_CHECKING, Any

import numpy as np

from studio.core import service
from studio.core.job_kinds import WORLDS, mujoco_world_available
from studio.core.jobs import DONE, FINISHED
from studio.playback.pose_stream import LatticeFrames, SampledFrames
from studio.ui.scene import seed_colour

if TYPE_CHECKING:
    from studio.ui.app import StudioUI

SPEEDS = ("10x", "30x", "100x", "1x")
FPS = 80.0
"""Poses per second the player sends, about twice what a software-rendered browser draws: a
browser shows the newest pose at each frame it draws, and poses arriving out of phase with its
frames leave frames without a new pose (40 sent/s: 19-29 of 30-52 drawn frames/s were new; 80
sent/s: 29-36 of 41-48, same run, docs/studio.md). Poses a browser has no frame for are dropped."""
FOLLOW_S = 1.0
"""Time constant (s) with which the player, while the run is computed, closes its gap to the last
final frame, so poses keep moving smoothly instead of waiting and jumping record by record."""
TRACE_WIDTH = 0.3
"""Width (cells) of a foot trace's ribbon on the floor."""
SLIDER_HZ = 5.0
"""How often the player moves the time slider (each move is a GUI message to every client)."""
NO_MUJOCO = (
    "*MuJoCo world: not available in this build ({module} is missing); the lattice world "
    "runs instead.*"
)


def result_figures(res: dict[str, Any]) -> str:
    """The result in words (also used by tests and the API docs)."""
    ok = "**Built.**" if res.get("success") else "**Not built.**"
    lines = [
        f"{ok} {res.get('seeds_filled', 0)} seeds filled; {res.get('moves_total', 0)} moves "
        f"({', '.join(str(m) for m in res.get('moves_per_metamodule', []))} per metamodule); "
        f"{res.get('collisions', 0)} collisions; simulated {res.get('sim_time_s', 0):.0f} s "
        f"in {res.get('wall_time_s', 0):.2f} s ({res.get('world', 'lattice')} world).",
    ]
    if res.get("world") == "mujoco":
        lines.append(
            f"Physics {res.get('physics_time_s', 0):.0f} s at {res.get('real_time_factor', 0):.2f}x "
            f"real time; weld error up to {res.get('max_weld_error_mm', 0):.1f} mm; "
            f"{res.get('failed_latches', 0)} failed latches."
        )
        if res.get("failure"):
            lines.append(f"Failure: {res['failure']}")
    if res.get("deadlock"):
        lines.append(f"Dead-lock: {res['deadlock']}")
    if res.get("recipe_changed"):
        seeds = len((res.get("recipe") or {}).get("seeds", []))
        lines.append(
            "The design's recipe has no order in which every seed can be reached from the "
            f"floor, so the metamodules built another cover of the same cells ({seeds} seeds; "
            "`roombots recipe --for-assembly` writes it to a file)."
        )
    return "\n\n".join(lines)


def _in_view(pos, at, pts, fov_deg: float, aspect: float) -> bool:
    f = (at - pos) / np.linalg.norm(at - pos)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    v = pts - pos
    depth = v @ f
    t = np.tan(np.radians(fov_deg) / 2)
    return bool(
        np.all(depth > 0)
        and np.all(np.abs(v @ r / depth) <= aspect * t)
        and np.all(np.abs(v @ u / depth) <= t)
    )


def framing(lo: np.ndarray, hi: np.ndarray, fov_deg: float = 75.0, aspect: float = 0.9):
    """(camera position, look-at point): the nearest camera, from the design view's direction
    (in front, to the right, above), that has the whole floor rectangle lo..hi (cells) in its
    picture (vertical field of view ``fov_deg``, that of viser's default camera; canvas
    ``aspect`` = width / height: the docked panel leaves a 960x640 window a canvas of about
    0.9)."""
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    centre = np.array([(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, 0.0])
    corners = np.array([[x, y, 0.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])])
    direction = np.array([5.0, -9.0, 7.5]) / np.linalg.norm([5.0, -9.0, 7.5])
    near, far = 1.0, 1000.0
    for _ in range(40):  # the smallest distance at which the corners are in the picture
        mid = (near + far) / 2
        if _in_view(centre + direction * mid, centre, corners, fov_deg, aspect):
            far = mid
        else:
            near = mid
    return centre + direction * max(far, 6.0), centre


def merged_path(pts: np.ndarray) -> np.ndarray:
    """The polyline ``pts`` without its inner points that lie on a straight run (fewer segments
    to draw, the same lines)."""
    pts = np.asarray(pts, dtype=np.float64)
    if len(pts) < 3:
        return pts
    d = np.diff(pts, axis=0)
    d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    turn = np.linalg.norm(np.cross(d[:-1], d[1:]), axis=1) > 1e-9
    turn |= np.einsum("ij,ij->i", d[:-1], d[1:]) < 0  # a step back is a corner too
    return pts[np.concatenate([[True], turn, [True]])]


def ribbon(pts: np.ndarray, width: float) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (4S, 3), faces (2S, 3)) of a flat strip ``width`` wide along the polyline
    ``pts`` (S segments): a quad per segment, lying in the floor's plane (a vertical segment's
    faces x), each quad reaching ``width / 2`` past its ends so that corners are filled.

    A software rasteriser fills such triangles for a fraction of what screen-space line segments
    of the same look cost (the 3-pixel line traces cost 12 ms of a 40 ms frame, docs/studio.md)."""
    pts = np.asarray(pts, dtype=np.float64)
    a, b = pts[:-1], pts[1:]
    d = b - a
    d /= np.maximum(np.linalg.norm(d, axis=1, keepdims=True), 1e-12)
    side = np.cross(d, [0.0, 0.0, 1.0])
    upright = np.linalg.norm(side, axis=1) < 1e-9
    side[upright] = np.cross(d[upright], [1.0, 0.0, 0.0])
    side /= np.linalg.norm(side, axis=1, keepdims=True)
    h, e = 0.5 * width * side, 0.5 * width * d
    a, b = a - e, b + e
    verts = np.stack([a - h, a + h, b + h, b - h], axis=1).reshape(-1, 3)
    k = 4 * np.arange(len(d), dtype=np.uint32)[:, None]
    faces = np.concatenate([k + np.array([0, 1, 2], np.uint32), k + np.array([0, 2, 3], np.uint32)])
    return verts.astype(np.float32), faces


def lattice_lines(lo: np.ndarray, hi: np.ndarray, z: float) -> np.ndarray:
    """(S, 2, 3) segments of the cell lines of the floor rectangle lo..hi (cells) at height z."""
    xs, ys = np.arange(lo[0], hi[0] + 1), np.arange(lo[1], hi[1] + 1)
    segs = [[(x, lo[1], z), (x, hi[1], z)] for x in xs]
    segs += [[(lo[0], y, z), (hi[0], y, z)] for y in ys]
    return np.array(segs, dtype=np.float32)


class AssemblyPanel:
    def __init__(self, ui: StudioUI) -> None:
        self.ui = ui
        gui = ui.server.gui
        strategies = service.assembly_strategies()
        self.strategy = gui.add_dropdown("Strategy", strategies, initial_value=strategies[0])
        self.world = gui.add_dropdown("World", WORLDS, initial_value="lattice")
        self.mujoco = mujoco_world_available()
        self.world_note = gui.add_markdown(
            "" if self.mujoco else NO_MUJOCO.format(module="sim.assembly.world")
        )
        self.seed = gui.add_number("Random seed", initial_value=0, step=1, min=0)
        self.button = gui.add_button("Assemble")
        self.progress = gui.add_progress_bar(0.0, visible=False)
        self.message = gui.add_markdown("")
        self.play = gui.add_button_group("Replay", ("Play", "Pause", "Close"))
        self.speed = gui.add_dropdown("Speed", SPEEDS, initial_value="30x")
        self.time = gui.add_slider(
            "Time (s)", min=0.0, max=1.0, step=0.1, initial_value=0.0, disabled=True
        )
        self.traces = gui.add_checkbox("Foot traces", initial_value=True)
        self.job_id: str | None = None
        self.result: dict[str, Any] | None = None
        self.source: LatticeFrames | SampledFrames | None = None
        """The frames being drawn: filled by the running job, complete once it is done."""
        self.timeline = None
        """The lattice timeline of the finished run (foot traces, replay checks)."""
        self.view = None
        self._nodes: list[Any] = []
        self._trace_nodes: list[Any] = []  # one ribbon mesh per metamodule
        self._playing = threading.Event()
        self._player: threading.Thread | None = None
        self._generation = 0
        self._t = 0.0
        self.frames_shown = 0
        self.poses_shown = 0
        self.streamed = 0
        """Records or frames received from the running job."""
        self.frames_while_computing = 0
        """Frames drawn before the job finished (the stream, not the replay)."""
        self.latest_while_computing = 0.0
        """The latest simulated time drawn before the job finished (s)."""
        self._computing = False
        self._goal: np.ndarray | None = None
        """The cells of the recipe being assembled (the floor is drawn under starts and goal)."""
        self.button.on_click(lambda _: self.start())
        self.play.on_click(lambda ev: self._replay(ev.target.value))
        self._auto = False
        self._slider_sent: deque[float] = deque(maxlen=50)
        """The values the player gave the slider lately (clients echo them back, late)."""
        self.time.on_update(lambda _: self._on_slider())
        self.traces.on_update(lambda _: self._show_traces())
        self.world.on_update(lambda _: self._world_note())

    def say(self, text: str) -> None:
        self.message.content = text

    def _world_note(self) -> None:
        if self.world.value == "mujoco" and not self.mujoco:
            self.say("The MuJoCo assembly world is not in this build; choose lattice.")

    def start(self) -> None:
        ui = self.ui
        with ui.lock:
            outcome = ui.outcome if ui.recipe_is_current() else None
        if outcome is None or not outcome.ok or outcome.recipe_json is None:
            self.say("No recipe to assemble: fix the design first (see the recipe above).")
            return
        if ui.jobs is None:
            self.say("No job runner in this studio.")
            return
        if self.world.value == "mujoco" and not self.mujoco:
            self._world_note()
            return
        self._stop_player()
        params = {
            "recipe": outcome.recipe_json,
            "strategy": self.strategy.value,
            "world": self.world.value,
            "seed": int(self.seed.value),
        }
        self._computing = True
        self._goal = np.array([c for seed in outcome.recipe.seeds for c in seed.cells], float)
        self.timeline = None
        self.result = None
        self.streamed = 0
        self.frames_while_computing = 0
        self.latest_while_computing = 0.0
        job = ui.jobs.submit("assembly", params, listener=self._on_progress)  # type: ignore[attr-defined]
        self.job_id = job.id
        self.progress.value = 0.0
        self.progress.visible = True
        self.say(
            f"Assembling {len(outcome.recipe.seeds)} {outcome.type_name} metamodules "
            f"({self.strategy.value}, {self.world.value}, seed {int(self.seed.value)}) ..."
        )
        threading.Thread(target=self._wait, args=(job.id,), daemon=True).start()

    def _on_progress(self, job, data) -> None:
        if job.id != self.job_id:
            return
        if isinstance(data, dict):
            if "record" in data and self.source is not None:
                self.source.add(data["record"])  # type: ignore[union-attr]
                self.streamed += 1
                return
            if "frame" in data and isinstance(self.source, SampledFrames):
                self.source.add(*data["frame"])
                self.streamed += 1
                return
            if "stream" in data:
                self._begin_stream(data)
                return
        value = round(100.0 * job.progress, 1)
        if value != self.progress.value:
            self.progress.value = value
        if job.message:
            self.say(f"Assembling: {job.message}")

    def _begin_stream(self, header: dict[str, Any]) -> None:
        if header["stream"] == "lattice":
            source: LatticeFrames | SampledFrames = LatticeFrames(header["type"], header["starts"])
        else:
            source = SampledFrames(tuple(header["parts"]))
        self._open_view(source, header["starts"])
        self._t = 0.0
        self._start_player()

    def _wait(self, job_id: str) -> None:
        jobs = self.ui.jobs
        job = jobs.wait(job_id, 1.0)  # type: ignore[attr-defined]
        while job.state not in FINISHED:
            job = jobs.wait(job_id, 1.0)  # type: ignore[attr-defined]
        self._computing = False
        self.progress.visible = False
        if job.state != DONE:
            if self.source is not None:
                self.source.finish()
            self.say(f"Assembly {job.state}: {job.error or job.message}")
            return
        self.show_result(job.result)

    # --- the scene ----------------------------------------------------------------------------
    def _open_view(self, source, starts: list[dict]) -> None:
        from studio.ui.metamodules import PartsView

        self.close_view()
        self.source = source
        light = not self.ui.scene.shadows
        self.view = PartsView(
            self.ui.server,
            "/assembly/parts",
            source.kinds,
            material="toon3" if light else "standard",
        )
        feet = np.array([s["cell"] for s in starts] or [[0, 0, 0]], dtype=float)
        lo, hi = self._draw_floor(feet)
        if len(starts):
            self.ui.point_cameras(*framing(lo, hi))
        self.ui.scene.set_visible(False)
        self.ui.scene.set_floor_visible(False)
        if len(starts):
            self.view.update(*source.frame(0.0))

    def _draw_floor(self, pts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The connector floor under starts and goal as cell lines; with shadows also a slab.

        A software renderer pays per pixel covered: a slab under the metamodules (any material)
        or the design floor's grid shader cost it more than all the metamodules together, so
        the light scene draws the lattice lines only, on the white background."""
        b = self.ui.bounds
        if self._goal is not None and len(self._goal):
            pts = np.concatenate([pts, self._goal])
        else:  # a result given directly: its goal is somewhere on the design floor
            pts = np.concatenate([pts, [[0, 0, 0], [b.nx - 1, b.ny - 1, 0]]])
        lo = np.floor(pts.min(axis=0)) - 2
        hi = np.ceil(pts.max(axis=0)) + 3
        scene = self.ui.server.scene
        if self.ui.scene.shadows:
            self._nodes.append(
                scene.add_box(
                    "/assembly/floor",
                    color=(215, 218, 222),
                    dimensions=(hi[0] - lo[0], hi[1] - lo[1], 0.08),
                    position=((hi[0] + lo[0]) / 2, (hi[1] + lo[1]) / 2, -0.04),
                    cast_shadow=False,
                )
            )
        self._nodes.append(
            scene.add_line_segments(
                "/assembly/floor_lines",
                points=lattice_lines(lo, hi, 0.003),
                colors=(150, 156, 166),
                thickness=1.0,
                thickness_units="screen",
            )
        )
        return lo, hi

    def show_result(self, res: dict[str, Any]) -> None:
        """The finished run: figures, timeline and traces (also for a result given directly)."""
        from studio.playback.assembly import AssemblyTimeline

        self.result = res
        if self.source is None or not self._stream_matches(res):
            self._stop_player()
            self._open_view(LatticeFrames.from_result(res), res.get("starts") or [])
        self.source.finish(res)  # type: ignore[union-attr]
        tl = AssemblyTimeline(res["type"], res)
        self.time.max = max(round(max(tl.duration, self.source.duration), 1), 0.1)  # type: ignore[union-attr]
        self.time.disabled = False
        self.say(result_figures(res))
        self.timeline = tl  # last: readers seeing a timeline also see its figures
        self._show_traces()

    def _stream_matches(self, res: dict[str, Any]) -> bool:
        src = self.source
        n = len(res.get("starts") or [])
        return src is not None and not src.finished and len(src.kinds) == 8 * n

    def _show_traces(self) -> None:
        """Each metamodule's foot trace as a ribbon in its seed colour (one mesh each)."""
        self._remove_traces()
        if self.timeline is None or not self.traces.value:
            return
        light = not self.ui.scene.shadows
        for m, pts in enumerate(self.timeline.foot_traces()):
            if len(pts) < 2:
                continue
            verts, faces = ribbon(merged_path(pts) + np.array([0.0, 0.0, 0.02]), TRACE_WIDTH)
            self._trace_nodes.append(
                self.ui.server.scene.add_mesh_simple(
                    f"/assembly/traces/{m}",
                    verts,
                    faces,
                    color=seed_colour(m),
                    material="toon3" if light else "standard",
                    side="double",
                    cast_shadow=False,
                    receive_shadow=False,
                )
            )

    def _remove_traces(self) -> None:
        for node in self._trace_nodes:
            node.remove()
        self._trace_nodes = []

    def _on_slider(self) -> None:
        v = float(self.time.value)
        if self._auto or self._playing.is_set():
            # while playing, the slider follows the player; browsers echo its moves back late
            # (every client, each a different value), which must not move the scene as well
            return
        if any(abs(v - x) < 1e-9 for x in self._slider_sent):
            return
        self.show_time(v)

    def show_time(self, t: float) -> None:
        if self.source is None or self.view is None:
            return
        t = min(t, self.source.safe_until())
        self._t = t
        before = self.view.changed
        self.view.update(*self.source.frame(t))
        self.frames_shown += 1
        self.poses_shown += self.view.changed - before  # a still scene sends no new pose
        if self._computing:
            self.frames_while_computing += 1
            self.latest_while_computing = max(self.latest_while_computing, t)

    # --- playing ------------------------------------------------------------------------------
    def _replay(self, which: str) -> None:
        if which == "Play" and self.source is not None:
            if self.source.finished and self._t >= self.source.duration:
                self._t = 0.0
            self._start_player()
        elif which == "Pause":
            self._playing.clear()
        elif which == "Close":
            self._stop_player()
            self.close_view()
            self.ui.scene.set_visible(True)
            self.ui.scene.set_floor_visible(True)
            self.ui.point_cameras(*self.ui.design_camera)

    def _start_player(self) -> None:
        if self._playing.is_set() and self._player is not None and self._player.is_alive():
            return
        self._playing.set()
        self._generation += 1  # an older loop still finishing its frame exits at its next one
        self._player = threading.Thread(
            target=self._play_loop, args=(self._generation,), daemon=True
        )
        self._player.start()

    def _stop_player(self) -> None:
        self._playing.clear()
        if self._player is not None and self._player is not threading.current_thread():
            self._player.join(timeout=2)
        self._player = None

    def _play_loop(self, generation: int) -> None:
        """Plays from ``_t`` at the chosen speed; while the job runs, waits at the last final
        frame; stops at the end of a finished run."""
        last = time.monotonic()
        last_slider = 0.0
        shown = -1.0
        due = last  # when the next update is due
        while self._playing.is_set() and generation == self._generation:
            src = self.source
            if src is None:
                break
            now = time.monotonic()
            speed = float(self.speed.value.rstrip("x"))
            dt, last = now - last, now
            safe = src.safe_until()
            t = self._t + dt * speed
            if not src.finished:  # ease toward the last final frame instead of stopping at it
                t = min(t, self._t + max(safe - self._t, 0.0) * min(1.0, dt / FOLLOW_S))
            t = min(t, safe)
            if t != shown:
                self.show_time(t)
                shown = t
            if now - last_slider >= 1.0 / SLIDER_HZ:
                last_slider = now
                self._auto = True
                self.time.max = max(round(src.duration, 1), 0.1, float(self.time.max))
                value = min(round(t, 1), float(self.time.max))
                self._slider_sent.append(value)
                self.time.value = value
                self._auto = False
            if src.finished and t >= src.duration:
                break
            # an update every 1/FPS s on average: a late wake-up shortens the next sleep
            # (catching up one period at most)
            due = max(due + 1.0 / FPS, now)
            time.sleep(max(0.0, due - time.monotonic()))
        if generation == self._generation:
            self._playing.clear()

    def close_view(self) -> None:
        if self.view is not None:
            self.view.remove()
            self.view = None
        for n in self._nodes:
            n.remove()
        self._nodes = []
        self._remove_traces()
