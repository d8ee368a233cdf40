"""The Room tab's build controls: strategy, world, faults, seed; the room and reshape jobs with
honest progress (seeds filled of the run's seeds, simulated time), Cancel, and the per-piece
results. The run itself is drawn by studio.ui.room_run.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from typing import Any

import numpy as np
import viser

from studio.core import service
from studio.core.job_kinds import WORLDS
from studio.core.jobs import DONE, FINISHED, Job, JobManager
from studio.core.room_jobs import MAX_FAIL, MUJOCO_ENGINE, mujoco_rooms_available
from studio.ui.job_gate import JobGate
from studio.ui.room_run import RoomRun
from studio.ui.scene import DesignScene

Done = Callable[[dict[str, Any] | None], None]
"""Called when a job ends, with its result (None when it failed or was cancelled)."""
NONE: str = "(none)"
RESULT_KEYS = ("kept_metamodules", "moved_metamodules", "moves_total", "moves_from_scratch")


def _cell(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:.1f}"
    if isinstance(value, list | tuple | dict):
        return str(len(value))
    return str(value)


def room_result_text(res: dict[str, Any]) -> str:
    """A finished room or reshape run in words, with a table of its pieces."""
    head = "**Built.**" if res.get("success") else "**Not built.**"
    figures = ", ".join(f"{k.replace('_', ' ')} {res[k]}" for k in RESULT_KEYS if k in res)
    lines = [
        f"{head} {res.get('seeds_filled', 0)} seeds filled; {figures}; "
        f"{res.get('collisions', 0)} collisions; simulated {res.get('sim_time_s', 0):.0f} s in "
        f"{res.get('wall_time_s', 0):.1f} s ({res.get('world', 'lattice')} world, "
        f"{res.get('fail', 0)} faults)."
    ]
    if res.get("failures"):
        lines.append(f"Failures: {res['failures']}")
    if res.get("deadlock"):
        lines.append(f"Dead-lock: {res['deadlock']}")
    pieces = res.get("pieces") or {}
    if isinstance(pieces, dict) and pieces:
        cols = sorted({k for p in pieces.values() if isinstance(p, dict) for k in p if k != "name"})
        table = ["| piece | " + " | ".join(c.replace("_", " ") for c in cols) + " |"]
        table.append("| --- " * (len(cols) + 1) + "|")
        for name, p in pieces.items():
            row = [_cell(p.get(c, "")) if isinstance(p, dict) else "" for c in cols]
            table.append(f"| {name} | " + " | ".join(row) + " |")
        lines.append("\n".join(table))
    return "\n\n".join(lines)


class RoomBuild:
    """Run options, the job buttons' job runner, progress, Cancel, results."""

    def __init__(
        self, server: viser.ViserServer, scene: DesignScene, jobs: JobManager | None
    ) -> None:
        gui = server.gui
        self.jobs = jobs
        strategies = service.assembly_strategies()
        first = "reserve" if "reserve" in strategies else strategies[0]
        self.strategy = gui.add_dropdown("Strategy", strategies, initial_value=first)
        self.world = gui.add_dropdown("World", WORLDS, initial_value="lattice")
        self.fail = gui.add_slider(
            "Faults", min=0, max=MAX_FAIL, step=1, initial_value=0,
            hint="metamodules that fail during the run (--fail N)",
        )  # fmt: skip
        self.seed = gui.add_number("Random seed", initial_value=0, step=1, min=0)
        self.assemble = gui.add_button("Assemble room")
        self.into = gui.add_dropdown("Reshape into", (NONE,), initial_value=NONE)
        self.reshape = gui.add_button("Reshape this piece")
        self.move = gui.add_button("Move piece here")
        self.cancel = gui.add_button("Cancel", disabled=True)
        self.progress = gui.add_progress_bar(0.0, visible=False)
        self.message = gui.add_markdown("")
        self.run = RoomRun(server, scene)
        self.results = gui.add_markdown("")
        self.job_id: str | None = None
        self.result: dict[str, Any] | None = None
        self.goal: np.ndarray | None = None
        self.cancel.on_click(lambda _: self.cancel_job())
        self.gate = JobGate(self.buttons, cancel=self.cancel)

    @property
    def busy(self) -> bool:
        return self.job_id is not None

    @property
    def buttons(self) -> tuple[viser.GuiButtonHandle, ...]:
        """The buttons that start a job (disabled while one runs)."""
        return (self.assemble, self.reshape, self.move)

    def say(self, text: str) -> None:
        self.message.content = text

    def options(self) -> dict[str, Any] | None:
        """strategy, world, seed, fail for a job; None (and a note) when the world is missing."""
        if self.world.value == "mujoco" and not mujoco_rooms_available():
            self.say(
                f"Rooms in the MuJoCo world are not in this build ({MUJOCO_ENGINE} is missing); "
                "choose lattice."
            )
            return None
        return {
            "strategy": self.strategy.value,
            "world": self.world.value,
            "seed": int(self.seed.value),
            "fail": int(self.fail.value),
        }

    def start(self, kind: str, params: dict[str, Any], goal: np.ndarray, done: Done) -> bool:
        """Submit a ``kind`` job; its poses stream into the scene, ``done`` hears how it ended."""
        if self.jobs is None:
            self.say("No job runner in this studio.")
            return False
        if not self.gate.claim():  # a double click: one job
            self.say("A room job is running: wait for it or cancel it.")
            return False
        self.run.close()  # the last run leaves: the room's pieces stand until this one streams
        self.goal = goal
        self.result = None
        self.results.content = ""
        try:
            job = self.jobs.submit(kind, params, listener=self._on_job)
        except BaseException:
            self.gate.release()
            raise
        self.job_id = job.id
        self._set_running(True)
        what = "the room" if kind == "room" else f"piece {params.get('piece')!r}"
        self.say(f"Building {what} ({params['strategy']}, {params['world']} world, "
                 f"{params['fail']} faults, seed {params['seed']}) ...")  # fmt: skip
        threading.Thread(target=self._wait, args=(self.jobs, job.id, done), daemon=True).start()
        return True

    def cancel_job(self) -> None:
        if self.jobs is not None and self.job_id is not None:
            self.jobs.cancel(self.job_id)

    def _set_running(self, running: bool) -> None:
        self.progress.value = 0.0
        self.progress.visible = running

    def _on_job(self, job: Job, data: Any) -> None:
        if job.id != self.job_id:
            return
        if isinstance(data, dict):
            if "record" in data:
                self.run.add(data["record"])
                return
            if "stream" in data:
                self.run.begin(data, self.goal)
                return
        value = round(100.0 * job.progress, 1)
        if value != self.progress.value:
            self.progress.value = value
        if job.message:
            self.say(f"Building: {job.message}")

    def _wait(self, jobs: JobManager, job_id: str, done: Done) -> None:
        job = jobs.wait(job_id, 1.0)
        while job.state not in FINISHED:
            job = jobs.wait(job_id, 1.0)
        ok = job.state == DONE and job.result is not None
        self.run.finish(job.result if ok else None)
        if ok:
            assert job.result is not None
            self.result = job.result
            self.results.content = room_result_text(job.result)
            self.say("Done: scrub the time slider or Play to replay it.")
        else:
            self.say(f"Room job {job.state}: {job.error or job.message}")
        self.job_id = None
        self._set_running(False)
        self.gate.release()
        done(job.result if ok else None)
