"""The Gait tab: optimise a CPG gait (progress, live best-fitness plot), play it, load/save it."""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np
import viser
from viser import uplot

from studio.core import service
from studio.core.jobs import DONE, FINISHED, Job, JobManager
from studio.core.session import DesignSession
from studio.playback.gait import GaitFrames, gait_frames
from studio.playback.player import Player, Tick
from studio.ui.job_gate import JobGate
from studio.ui.metamodules import BodyView
from studio.ui.scene import DesignScene, seed_colour
from studio.ui.upload_toasts import UploadToasts
from studio.ui.view_geometry import centring_offset

DESIGN = "current design"
ROBOTS = ("PER", "PAR", "SRS", "SRZ", "module", "quad6", DESIGN)
SETTINGS = ("hybrid", "oscillation", "rotation", "hybrid-rotation")
PLAYBACK = ("Play", "Stop")
FPS = 25.0
"""Poses per second the gait player sends."""


class GaitPanel:
    """The Gait tab; gait jobs run on ``jobs``, the robot plays in the scene instead of the
    design."""

    def __init__(
        self,
        server: viser.ViserServer,
        session: DesignSession,
        scene: DesignScene,
        jobs: JobManager | None,
        toasts: UploadToasts | None = None,
    ) -> None:
        self.server = server
        self.session = session
        self.toasts = toasts
        self.scene = scene
        self.jobs = jobs
        gui = server.gui
        self.robot = gui.add_dropdown("Robot", ROBOTS, initial_value="PER")
        self.setting = gui.add_dropdown("Joint modes", SETTINGS, initial_value="oscillation")
        self.particles = gui.add_number("Particles", initial_value=12, min=2, max=200, step=1)
        self.iterations = gui.add_number("Iterations", initial_value=15, min=1, max=500, step=1)
        self.seed = gui.add_number("Seed", initial_value=0, min=0, step=1)
        self.start_button = gui.add_button("Start")
        self.cancel_button = gui.add_button("Cancel", disabled=True)
        self.gate = JobGate([self.start_button], cancel=self.cancel_button)
        self.progress = gui.add_progress_bar(0.0, visible=False)
        self.plot = gui.add_uplot(
            (np.array([0.0, 1.0]), np.array([0.0, 0.0])),
            ({"label": "iteration"}, {"label": "best cm/s", "stroke": "#1f77b4", "width": 2}),
            title="Best fitness",
            aspect=2.0,
            visible=False,
            scales={"x": {"time": False}},
        )
        self.play = gui.add_button_group("Playback", PLAYBACK)
        self.time = gui.add_slider(
            "Time (s)", min=0.0, max=1.0, step=0.04, initial_value=0.0, disabled=True
        )
        self.joint_plot = gui.add_uplot(
            (np.array([0.0, 1.0]), np.array([0.0, 0.0])),
            ({"label": "t (s)"}, {"label": "j1"}),
            title="Joint angles (rad)",
            aspect=2.0,
            visible=False,
            scales={"x": {"time": False}},
        )
        self.upload = gui.add_upload_button("Load gait file", mime_type="application/json")
        self.download = gui.add_button("Download gait")
        self.message = gui.add_markdown("")
        self.job_id: str | None = None
        self.record: dict[str, Any] | None = None
        self.frames: GaitFrames | None = None
        self.view: BodyView | None = None
        self.history: list[tuple[int, float]] = []
        """(iteration, best cm/s) of the running optimisation, as it reported them."""
        self.player = Player(self._new_loop, FPS, name="gait-player")
        self._last_plot = 0.0
        self.start_button.on_click(lambda _: self.start())
        self.cancel_button.on_click(lambda _: self.cancel())
        self.play.on_click(
            lambda ev: self.start_playback() if ev.target.value == "Play" else self.stop_playback()
        )
        self.time.on_update(lambda _: self._show_time(float(self.time.value)))
        self.upload.on_upload(self._on_upload)
        self.download.on_click(lambda ev: self._download(ev.client))

    def say(self, text: str) -> None:
        self.message.content = text

    # --- optimisation -------------------------------------------------------------------------
    def start(self) -> None:
        """Start a gait optimisation, unless one is running (a double click)."""
        self.gate.start(self._submit)

    def _submit(self) -> bool:
        if self.jobs is None:
            self.say("No job runner in this studio.")
            return False
        robot, what = self.robot.value, self.robot.value
        if robot == DESIGN:
            resolved = self._design_robot()
            if resolved is None:
                return False
            robot, what = resolved
        params = {
            "robot": robot,
            "mode": self.setting.value,
            "particles": int(self.particles.value),
            "iterations": int(self.iterations.value),
            "seed": int(self.seed.value),
            "duration": 6.0,
        }
        self.history = []
        self.progress.value = 0.0
        self.progress.visible = True
        self.plot.visible = True
        job = self.jobs.submit("gait", params, listener=self._on_progress)
        self.job_id = job.id
        self.say(f"Optimising a gait for {what} ({params['mode']}) ... job {job.id}")
        threading.Thread(target=self._wait, args=(self.jobs, job.id), daemon=True).start()
        return True

    def _design_robot(self) -> tuple[str, str] | None:
        """The current design's recipe as a structure file, or None (with a message) if the
        design has no valid recipe."""
        session = self.session
        with session.lock:
            outcome = session.current_outcome()
            name = session.design_name
            count = session.editor.count
        if outcome is None or not outcome.ok or outcome.recipe is None:
            why = (
                "it has no cells"
                if count == 0
                else (
                    outcome.error.get("message", "see the Recipe tab")  # type: ignore[union-attr]
                    if outcome is not None and outcome.error
                    else "its recipe is still being solved"
                )
            )
            self.say(
                f"**The current design cannot be a gait robot:** it has no valid recipe "
                f"({why}). Fix the design first."
            )
            return None
        try:
            path, ds = service.design_robot(outcome.recipe, name)
        except (ValueError, OSError) as exc:
            self.say(f"**The current design cannot be a gait robot:** {exc}")
            return None
        return path, (
            f"the current design **{name}** ({ds.modules} modules, {ds.joints} joints; built in "
            f"the recipe's configurations, {ds.turned} modules with turned joints)"
        )

    def cancel(self) -> None:
        if self.job_id is not None and self.jobs is not None:
            self.jobs.cancel(self.job_id)

    def _on_progress(self, job: Job, data: Any) -> None:
        self.progress.value = round(100.0 * job.progress, 1)
        if isinstance(data, dict) and "best_cm_s" in data:
            self.history.append((int(data["iteration"]), float(data["best_cm_s"])))
            now = time.monotonic()
            if now - self._last_plot > 0.2 or job.progress >= 1.0:
                self._last_plot = now
                it = np.array([h[0] for h in self.history], dtype=float)
                best = np.array([h[1] for h in self.history], dtype=float)
                if len(it) == 1:
                    it, best = np.array([0.0, it[0]]), np.array([best[0], best[0]])
                self.plot.data = (it, best)
            self.say(job.message)

    def _wait(self, jobs: JobManager, job_id: str) -> None:
        try:
            job = jobs.wait(job_id, None)
            while job.state not in FINISHED:
                job = jobs.wait(job_id, 1.0)
            self.progress.visible = False
            if job.state != DONE or job.result is None:
                self.say(f"Gait job {job.state}: {job.error or job.message}")
                return
            self.set_record(job.result)
        finally:
            self.gate.release()

    def set_record(self, record: dict[str, Any]) -> None:
        self.record = record
        val = record.get("validated", {})
        self.say(
            f"**{robot_label(record['robot'])} {record['mode']}**: {val.get('mean_cm_s', 0):.2f} ± "
            f"{val.get('spread_cm_s', 0):.2f} cm/s (validated from 10 perturbed starts). "
            "Press Play."
        )
        self.frames = None

    # --- files ------------------------------------------------------------------------------
    def load_file(self, content: bytes) -> bool:
        try:
            record = json.loads(content)
            if not isinstance(record, dict) or "robot" not in record or "joints" not in record:
                raise ValueError("not a gait file (needs 'robot' and 'joints')")
            frames = gait_frames(record)
        except (ValueError, KeyError, TypeError, UnicodeDecodeError) as exc:
            self.say(f"**Gait file refused:** {exc}")
            return False
        self.set_record(record)
        self.frames = frames
        self.say(f"Loaded gait for **{robot_label(record['robot'])}**. Press Play.")
        return True

    def _on_upload(self, event: viser.GuiEvent[viser.GuiUploadButtonHandle]) -> None:
        if not self.load_file(self.upload.value.content) and self.toasts is not None:
            reason = self.message.content.replace("**", "").split(":", 1)[-1].strip()
            self.toasts.refuse(event, self.upload, "Gait file refused", reason)

    def _download(self, client: viser.ClientHandle | None) -> None:
        if self.record is None:
            self.say("No gait yet: optimise or load one first.")
            return
        if client is not None:
            name = f"{robot_label(self.record['robot'])}-{self.record['mode']}.gait.json"
            client.send_file_download(
                name, json.dumps(self.record, indent=1).encode(), save_immediately=True
            )

    # --- playback ---------------------------------------------------------------------------
    def ensure_frames(self) -> bool:
        """The record's frames, a robot in the scene and the joint plot; False (with a message)
        while there is no gait."""
        if self.record is None:
            self.say("No gait yet: optimise or load one first.")
            return False
        if self.frames is None:
            self.frames = gait_frames(self.record)
        f = self.frames
        if self.view is not None:
            self.view.remove()
        self.view = BodyView(self.server, "/gait", f.kinds)
        self.time.max = float(f.times[-1])
        self.time.disabled = False
        series: list[uplot.Series] = [{"label": "t (s)"}]
        for i, n in enumerate(f.joint_names):
            label = n.split(".")[-1] if len(f.joint_names) <= 6 else n
            series.append({"label": label, "stroke": _colour(i), "width": 1.5})
        # the plot made in the Gait tab, updated in place (a plot added from this callback's
        # thread would land outside the tab, under every tab)
        with self.server.atomic():
            self.joint_plot.series = tuple(series)
            self.joint_plot.data = (f.times, *[f.joints[:, j] for j in range(f.joints.shape[1])])
            self.joint_plot.title = f"Joint angles (rad), {robot_label(f.robot)}"
            self.joint_plot.visible = True
        return True

    def start_playback(self) -> None:
        """Play the gait in a loop, in the scene instead of the design."""
        if not self.ensure_frames():
            return
        self.scene.set_visible(False)
        self.player.start()

    def stop_playback(self) -> None:
        """Stop playing and take the robot out of the scene (the design shows again)."""
        self.player.stop()
        view, self.view = self.view, None
        if view is not None:
            view.remove()
        self.scene.set_visible(True)

    def _new_loop(self) -> Tick:
        """A loop's tick: the gait from its start, over and over."""
        f = self.frames
        assert f is not None
        period = float(f.times[-1])
        t0 = time.monotonic()

        def tick(_dt: float) -> bool:
            t = (time.monotonic() - t0) % period
            self.time.value = round(t, 2)
            self._show_time(t)
            return True

        return tick

    def _show_time(self, t: float) -> None:
        f, view = self.frames, self.view
        if f is None or view is None:
            return
        i = int(np.clip(np.searchsorted(f.times, t), 0, len(f.times) - 1))
        view.update(f.pos[i] + centring_offset(f.pos[0], self.session.bounds), f.wxyz[i])


def robot_label(robot: str) -> str:
    """A robot's name for people: a structure file by its file name."""
    return Path(robot).name.removesuffix(".structure.json") if robot.endswith(".json") else robot


def _colour(i: int) -> str:
    r, g, b = seed_colour(i)
    return f"#{r:02x}{g:02x}{b:02x}"
