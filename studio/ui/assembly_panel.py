"""The Assemble tab: strategy, world and seed; Assemble runs a job whose poses stream into the
scene while it is computed; then a timeline to scrub and replay, foot traces, result figures.

The job (studio.core.job_kinds) streams a header and then lattice TransitionRecords or MuJoCo
frames; they fill a frame source (studio.playback.pose_stream) that a player
(studio.playback.player) draws at up to 80 updates/s, never ahead of the last final frame. All
parts are one batched mesh (studio.ui.assembly_view), so a frame is one node update whatever the
number of metamodules.
"""

from __future__ import annotations

import functools
import threading
import time
from collections import deque
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import viser

from studio.core import service
from studio.core.editor import Cell, counted
from studio.core.job_kinds import WORLDS, mujoco_world_available
from studio.core.jobs import DONE, FINISHED, RUNNING, Job, JobManager
from studio.core.session import DesignSession
from studio.playback.assembly import AssemblyTimeline
from studio.playback.player import Player, Tick
from studio.playback.pose_stream import LatticeFrames, SampledFrames
from studio.ui.assembly_view import AssemblyView
from studio.ui.job_gate import JobGate
from studio.ui.metamodules import PartsView
from studio.ui.scene import DesignScene

SPEEDS = ("10x", "30x", "100x", "1x")
BEST_STRATEGY = "reserve"
REPLAY = ("Play", "Pause", "Close")
ReplayAction = Literal["Play", "Pause", "Close"]
FPS = 80.0
"""Poses per second the player sends, about twice what a software-rendered browser draws: a
browser shows the newest pose at each frame it draws, and poses arriving out of phase with its
frames leave frames without a new pose (docs/studio.md, "Where a software-rendered frame goes").
Poses a browser has no frame for are dropped."""
FOLLOW_S = 1.0
"""Time constant (s) with which the player, while the run is computed, closes its gap to the last
final frame, so poses keep moving smoothly instead of waiting and jumping record by record."""
SLIDER_HZ = 5.0
"""How often the player moves the time slider (each move is a GUI message to every client)."""
NO_MUJOCO = (
    "*MuJoCo world: not available in this build ({module} is missing); the lattice world "
    "runs instead.*"
)


