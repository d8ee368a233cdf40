"""A room job's run in the scene, streamed while it is computed and replayed after, as the
Assemble tab shows an assembly: the job's header and lattice records fill a LatticeFrames source
(studio.playback.pose_stream) that a Player draws into an AssemblyView (every part one batched
mesh), never ahead of the last final frame and easing toward it; a time slider to scrub and
Play/Pause once the run is done.
"""

from __future__ import annotations

import functools
import time
from collections import deque
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
import viser

from studio.playback.player import Player, Tick
from studio.playback.pose_stream import LatticeFrames
from studio.ui.assembly_panel import FOLLOW_S, FPS, SLIDER_HZ, SPEEDS
from studio.ui.assembly_view import AssemblyView
from studio.ui.scene import DesignScene

REPLAY = ("Play", "Pause")
ReplayAction = Literal["Play", "Pause"]


@dataclass
class _LoopState:
    shown: float = -1.0
    """The simulated time it drew last (s)."""
    slider_at: float = 0.0
    """When it moved the time slider last (time.monotonic, s)."""


class RoomRun:
    """The run of the latest room job: its widgets (replay, speed, time) and its scene nodes."""

    def __init__(self, server: viser.ViserServer, scene: DesignScene) -> None:
        gui = server.gui
        self.view = AssemblyView(server, scene)
        self.play = gui.add_button_group("Replay", REPLAY)
        self.speed = gui.add_dropdown("Speed", SPEEDS, initial_value="30x")
        self.time = gui.add_slider(
            "Time (s)", min=0.0, max=1.0, step=0.1, initial_value=0.0, disabled=True
        )
        self.source: LatticeFrames | None = None
        self.player = Player(self._new_loop, FPS, name="room-player")
        self.computing = False
        self.streamed = 0
        """Records received from the running job."""
        self.frames_while_computing = 0
        """Frames drawn before the job finished."""
        self._t = 0.0
        self._auto = False
        self._slider_sent: deque[float] = deque(maxlen=50)
        self.play.on_click(lambda ev: self.replay(ev.target.value))  # type: ignore[arg-type]
        self.time.on_update(lambda _: self._on_slider())

    @property
    def showing(self) -> bool:
        return self.view.parts is not None

    def begin(self, header: dict[str, Any], goal: np.ndarray | None) -> None:
        """A job's stream header (type, starts): its metamodules in the scene, playing."""
        self.player.stop()
        self.computing = True
        self.streamed = 0
        self.frames_while_computing = 0
        self.time.disabled = True
        self.source = LatticeFrames(header["type"], header["starts"])
        first = self.source.frame(0.0) if header["starts"] else None
        self.view.open(self.source.kinds, header["starts"], goal, first)
        self._t = 0.0
        self.player.start()

    def add(self, record: dict[str, Any]) -> None:
        if self.source is not None and not self.source.finished:
            self.source.add(record)
            self.streamed += 1

    def finish(self, result: dict[str, Any] | None) -> None:
        """The job ended: with its ``result`` (the whole trace) the run can be scrubbed; without
        (failed, cancelled) what streamed stays to look at."""
        self.computing = False
        fresh = self.source is None or self.source.finished
        if result is not None and result.get("starts") is not None and fresh:
            self.player.stop()
            self.source = LatticeFrames.from_result(result)
            self.view.open(self.source.kinds, result["starts"], None)
        if self.source is None:
            return
        self.source.finish(result)
        self.time.max = max(round(self.source.duration, 1), 0.1)
        self.time.disabled = False
        self.player.start()

    def close(self) -> None:
        """Remove the run's metamodules from the scene (the room view draws the room again)."""
        self.player.stop()
        self.view.close()
        self.source = None

    def replay(self, which: ReplayAction) -> None:
        if which == "Play" and self.source is not None:
            if self.source.finished and self._t >= self.source.duration:
                self._t = 0.0
            self.player.start()
        elif which == "Pause":
            self.player.pause()

    def _on_slider(self) -> None:
        v = float(self.time.value)
        if self._auto or self.player.playing:
            return  # the slider follows the player; browsers echo its moves back late
        if any(abs(v - x) < 1e-9 for x in self._slider_sent):
            return
        self.show_time(v)

    def show_time(self, t: float) -> None:
        """Draw the run at simulated time ``t`` (s), or the latest final time before it."""
        parts = self.view.parts
        if self.source is None or parts is None:
            return
        t = min(t, self.source.safe_until())
        self._t = t
        parts.update(*self.source.frame(t))
        if self.computing:
            self.frames_while_computing += 1

    def _new_loop(self) -> Tick:
        return functools.partial(self._tick, _LoopState())

    def _tick(self, loop: _LoopState, dt: float) -> bool:
        """As the Assemble tab's player: on from ``_t`` at the chosen speed, easing toward the
        last final frame while the job runs; False at the end of a finished run."""
        src = self.source
        if src is None:
            return False
        now = time.monotonic()
        safe = src.safe_until()
        t = self._t + dt * float(self.speed.value.rstrip("x"))
        if not src.finished:
            t = min(t, self._t + max(safe - self._t, 0.0) * min(1.0, dt / FOLLOW_S))
        t = min(t, safe)
        if t != loop.shown:
            self.show_time(t)
            loop.shown = t
        if now - loop.slider_at >= 1.0 / SLIDER_HZ:
            loop.slider_at = now
            self._auto = True
            self.time.max = max(round(src.duration, 1), 0.1, float(self.time.max))
            value = min(round(t, 1), float(self.time.max))
            self._slider_sent.append(value)
            self.time.value = value
            self._auto = False
        return not (src.finished and t >= src.duration)
