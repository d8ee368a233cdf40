"""Part-pose frame sources for the assembly view, filled while a run is computed.

The viewer draws ``frame(t)``: every part's cube centre (cells) and module-frame orientation
(w, x, y, z) at simulated time ``t``, for the parts listed in ``kinds`` (the mesh kind of each).
A source grows while its world runs; ``safe_until()`` is the latest time whose frame will not
change any more, so a viewer playing behind it never shows a pose that is later rewritten.

- ``LatticeFrames``: TransitionRecords of the lattice world (planner.worlds.lattice), poses by
  joint-space interpolation along planner.geometry.motion (studio.playback.assembly). A record
  arrives when its transition ends, so a transition still running at the newest record's end
  time is not known yet: frames are final only up to that time less the longest transition
  seen.
- ``SampledFrames``: frames sampled by a physics world (sim's MuJoCo assembly: part positions
  in metres and quaternions), interpolated linearly between samples.
"""

from __future__ import annotations

import bisect
import threading

import numpy as np

from planner.geometry.lattice import PITCH_M
from studio.playback.assembly import AssemblyTimeline
from studio.playback.poses import metamodule_kinds, metamodule_wxyz


class LatticeFrames:
    """Frames of a lattice-world run, from its start states and its records as they come."""

    def __init__(self, type_name: str, starts: list[dict]) -> None:
        self.timeline = AssemblyTimeline(type_name, {"starts": starts})
        self.type_name = type_name
        self.kinds = metamodule_kinds(self.timeline.n)
        self.finished = False
        self._lock = threading.Lock()

    @classmethod
    def from_result(cls, result: dict) -> LatticeFrames:
        src = cls(result["type"], result.get("starts") or [])
        for r in sorted(result.get("trace") or [], key=lambda r: r["t_start"]):
            src.add(r)
        src.finish(result)
        return src

    def add(self, record: dict) -> None:
        with self._lock:
            self.timeline.add(record)

    def finish(self, result: dict | None = None) -> None:
        self.finished = True

    @property
    def duration(self) -> float:
        return self.timeline.duration

    def safe_until(self) -> float:
        with self._lock:
            if self.finished:
                return self.timeline.duration
            return max(0.0, self.timeline.duration - self.timeline.longest)

    def frame(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        with self._lock:
            rot, pos = self.timeline.poses(t)
        return pos.reshape(-1, 3), metamodule_wxyz(self.type_name, rot).reshape(-1, 4)

    def foot_traces(self) -> list[np.ndarray]:
        with self._lock:
            return self.timeline.foot_traces()


class SampledFrames:
    """Frames sampled by a physics world; ``add(time, pos_m, wxyz)`` in time order.

    ``start`` (positions in cells, wxyz) is the pose drawn before the first sample came: a
    physics world builds its model before it samples, and a viewer opened at its header would
    have nothing to draw for seconds."""

    def __init__(
        self, kinds: tuple[str, ...], start: tuple[np.ndarray, np.ndarray] | None = None
    ) -> None:
        self.kinds = tuple(kinds)
        self._start = start
        self.finished = False
        self.times: list[float] = []
        self._pos: list[np.ndarray] = []
        self._wxyz: list[np.ndarray] = []
        self._lock = threading.Lock()

    def add(self, time_s: float, pos_m: np.ndarray, wxyz: np.ndarray) -> None:
        """One sample: (B, 3) positions in metres, (B, 4) quaternions (w, x, y, z)."""
        pos = np.asarray(pos_m, dtype=np.float64).reshape(-1, 3) / PITCH_M
        q = np.asarray(wxyz, dtype=np.float64).reshape(-1, 4)
        if len(pos) != len(self.kinds) or len(q) != len(self.kinds):
            raise ValueError(f"a frame needs {len(self.kinds)} parts, got {len(pos)} and {len(q)}")
        with self._lock:
            if self.times and time_s < self.times[-1]:
                raise ValueError(f"frame time {time_s} is before the last one {self.times[-1]}")
            self.times.append(float(time_s))
            self._pos.append(pos)
            self._wxyz.append(q)

    def finish(self, result: dict | None = None) -> None:
        self.finished = True

    @property
    def duration(self) -> float:
        return self.times[-1] if self.times else 0.0

    def safe_until(self) -> float:
        return self.duration

    def frame(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        with self._lock:
            if not self.times:
                if self._start is None:
                    raise ValueError("no frames yet and no start pose")
                return self._start
            k = bisect.bisect_right(self.times, t)
            if k == 0:
                return self._pos[0], self._wxyz[0]
            if k == len(self.times):
                return self._pos[-1], self._wxyz[-1]
            t0, t1 = self.times[k - 1], self.times[k]
            a = (t - t0) / (t1 - t0) if t1 > t0 else 1.0
            p0, p1 = self._pos[k - 1], self._pos[k]
            q0, q1 = self._wxyz[k - 1], self._wxyz[k]
        q1 = np.where((np.sum(q0 * q1, axis=1) < 0)[:, None], -q1, q1)  # the short way round
        q = (1 - a) * q0 + a * q1
        return (1 - a) * p0 + a * p1, q / np.linalg.norm(q, axis=1, keepdims=True)
