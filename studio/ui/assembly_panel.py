"""The Assemble tab: strategy, world and seed; Assemble runs a job; then a timeline to replay.

The job (planner.assembly.run_assembly in the job pool) reports seeds filled as progress; its
result (figures and the full trace) is replayed here with the hemisphere meshes, the foot traces
of every metamodule (paper Fig. 6) and the result figures.
"""

from __future__ import annotations

import threading
import time
from typing import TYPE_CHECKING, Any

import numpy as np

from studio import service
from studio.jobs import DONE, FINISHED
from studio.ui.scene import seed_colour

if TYPE_CHECKING:
    from studio.assembly_playback import AssemblyTimeline
    from studio.ui.app import StudioUI

WORLDS = ("lattice", "mujoco")
SPEEDS = ("10x", "30x", "100x", "1x")


def result_figures(res: dict[str, Any]) -> str:
    """The result in words (also used by tests and the API docs)."""
    ok = "**Built.**" if res.get("success") else "**Not built.**"
    lines = [
        f"{ok} {res.get('seeds_filled', 0)} seeds filled; {res.get('moves_total', 0)} moves "
        f"({', '.join(str(m) for m in res.get('moves_per_metamodule', []))} per metamodule); "
        f"{res.get('collisions', 0)} collisions; simulated {res.get('sim_time_s', 0):.0f} s "
        f"in {res.get('wall_time_s', 0):.2f} s.",
    ]
    if res.get("deadlock"):
        lines.append(f"Dead-lock: {res['deadlock']}")
    return "\n\n".join(lines)


