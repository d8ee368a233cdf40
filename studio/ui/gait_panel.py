"""The Gait tab: optimise a CPG gait (progress, live best-fitness plot), play it, load/save it."""

from __future__ import annotations

import json
import threading
import time
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from studio.core.jobs import DONE, FINISHED

if TYPE_CHECKING:
    from studio.playback.gait import GaitFrames
    from studio.ui.app import StudioUI

DESIGN = "current design"
ROBOTS = ("PER", "PAR", "SRS", "SRZ", "module", "quad6", DESIGN)
SETTINGS = ("hybrid", "oscillation", "rotation", "hybrid-rotation")


class GaitPanel:
    def __init__(self, ui: StudioUI) -> None:
        self.ui = ui
        gui = ui.server.gui
        self.robot = gui.add_dropdown("Robot", ROBOTS, initial_value="PER")
        self.setting = gui.add_dropdown("Joint modes", SETTINGS, initial_value="oscillation")
        self.particles = gui.add_number("Particles", initial_value=12, min=2, max=200, step=1)
        self.iterations = gui.add_number("Iterations", initial_value=15, min=1, max=500, step=1)
        self.seed = gui.add_number("Seed", initial_value=0, min=0, step=1)
        row = gui.add_button_group("Optimise", ("Start", "Cancel"))
        self.progress = gui.add_progress_bar(0.0, visible=False)
        self.plot = gui.add_uplot(
            (np.array([0.0, 1.0]), np.array([0.0, 0.0])),
            ({"label": "iteration"}, {"label": "best cm/s", "stroke": "#1f77b4", "width": 2}),
            title="Best fitness",
            aspect=2.0,
            visible=False,
            scales={"x": {"time": False}},
        )
        self.play = gui.add_button_group("Playback", ("Play", "Stop"))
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
        self.view = None
        self._history: list[tuple[int, float]] = []
        self._playing = threading.Event()
        self._last_plot = 0.0
        row.on_click(lambda ev: self.start() if ev.target.value == "Start" else self.cancel())
        self.play.on_click(
            lambda ev: self.start_playback() if ev.target.value == "Play" else self.stop_playback()
        )
        self.time.on_update(lambda _: self._show_time(float(self.time.value)))
        self.upload.on_upload(lambda _: self.load_file(self.upload.value.content))
        self.download.on_click(lambda ev: self._download(ev.client))

    def say(self, text: str) -> None:
        self.message.content = text

    # --- optimisation -------------------------------------------------------------------------
    def start(self) -> None:
        if self.ui.jobs is None:
            self.say("No job runner in this studio.")
            return
        robot, what = self.robot.value, self.robot.value
        if robot == DESIGN:
            resolved = self._design_robot()
            if resolved is None:
                return
            robot, what = resolved
        params = {
            "robot": robot,
            "mode": self.setting.value,
            "particles": int(self.particles.value),
            "iterations": int(self.iterations.value),
            "seed": int(self.seed.value),
            "duration": 6.0,
        }
        self._history = []
        self.progress.value = 0.0
        self.progress.visible = True
        self.plot.visible = True
        job = self.ui.jobs.submit("gait", params, listener=self._on_progress)  # type: ignore[attr-defined]
        self.job_id = job.id
        self.say(f"Optimising a gait for {what} ({params['mode']}) ... job {job.id}")
        threading.Thread(target=self._wait, args=(job.id,), daemon=True).start()

    def _design_robot(self) -> tuple[str, str] | None:
        """The current design's recipe as a structure file, or None (with a message) if the
        design has no valid recipe."""
        from studio.core import service

        ui = self.ui
        with ui.lock:
            outcome = ui.outcome if ui.recipe_is_current() else None
            name = ui.design_name
            count = ui.editor.count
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
        if self.job_id is not None and self.ui.jobs is not None:
            self.ui.jobs.cancel(self.job_id)  # type: ignore[attr-defined]

    def _on_progress(self, job, data) -> None:
        self.progress.value = round(100.0 * job.progress, 1)
        if isinstance(data, dict) and "best_cm_s" in data:
            self._history.append((int(data["iteration"]), float(data["best_cm_s"])))
            now = time.monotonic()
            if now - self._last_plot > 0.2 or job.progress >= 1.0:
                self._last_plot = now
                it = np.array([h[0] for h in self._history], dtype=float)
                best = np.array([h[1] for h in self._history], dtype=float)
                if len(it) == 1:
                    it, best = np.array([0.0, it[0]]), np.array([best[0], best[0]])
                self.plot.data = (it, best)
            self.say(job.message)

    def _wait(self, job_id: str) -> None:
        job = self.ui.jobs.wait(job_id, None)  # type: ignore[attr-defined]
        while job.state not in FINISHED:
            job = self.ui.jobs.wait(job_id, 1.0)  # type: ignore[attr-defined]
        self.progress.visible = False
        if job.state != DONE:
            self.say(f"Gait job {job.state}: {job.error or job.message}")
            return
        self.set_record(job.result)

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
            from studio.playback.gait import gait_frames

            frames = gait_frames(record)
        except (ValueError, KeyError, TypeError, UnicodeDecodeError) as exc:
            self.say(f"**Gait file refused:** {exc}")
            return False
        self.set_record(record)
        self.frames = frames
        self.say(f"Loaded gait for **{robot_label(record['robot'])}**. Press Play.")
        return True

    def _download(self, client) -> None:
        if self.record is None:
            self.say("No gait yet: optimise or load one first.")
            return
        if client is not None:
            name = f"{robot_label(self.record['robot'])}-{self.record['mode']}.gait.json"
            client.send_file_download(name, json.dumps(self.record, indent=1).encode())

    # --- playback ---------------------------------------------------------------------------
    def _ensure_frames(self) -> bool:
        if self.record is None:
            self.say("No gait yet: optimise or load one first.")
            return False
        if self.frames is None:
            from studio.playback.gait import gait_frames

            self.frames = gait_frames(self.record)
        f = self.frames
        if self.view is not None:
            self.view.remove()
        from studio.ui.metamodules import BodyView

        self.view = BodyView(self.ui.server, "/gait", f.kinds)
        self.time.max = float(f.times[-1])
        self.time.disabled = False
        series = [{"label": "t (s)"}] + [
            {
                "label": n.split(".")[-1] if len(f.joint_names) <= 6 else n,
                "stroke": _colour(i),
                "width": 1.5,
            }
            for i, n in enumerate(f.joint_names)
        ]
        # the plot made in the Gait tab, updated in place (a plot added from this callback's
        # thread would land outside the tab, under every tab)
        with self.ui.server.atomic():
            self.joint_plot.series = tuple(series)
            self.joint_plot.data = (f.times, *[f.joints[:, j] for j in range(f.joints.shape[1])])
            self.joint_plot.title = f"Joint angles (rad), {robot_label(f.robot)}"
            self.joint_plot.visible = True
        return True

    def start_playback(self) -> None:
        if not self._ensure_frames():
            return
        self.ui.scene.set_visible(False)
        self._playing.set()
        threading.Thread(target=self._play_loop, daemon=True).start()

    def stop_playback(self) -> None:
        """Stop playing and take the robot out of the scene (the design shows again)."""
        self._playing.clear()
        view, self.view = self.view, None
        if view is not None:
            view.remove()
        self.ui.scene.set_visible(True)

    def _play_loop(self) -> None:
        f = self.frames
        assert f is not None
        t0 = time.monotonic()
        while self._playing.is_set():
            t = (time.monotonic() - t0) % float(f.times[-1])
            self.time.value = round(t, 2)
            self._show_time(t)
            time.sleep(1 / 25)

    def _show_time(self, t: float) -> None:
        f, view = self.frames, self.view
        if f is None or view is None:
            return
        i = int(np.clip(np.searchsorted(f.times, t), 0, len(f.times) - 1))
        b = self.ui.bounds
        offset = np.array([b.nx / 2, b.ny / 2, 0.0]) - np.r_[f.pos[0, :, :2].mean(axis=0), 0.0]
        view.update(f.pos[i] + offset, f.wxyz[i])


def robot_label(robot: str) -> str:
    """A robot's name for people: a structure file by its file name."""
    return Path(robot).name.removesuffix(".structure.json") if robot.endswith(".json") else robot


def _colour(i: int) -> str:
    from studio.ui.scene import seed_colour

    r, g, b = seed_colour(i)
    return f"#{r:02x}{g:02x}{b:02x}"
