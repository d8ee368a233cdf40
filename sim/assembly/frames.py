"""The pose stream of a physical assembly: frames, and their file format (npz).

A Frame is the time, every part's position and quaternion (w, x, y, z), and the events since
the previous frame. Part p of metamodule i is row ``8 * i + p`` (parts in chain order,
planner.geometry.metamodule.PART_NAMES); a part's pose is its MuJoCo body pose: origin at its cube's
centre, axes those of its module's frame (the frame the display meshes of sim.meshes use).

File (``--frames FRAMES``, numpy ``.npz``, written by FrameRecorder.save, read by load_frames):
``format`` "roombots-frames", ``version`` 1, ``time`` (F,) float64 s, ``pos`` (F, P, 3)
float32 m, ``quat`` (F, P, 4) float32, ``part_names`` (P,) str, ``events`` a JSON list of
events, each with the index ``frame`` of the first frame at or after it, and ``meta`` a JSON
object (type, recipe, strategy, seed, frame_rate_hz). docs/mujoco_assembly.md has the event kinds.
"""

from __future__ import annotations

import json
import pathlib
from dataclasses import dataclass, field

import numpy as np

FORMAT = "roombots-frames"
VERSION = 1


@dataclass(frozen=True)
class Frame:
    """One sample of the pose stream."""

    time: float
    """Physics time (s)."""
    pos: np.ndarray = field(repr=False)
    """(P, 3) part positions (m), float32."""
    quat: np.ndarray = field(repr=False)
    """(P, 4) part orientations (w, x, y, z), float32."""
    events: tuple[dict, ...] = ()
    """Events since the previous frame: {"time", "kind", "metamodule", ...} (kinds: attach,
    detach, seed_taken, seed_filled, collision, latch_failed, servo_failed, toppled)."""


@dataclass
class FrameRecorder:
    """Collects frames (use ``add`` as an ``on_frame`` callback) and writes them to a file."""

    part_names: list[str]
    meta: dict = field(default_factory=dict)
    times: list[float] = field(default_factory=list)
    pos: list[np.ndarray] = field(default_factory=list)
    quat: list[np.ndarray] = field(default_factory=list)
    events: list[dict] = field(default_factory=list)

    def add(self, frame: Frame) -> None:
        k = len(self.times)
        self.times.append(frame.time)
        self.pos.append(frame.pos)
        self.quat.append(frame.quat)
        self.events.extend({**e, "frame": k} for e in frame.events)

    def save(self, path: str | pathlib.Path) -> pathlib.Path:
        path = pathlib.Path(path)
        p = len(self.part_names)
        with path.open("wb") as fh:
            np.savez(
                fh,
                format=np.array(FORMAT),
                version=np.array(VERSION),
                time=np.array(self.times, dtype=np.float64),
                pos=np.array(self.pos, dtype=np.float32).reshape(-1, p, 3),
                quat=np.array(self.quat, dtype=np.float32).reshape(-1, p, 4),
                part_names=np.array(self.part_names),
                events=np.array(json.dumps(self.events)),
                meta=np.array(json.dumps(self.meta)),
            )
        return path


@dataclass(frozen=True)
class FrameFile:
    """A frames file, loaded."""

    time: np.ndarray
    pos: np.ndarray
    quat: np.ndarray
    part_names: list[str]
    events: list[dict]
    meta: dict

    def frame(self, k: int) -> Frame:
        ev = tuple(e for e in self.events if e["frame"] == k)
        return Frame(float(self.time[k]), self.pos[k], self.quat[k], ev)

    def __len__(self) -> int:
        return len(self.time)


def load_frames(path: str | pathlib.Path) -> FrameFile:
    """Read a frames file; a file of another format or version is refused by name."""
    with np.load(path, allow_pickle=False) as z:
        if "format" not in z or str(z["format"]) != FORMAT:
            raise ValueError(f"{path}: not a {FORMAT} file")
        if int(z["version"]) != VERSION:
            raise ValueError(f"{path}: frames version {int(z['version'])}, expected {VERSION}")
        return FrameFile(
            z["time"],
            z["pos"],
            z["quat"],
            [str(s) for s in z["part_names"]],
            json.loads(str(z["events"])),
            json.loads(str(z["meta"])),
        )


__all__ = ["FORMAT", "VERSION", "Frame", "FrameFile", "FrameRecorder", "load_frames"]