class AssemblyPanel:
    def __init__(self, ui: StudioUI) -> None:
        self.ui = ui
        gui = ui.server.gui
        strategies = service.assembly_strategies()
        self.strategy = gui.add_dropdown("Strategy", strategies, initial_value=strategies[0])
        self.world = gui.add_dropdown("World", WORLDS, initial_value="lattice")
        self.seed = gui.add_number("Random seed", initial_value=0, step=1, min=0)
        self.button = gui.add_button("Assemble")
        self.progress = gui.add_progress_bar(0.0, visible=False)
        self.message = gui.add_markdown("")
        self.play = gui.add_button_group("Replay", ("Play", "Pause", "Close"))
        self.speed = gui.add_dropdown("Speed", SPEEDS, initial_value="30x")
        self.time = gui.add_slider("Time (s)", min=0.0, max=1.0, step=0.1, initial_value=0.0,
                                   disabled=True)
        self.traces = gui.add_checkbox("Foot traces", initial_value=True)
        self.job_id: str | None = None
        self.result: dict[str, Any] | None = None
        self.timeline: AssemblyTimeline | None = None
        self.view = None
        self._nodes: list[Any] = []
        self._playing = threading.Event()
        self.frames_shown = 0
        self.button.on_click(lambda _: self.start())
        self.play.on_click(lambda ev: self._replay(ev.target.value))
        self._auto = False
        self.time.on_update(lambda _: None if self._auto else self.show_time(float(self.time.value)))
        self.traces.on_update(lambda _: self._show_traces())

    def say(self, text: str) -> None:
        self.message.content = text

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
        params = {"recipe": outcome.recipe_json, "strategy": self.strategy.value,
                  "world": self.world.value, "seed": int(self.seed.value)}
        job = ui.jobs.submit("assembly", params, listener=self._on_progress)  # type: ignore[attr-defined]
        self.job_id = job.id
        self.progress.value = 0.0
        self.progress.visible = True
        self.say(f"Assembling {len(outcome.recipe.seeds)} {outcome.type_name} metamodules "
                 f"({self.strategy.value}, seed {int(self.seed.value)}) ...")
        threading.Thread(target=self._wait, args=(job.id,), daemon=True).start()

    def _on_progress(self, job, data) -> None:
        self.progress.value = round(100.0 * job.progress, 1)
        if job.message:
            self.say(f"Assembling: {job.message}")

    def _wait(self, job_id: str) -> None:
        jobs = self.ui.jobs
        job = jobs.wait(job_id, 1.0)  # type: ignore[attr-defined]
        while job.state not in FINISHED:
            job = jobs.wait(job_id, 1.0)  # type: ignore[attr-defined]
        self.progress.visible = False
        if job.state != DONE:
            self.say(f"Assembly {job.state}: {job.error or job.message}")
            return
        self.show_result(job.result)

    # --- the result ---------------------------------------------------------------------------
    def show_result(self, res: dict[str, Any]) -> None:
        from studio.assembly_playback import AssemblyTimeline
        from studio.ui.metamodules import MetamoduleView

        self.result = res
        tl = AssemblyTimeline(res["type"], res)
        self.close_view()
        self.timeline = None
        self.view = MetamoduleView(self.ui.server, "/assembly/mm", res["type"], tl.n)
        lo, hi = tl.extent()
        b = self.ui.bounds
        lo = np.minimum(lo, 0) - 2
        hi = np.maximum(hi, [b.nx, b.ny, 0]) + 2
        self._nodes.append(self.ui.server.scene.add_box(
            "/assembly/floor", color=(215, 218, 222), dimensions=(hi[0] - lo[0], hi[1] - lo[1],
            0.08), position=((hi[0] + lo[0]) / 2, (hi[1] + lo[1]) / 2, -0.06),
            cast_shadow=False,
        ))
        self.time.max = max(round(tl.duration, 1), 0.1)
        self.time.disabled = False
        self.ui.scene.set_visible(False)
        self.view.update(*tl.poses(0.0))
        self.say(result_figures(res))
        self.timeline = tl  # last: readers seeing a timeline also see its figures
        self._show_traces()

    def _show_traces(self) -> None:
        node = getattr(self, "_trace_node", None)
        if node is not None:
            node.remove()
            self._trace_node = None
        if self.timeline is None or not self.traces.value:
            return
        segs, cols = [], []
        for m, pts in enumerate(self.timeline.foot_traces()):
            if len(pts) < 2:
                continue
            p = pts + np.array([0.0, 0.0, 0.02])
            segs.append(np.stack([p[:-1], p[1:]], axis=1))
            cols.append(np.tile(np.array(seed_colour(m), np.uint8), (len(p) - 1, 2, 1)))
        if segs:
            self._trace_node = self.ui.server.scene.add_line_segments(
                "/assembly/traces", points=np.concatenate(segs).astype(np.float32),
                colors=np.concatenate(cols), thickness=3.0, thickness_units="screen",
            )

    def show_time(self, t: float) -> None:
        if self.timeline is None or self.view is None:
            return
        rot, pos = self.timeline.poses(t)
        self.view.update(rot, pos)
        self.frames_shown += 1

    def _replay(self, which: str) -> None:
        if which == "Play" and self.timeline is not None and not self._playing.is_set():
            self._playing.set()
            threading.Thread(target=self._play_loop, daemon=True).start()
        elif which == "Pause":
            self._playing.clear()
        elif which == "Close":
            self._playing.clear()
            self.close_view()
            self.ui.scene.set_visible(True)

    def _play_loop(self, fps: float = 30.0) -> None:
        tl = self.timeline
        assert tl is not None
        speed = float(self.speed.value.rstrip("x"))
        t = float(self.time.value)
        if t >= tl.duration:
            t = 0.0
        last = time.monotonic()
        while self._playing.is_set() and t <= tl.duration:
            now = time.monotonic()
            t += (now - last) * speed
            last = now
            self.show_time(min(t, tl.duration))
            self._auto = True
            self.time.value = round(min(t, tl.duration), 1)
            self._auto = False
            time.sleep(max(0.0, 1.0 / fps - (time.monotonic() - now)))
        self._playing.clear()

    def close_view(self) -> None:
        if self.view is not None:
            self.view.remove()
            self.view = None
        for n in self._nodes:
            n.remove()
        self._nodes = []
        node = getattr(self, "_trace_node", None)
        if node is not None:
            node.remove()
            self._trace_node = None