def result_figures(res: dict[str, Any], waited_s: float | None = None) -> str:
    """The result in words (also used by tests and the API docs); ``waited_s``: the wall time
    from Assemble to the result, which counts the build order's search before the run."""
    ok = "**Built.**" if res.get("success") else "**Not built.**"
    lines = [
        f"{ok} {counted(res.get('seeds_filled', 0), 'seed')} filled; "
        f"{res.get('moves_total', 0)} moves "
        f"({', '.join(str(m) for m in res.get('moves_per_metamodule', []))} per metamodule); "
        f"{res.get('collisions', 0)} collisions; simulated {res.get('sim_time_s', 0):.0f} s "
        f"in {res.get('wall_time_s', 0):.2f} s ({res.get('world', 'lattice')} world)"
        + ("." if waited_s is None else f"; {waited_s:.1f} s from Assemble to this result."),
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
    if not res.get("success"):
        lines.append(what_to_try(res))
    if res.get("recipe_changed"):
        seeds = len((res.get("recipe") or {}).get("seeds", []))
        lines.append(
            "The design's recipe has no order in which every seed can be reached from the "
            f"floor, so the metamodules built another cover of the same cells ({seeds} seeds; "
            "`roombots recipe --for-assembly` writes it to a file)."
        )
    return "\n\n".join(lines)


def cells_key(cells: Any) -> tuple[Cell, ...]:
    """Cells as a sorted tuple of int triples: a seed's cells in any order give one key."""
    return tuple(sorted((int(c[0]), int(c[1]), int(c[2])) for c in cells))


def seed_cells_index(recipe_json: dict[str, Any]) -> dict[tuple[Cell, ...], int]:
    """A recipe document's seeds: order by (sorted) cells."""
    return {cells_key(s["cells"]): int(s["order"]) for s in recipe_json.get("seeds", [])}


def best_strategy(strategies: tuple[str, ...]) -> str:
    """The strategy the Assemble tab starts with: the project's best (``reserve``: Table I and
    the templates in docs/assembly.md), as the command line's default is."""
    return BEST_STRATEGY if BEST_STRATEGY in strategies else strategies[0]


def what_to_try(res: dict[str, Any]) -> str:
    """What a run that did not build may build with instead, in words."""
    tries = []
    if res.get("strategy") != BEST_STRATEGY:
        tries.append(f"the **{BEST_STRATEGY}** strategy (the project's best)")
    tries.append("another random seed")
    if res.get("world") == "mujoco":
        tries.append("the lattice world")
    return "Try " + ", ".join(tries[:-1]) + (" or " if len(tries) > 1 else "") + tries[-1] + "."


@dataclass
class _LoopState:
    """What one replay loop keeps between its ticks."""

    shown: float = -1.0
    """The simulated time it drew last (s)."""
    slider_at: float = 0.0
    """When it moved the time slider last (time.monotonic, s)."""


class AssemblyPanel:
    """The Assemble tab; ``start`` runs an assembly job of the session's current recipe."""

    def __init__(
        self,
        server: viser.ViserServer,
        session: DesignSession,
        scene: DesignScene,
        jobs: JobManager | None,
    ) -> None:
        self.session = session
        self.jobs = jobs
        self.assembly_view = AssemblyView(server, scene)
        gui = server.gui
        strategies = service.assembly_strategies()
        self.strategy = gui.add_dropdown(
            "Strategy", strategies, initial_value=best_strategy(strategies)
        )
        self.world = gui.add_dropdown("World", WORLDS, initial_value="lattice")
        self.mujoco = mujoco_world_available()
        self.world_note = gui.add_markdown(
            "" if self.mujoco else NO_MUJOCO.format(module="sim.assembly.world")
        )
        self.seed = gui.add_number("Random seed", initial_value=0, step=1, min=0)
        self.button = gui.add_button("Assemble")
        self.gate = JobGate([self.button])
        self.progress = gui.add_progress_bar(0.0, visible=False)
        self.message = gui.add_markdown("")
        self.play = gui.add_button_group("Replay", REPLAY)
        self.speed = gui.add_dropdown("Speed", SPEEDS, initial_value="30x")
        self.time = gui.add_slider(
            "Time (s)", min=0.0, max=1.0, step=0.1, initial_value=0.0, disabled=True
        )
        self.traces = gui.add_checkbox("Foot traces", initial_value=True)
        self.job_id: str | None = None
        self.result: dict[str, Any] | None = None
        self.source: LatticeFrames | SampledFrames | None = None
        """The frames being drawn: filled by the running job, complete once it is done."""
        self.timeline: AssemblyTimeline | None = None
        """The lattice timeline of the finished run (foot traces, replay checks)."""
        self.player = Player(self._new_loop, FPS, name="assembly-player")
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
        self._pressed = 0.0
        self._header_message: str | None = None
        """The job's message when its stream began (the search before the run)."""
        """When Assemble started the job shown (time.monotonic, s)."""
        self._assembled: tuple[int, str] | None = None
        """The design revision and type of the run shown (None while none is)."""
        self._goal: np.ndarray | None = None
        self._seed_cells: dict[tuple[Cell, ...], int] = {}
        """The run's recipe: each seed's order by its (sorted) cells."""
        self._seed_of: dict[int, int] = {}
        """Metamodule -> the seed it stands on, as far as the run has come."""
        """The cells of the recipe being assembled (the floor is drawn under starts and goal)."""
        self._auto = False
        self._slider_sent: deque[float] = deque(maxlen=50)
        """The values the player gave the slider lately (clients echo them back, late)."""
        self.button.on_click(lambda _: self.start())
        self.play.on_click(lambda ev: self.replay(ev.target.value))  # type: ignore[arg-type]
        self.time.on_update(lambda _: self._on_slider())
        self.traces.on_update(lambda _: self._show_traces())
        self.world.on_update(lambda _: self._world_note())

    @property
    def view(self) -> PartsView | None:
        """The parts in the scene (None while no run is shown)."""
        return self.assembly_view.parts

    def say(self, text: str) -> None:
        self.message.content = text

    def _world_note(self) -> None:
        if self.world.value == "mujoco" and not self.mujoco:
            self.say("The MuJoCo assembly world is not in this build; choose lattice.")

    # --- the job ------------------------------------------------------------------------------
    def start(self) -> None:
        """Start an assembly of the current recipe, unless one is running (a double click)."""
        self.gate.start(self._submit)

    def _submit(self) -> bool:
        outcome = self.session.current_outcome()
        if outcome is None or not outcome.ok or outcome.recipe_json is None:
            self.say("No recipe to assemble: fix the design first (see the recipe above).")
            return False
        if self.jobs is None:
            self.say("No job runner in this studio.")
            return False
        if self.world.value == "mujoco" and not self.mujoco:
            self._world_note()
            return False
        self.player.stop()
        params = {
            "recipe": outcome.recipe_json,
            "strategy": self.strategy.value,
            "world": self.world.value,
            "seed": int(self.seed.value),
        }
        self._computing = True
        with self.session.lock:
            self._assembled = (self.session.editor.revision, self.session.type_name)
        self._goal = np.array([c for seed in outcome.recipe.seeds for c in seed.cells], float)
        self._seed_cells = seed_cells_index(outcome.recipe_json)
        self._seed_of = {}
        self.timeline = None
        self.result = None
        self.streamed = 0
        self.frames_while_computing = 0
        self.latest_while_computing = 0.0
        self._pressed = time.monotonic()
        self._header_message = None
        job = self.jobs.submit("assembly", params, listener=self._on_progress)
        self.job_id = job.id
        self.progress.value = 0.0
        self.progress.visible = True
        self.time.value = 0.0  # the last run's length is not this one's
        self.time.max = 1.0
        self.time.disabled = True
        self.say(
            f"Assembling {counted(len(outcome.recipe.seeds), outcome.type_name + ' metamodule')} "
            f"({self.strategy.value}, {self.world.value}, seed {int(self.seed.value)}) ..."
        )
        threading.Thread(target=self._wait, args=(self.jobs, job.id), daemon=True).start()
        return True

    def _on_progress(self, job: Job, data: Any) -> None:
        if job.id != self.job_id:
            return
        if isinstance(data, dict):
            if "record" in data and self.source is not None:
                self.source.add(data["record"])  # type: ignore[union-attr]
                self.streamed += 1
                self._placed([data["record"]])
                return
            if "frame" in data and isinstance(self.source, SampledFrames):
                self.source.add(*data["frame"])
                self.streamed += 1
                return
            if "stream" in data:
                self._header_message = job.message
                self._begin_stream(data)
                return
        value = round(100.0 * job.progress, 1)
        if value != self.progress.value:
            self.progress.value = value
        if job.message:
            self.say(self._progress_text(job))

    def _progress_text(self, job: Job) -> str:
        """The job's message with the time since Assemble and, once seeds are being filled,
        about how long is left at the pace so far."""
        waited = time.monotonic() - self._pressed
        what = job.message
        src = self.source
        if what == self._header_message and src is not None and src.duration > 0:
            # the build order was found before the stream began: the run is what goes on now
            what = f"building, {src.duration:.0f} s simulated"
        left = ""
        if 0.05 <= job.progress < 1.0:
            left = f", about {waited * (1.0 - job.progress) / job.progress:.0f} s left"
        return f"Assembling: {what} ({waited:.0f} s{left})"

    def _begin_stream(self, header: dict[str, Any]) -> None:
        lattice = LatticeFrames(header["type"], header["starts"])
        if header["stream"] == "lattice":
            source: LatticeFrames | SampledFrames = lattice
        else:  # until the physics samples, the parts stand where they start, on the floor
            start = lattice.frame(0.0) if len(header["starts"]) else None
            source = SampledFrames(tuple(header["parts"]), start=start)
        self._open_view(source, header["starts"])
        self._t = 0.0
        self.player.start()

    def _wait(self, jobs: JobManager, job_id: str) -> None:
        try:
            job = jobs.wait(job_id, 1.0)
            while job.state not in FINISHED:
                if job.state == RUNNING and job.id == self.job_id:
                    self.say(self._progress_text(job))  # a long step still counts its seconds
                job = jobs.wait(job_id, 1.0)
            self._computing = False
            self.progress.visible = False
            if job.state != DONE or job.result is None:
                if self.source is not None:
                    self.source.finish()
                self.say(f"Assembly {job.state}: {job.error or job.message}")
                return
            self.show_result(job.result, time.monotonic() - self._pressed)
        finally:
            self.gate.release()

    # --- the scene ----------------------------------------------------------------------------
    def _open_view(self, source: LatticeFrames | SampledFrames, starts: list[dict]) -> None:
        self.close_view()
        self.source = source
        first = source.frame(0.0) if len(starts) else None
        self.assembly_view.open(source.kinds, starts, self._goal, first)

    def show_result(self, res: dict[str, Any], waited_s: float | None = None) -> None:
        """The finished run: figures, timeline and traces (also for a result given directly)."""
        self.result = res
        if self.source is None or not self._stream_matches(res):
            self.player.stop()
            self._open_view(LatticeFrames.from_result(res), res.get("starts") or [])
        source = self.source
        assert source is not None
        source.finish(res)
        tl = AssemblyTimeline(res["type"], res)
        self.time.max = max(round(max(tl.duration, source.duration), 1), 0.1)
        self.time.disabled = False
        self.say(result_figures(res, waited_s))
        if "recipe" in res:  # the run built another cover of the same cells
            self._seed_cells = seed_cells_index(res["recipe"])
        self._seed_of = {}
        self._placed(res.get("trace") or [])
        self._show_traces(tl)
        self.timeline = tl  # last: readers seeing a timeline also see its figures and traces

    def _stream_matches(self, res: dict[str, Any]) -> bool:
        src = self.source
        n = len(res.get("starts") or [])
        return src is not None and not src.finished and len(src.kinds) == 8 * n

    def _show_traces(self, timeline: AssemblyTimeline | None = None) -> None:
        """Each metamodule's foot trace as a ribbon in its seed colour (one mesh each), of
        ``timeline`` (default: the current one)."""
        tl = self.timeline if timeline is None else timeline
        if tl is None or not self.traces.value:
            self.assembly_view.remove_traces()
            return
        self.assembly_view.show_traces(tl.foot_traces(), self._seed_of)

    def _placed(self, records: list[dict[str, Any]]) -> None:
        """Metamodules whose move left them on a seed's cells take that seed's colour."""
        changed = False
        for rec in records:
            seed = self._seed_cells.get(cells_key(rec.get("cells_after") or []))
            m = int(rec.get("metamodule", -1))
            if seed is not None and self._seed_of.get(m) != seed:
                self._seed_of[m] = seed
                changed = True
        if changed:
            self.assembly_view.colour_by_seed(self._seed_of)

    def _on_slider(self) -> None:
        v = float(self.time.value)
        if self._auto or self.player.playing:
            # while playing, the slider follows the player; browsers echo its moves back late
            # (every client, each a different value), which must not move the scene as well
            return
        if any(abs(v - x) < 1e-9 for x in self._slider_sent):
            return
        self.show_time(v)

    def show_time(self, t: float) -> None:
        """Draw the run at simulated time ``t`` (s), or the latest final time before it."""
        view = self.assembly_view.parts
        if self.source is None or view is None:
            return
        t = min(t, self.source.safe_until())
        self._t = t
        before = view.changed
        view.update(*self.source.frame(t))
        self.frames_shown += 1
        self.poses_shown += view.changed - before  # a still scene sends no new pose
        if self._computing:
            self.frames_while_computing += 1
            self.latest_while_computing = max(self.latest_while_computing, t)

    def close_view(self) -> None:
        self.assembly_view.close()

    # --- playing ------------------------------------------------------------------------------
    def replay(self, which: ReplayAction) -> None:
        """What the Replay buttons do: Play (from the start once a finished run was played to
        its end), Pause, or Close (the run leaves the scene, the design shows again)."""
        if which == "Play" and self.source is not None:
            if self.source.finished and self._t >= self.source.duration:
                self._t = 0.0
            self.player.start()
        elif which == "Play":
            self.say("Nothing to replay: press Assemble first.")
        elif which == "Pause":
            self.player.pause()
        elif which == "Close":
            self.close_run()

    def close_run(self) -> None:
        """The run leaves the scene and the panel (figures, timeline, slider); the design
        shows again."""
        self.player.stop()
        self.close_view()
        self.assembly_view.show_design()
        self.source = None
        self.timeline = None
        self.result = None
        self._assembled = None
        self._t = 0.0
        self.say("")
        self.time.value = 0.0
        self.time.max = 1.0
        self.time.disabled = True

    def on_design_change(self, scene: bool) -> None:
        """A session listener: a run of another design (or type) than the one now designed
        leaves, unless it is still being computed."""
        if self._computing or self._assembled is None:
            return
        with self.session.lock:
            now = (self.session.editor.revision, self.session.type_name)
        if now != self._assembled:
            self.close_run()

    def _new_loop(self) -> Tick:
        return functools.partial(self._tick, _LoopState())

    def _tick(self, loop: _LoopState, dt: float) -> bool:
        """Plays on from ``_t`` at the chosen speed; while the job runs, eases toward the last
        final frame; False at the end of a finished run."""
        src = self.source
        if src is None:
            return False
        now = time.monotonic()
        speed = float(self.speed.value.rstrip("x"))
        safe = src.safe_until()
        t = self._t + dt * speed
        if not src.finished:  # ease toward the last final frame instead of stopping at it
            t = min(t, self._t + max(safe - self._t, 0.0) * min(1.0, dt / FOLLOW_S))
        t = min(t, safe)
        if t != loop.shown:
            self.show_time(t)
            loop.shown = t
        if now - loop.slider_at >= 1.0 / SLIDER_HZ:
            loop.slider_at = now
            self._move_slider(src.duration, t)
        return not (src.finished and t >= src.duration)

    def _move_slider(self, duration: float, t: float) -> None:
        self._auto = True
        self.time.max = max(round(duration, 1), 0.1, float(self.time.max))
        value = min(round(t, 1), float(self.time.max))
        self._slider_sent.append(value)
        self.time.value = value
        self._auto = False
