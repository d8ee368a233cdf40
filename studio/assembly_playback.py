"""Assembly playback: part poses of every metamodule at any time of an assembly trace.

Adapter over planner/: a trace record holds a transition's start state (configuration, fixed
end, its rotation and cell), its target configuration and its time span; joint angles along it
come from planner.motion.joint_path and poses from planner.kinematics.part_poses, the same
motion model the planner used. Between transitions a metamodule holds its last pose.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

import numpy as np

from planner.configurations import config_table
from planner.kinematics import part_poses
from planner.lattice import ROTATIONS
from planner.metamodule import TYPES
from planner.motion import joint_path


@dataclass(frozen=True)
class _Segment:
    t0: float
    t1: float
    fixed_end: int
    rot: int
    cell: tuple[int, int, int]
    start: int
    target: int


class AssemblyTimeline:
    """Poses over time from ``as_json(with_trace=True)`` of an AssemblyResult."""

    def __init__(self, type_name: str, result: dict) -> None:
        self.type_name = type_name
        self.mt = TYPES[type_name]
        self.table = config_table(type_name)
        starts = result.get("starts") or []
        self.n = len(starts)
        self.initial = [
            _Segment(0.0, 0.0, int(s["fixed_end"]), int(s["rot"]), tuple(s["cell"]),
                     int(s["config"]), int(s["config"]))
            for s in starts
        ]
        self.segments: list[list[_Segment]] = [[] for _ in range(self.n)]
        for r in sorted(result.get("trace") or [], key=lambda r: r["t_start"]):
            s = r["start"]
            self.segments[int(r["metamodule"])].append(
                _Segment(float(r["t_start"]), float(r["t_end"]), int(s["fixed_end"]),
                         int(s["rot"]), tuple(s["cell"]), int(s["config"]), int(r["target"]))
            )
        self._starts = [[g.t0 for g in segs] for segs in self.segments]
        ends = [g.t1 for segs in self.segments for g in segs]
        self.duration = max(ends) if ends else 0.0

    def _segment_at(self, m: int, t: float) -> tuple[_Segment, float]:
        k = bisect.bisect_right(self._starts[m], t) - 1
        if k < 0:
            return self.initial[m], 1.0
        g = self.segments[m][k]
        s = 1.0 if g.t1 <= g.t0 else min(max((t - g.t0) / (g.t1 - g.t0), 0.0), 1.0)
        return g, s

    def poses(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(rot (N, 8, 3, 3), pos (N, 8, 3)) of all metamodules at time ``t`` (cells)."""
        rot = np.empty((self.n, 8, 3, 3))
        pos = np.empty((self.n, 8, 3))
        steps = self.table.steps
        for m in range(self.n):
            g, s = self._segment_at(m, t)
            theta = joint_path(steps[g.start], steps[g.target], np.array([s]))[0]
            p = part_poses(self.mt, theta, g.fixed_end, ROTATIONS[g.rot],
                           np.asarray(g.cell, dtype=np.float64) + 0.5)
            rot[m], pos[m] = p.rot, p.pos
        return rot, pos

    def foot_traces(self) -> list[np.ndarray]:
        """Per metamodule, the cells its fixed end stood on, in time order (paper Fig. 6)."""
        out = []
        for m in range(self.n):
            pts = [self.initial[m].cell] + [g.cell for g in self.segments[m]]
            dedup = [pts[0]] + [p for a, p in zip(pts, pts[1:], strict=False) if p != a]
            out.append(np.asarray(dedup, dtype=np.float64) + np.array([0.5, 0.5, 0.0]))
        return out

    def extent(self) -> tuple[np.ndarray, np.ndarray]:
        """Lowest and highest cell any metamodule stands on (for the floor under it)."""
        pts = np.concatenate([t for t in self.foot_traces()] or [np.zeros((1, 3))])
        return np.floor(pts.min(axis=0)), np.ceil(pts.max(axis=0))
