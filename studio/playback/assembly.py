"""Assembly playback: part poses of every metamodule at any time of a lattice-world trace.

Adapter over planner/: a trace record holds a transition's start state (configuration, fixed
end, its rotation and cell), its target configuration and its time span; joint angles along it
come from planner.geometry.motion.joint_path and poses from
planner.geometry.kinematics.part_poses, the same motion model the planner used. Between
transitions a metamodule holds its last pose. Records can be added one by one while the run is
computed (``add``), in the order the world emits them.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass

import numpy as np

from planner.geometry.configurations import config_table
from planner.geometry.kinematics import part_poses
from planner.geometry.lattice import ROTATIONS
from planner.geometry.metamodule import TYPES
from planner.geometry.motion import joint_path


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
    """Poses over time from ``as_json(with_trace=True)`` of an AssemblyResult (or its starts,
    with the trace records added later)."""

    def __init__(self, type_name: str, result: dict) -> None:
        self.type_name = type_name
        self.mt = TYPES[type_name]
        self.table = config_table(type_name)
        starts = result.get("starts") or []
        self.n = len(starts)
        self.initial = [
            _Segment(
                0.0,
                0.0,
                int(s["fixed_end"]),
                int(s["rot"]),
                tuple(s["cell"]),
                int(s["config"]),
                int(s["config"]),
            )
            for s in starts
        ]
        self.segments: list[list[_Segment]] = [[] for _ in range(self.n)]
        self._starts: list[list[float]] = [[] for _ in range(self.n)]
        self.duration = 0.0
        """End of the last transition added (s, simulated)."""
        self.longest = 0.0
        """Longest transition added so far (s): how far a running world may still write back."""
        self._held: dict[_Segment, tuple[np.ndarray, np.ndarray]] = {}
        """Poses at the end of a segment (a metamodule holding still), computed once."""
        for r in sorted(result.get("trace") or [], key=lambda r: r["t_start"]):
            self.add(r)

    def add(self, r: dict) -> None:
        """One TransitionRecord (as JSON); per metamodule they must come in time order.

        A record of a collision is an event, not a motion (the move was never started), so it
        changes no pose."""
        if r.get("collided"):
            return
        m = int(r["metamodule"])
        s = r["start"]
        g = _Segment(
            float(r["t_start"]),
            float(r["t_end"]),
            int(s["fixed_end"]),
            int(s["rot"]),
            tuple(s["cell"]),
            int(s["config"]),
            int(r["target"]),
        )
        self.segments[m].append(g)
        self._starts[m].append(g.t0)
        self.duration = max(self.duration, g.t1)
        self.longest = max(self.longest, g.t1 - g.t0)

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
            held = self._held.get(g) if s >= 1.0 else None
            if held is None:
                theta = joint_path(steps[g.start], steps[g.target], np.array([s]))[0]
                p = part_poses(
                    self.mt,
                    theta,
                    g.fixed_end,
                    ROTATIONS[g.rot],
                    np.asarray(g.cell, dtype=np.float64) + 0.5,
                )
                held = (p.rot, p.pos)
                if s >= 1.0:
                    self._held[g] = held
            rot[m], pos[m] = held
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
