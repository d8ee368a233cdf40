"""Collision clouds: every cell a metamodule touches during a shape transition (docs/conventions.md,
"Shape transitions and collision clouds").

Geometry: each hemisphere is sphere-like and lies within the ball of radius 0.5 cell around its
cube's centre, so a motion touches a cell when the ball around some moving cube centre enters
the cell's interior by more than TOUCH_TOL. A transition's cloud is computed from the
continuous motion of planner.geometry.motion, conservatively: the centre path is cut into N_SEGMENTS
chords, every cell that the chord's bounding box, grown by the ball radius plus a rigorous bound
on how far the true arc strays from its chord (3 Omega^2 R h^2 / 8), overlaps is marked.

The table is indexed by the steps of the five joints that move cube centres (the last joint of
the chain only spins the free end cube about its own centre), 432 x 432 rows per fixed end,
both ends, per type. It is cached on disk under a hash of every kinematic constant used.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
import pathlib
import pickle
import shutil
import tempfile
import time
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any, TypeVar

import numpy as np

from planner.geometry.configurations import all_steps
from planner.geometry.kinematics import FOOT, HEAD, joint_transform
from planner.geometry.metamodule import STEP_RAD, STEPS_PER_TURN, TYPE_NAMES, TYPES
from planner.geometry.motion import step_delta

T = TypeVar("T")

N_SEGMENTS = 128
"""Chords per transition path."""
TOUCH_TOL = 0.01
"""A ball must enter a cell by more than this (cells, 1.1 mm) to touch it."""
SELF_TOL = 0.02
"""Two non-adjacent cube balls closer than 1 - SELF_TOL (cells) collide."""
R_MAX = 3.0
"""Largest distance (cells) of any cube centre from any joint axis point of the chain."""
LOCAL_R = 4
"""Cloud cells are stored as offsets in [-LOCAL_R, LOCAL_R]^3 from the fixed cell."""
LOCAL_N = 2 * LOCAL_R + 1
N_LOCAL = LOCAL_N**3
TABLE_VERSION = "clouds-v1"

CHAIN_JOINTS = {FOOT: (0, 1, 2, 3, 4), HEAD: (5, 4, 3, 2, 1)}
"""Joints that move cube centres, from the fixed end outward."""
MOVING_CUBES = {FOOT: (1, 2, 3), HEAD: (2, 1, 0)}
"""Cubes moved by the first, first three and first five of CHAIN_JOINTS."""
FIXED_CUBE_OF = {FOOT: 0, HEAD: 3}
SELF_PAIRS = ((0, 2), (0, 3), (1, 3))
"""Cube pairs that are not neighbours in the chain."""

N_PATH3 = 9 * 16 * 9
N_PATH2 = 9 * 16
N_ROWS = N_PATH3 * N_PATH2

LOCAL_OFFSETS = np.stack(
    np.meshgrid(*[np.arange(-LOCAL_R, LOCAL_R + 1)] * 3, indexing="ij"), axis=-1
).reshape(-1, 3)
"""(729, 3) the offset of each local cloud cell index."""


def local_index(off: np.ndarray) -> np.ndarray:
    o = off + LOCAL_R
    return (o[..., 0] * LOCAL_N + o[..., 1]) * LOCAL_N + o[..., 2]


def row_index(end: int, start_steps: np.ndarray, end_steps: np.ndarray) -> np.ndarray:
    """Table row of the transition(s) from ``start_steps`` to ``end_steps`` (..., 6)."""
    a = np.asarray(start_steps)
    b = np.asarray(end_steps)
    j = CHAIN_JOINTS[end]
    n = STEPS_PER_TURN
    pair = [a[..., k] * n[k] + b[..., k] for k in j]
    p3 = (pair[0] * (n[j[1]] ** 2) + pair[1]) * (n[j[2]] ** 2) + pair[2]
    p2 = pair[3] * (n[j[4]] ** 2) + pair[4]
    return p3 * N_PATH2 + p2


def kinematics_key(type_name: str) -> str:
    """Hash of every constant a cloud depends on."""
    mt = TYPES[type_name]
    blob = {
        "version": TABLE_VERSION,
        "type": type_name,
        "points": np.round(mt.axis_points, 12).tolist(),
        "dirs": np.round(mt.axis_dirs, 12).tolist(),
        "steps": np.round(STEP_RAD, 12).tolist(),
        "segments": N_SEGMENTS,
        "touch": TOUCH_TOL,
        "self": SELF_TOL,
        "rmax": R_MAX,
        "local": LOCAL_R,
    }
    return hashlib.sha256(json.dumps(blob, sort_keys=True).encode()).hexdigest()[:16]


def _joint_paths(type_name: str, end: int, joint: int, s: np.ndarray):
    """Rigid motions (pairs, samples) of one joint for every (start, end) step pair."""
    mt = TYPES[type_name]
    n = STEPS_PER_TURN[joint]
    a, b = np.divmod(np.arange(n * n), n)
    delta = step_delta(a, b, joint) * STEP_RAD[joint]
    theta = a[:, None] * STEP_RAD[joint] + s[None, :] * delta[:, None]
    sign = 1.0 if end == FOOT else -1.0
    r, t = joint_transform(mt, joint, sign * theta)
    return r, t, np.abs(delta)


def _mark(pos: np.ndarray, grow: np.ndarray) -> np.ndarray:
    """Local-cell bitmap (P, 729) of every cell touched along centre paths pos (P, S, 3)."""
    g = grow.astype(pos.dtype)[:, None, None]
    a, b = pos[:, :-1], pos[:, 1:]
    ilo = np.floor(np.minimum(a, b) - g + 0.5).astype(np.int32) + LOCAL_R
    ihi = np.floor(np.maximum(a, b) + g + 0.5).astype(np.int32) + LOCAL_R
    if ilo.min() < 0 or ihi.max() >= LOCAL_N or (ihi - ilo).max() > 2:
        raise AssertionError("cloud leaves the local grid or a chord is too long")
    out = np.zeros((len(pos), N_LOCAL), dtype=bool)
    # consecutive chords mostly cover the same cells: keep only those whose cell box changed
    key = ilo[..., 0] + 16 * ilo[..., 1] + 256 * ilo[..., 2]
    key = key + 4096 * (ihi[..., 0] + 16 * ihi[..., 1] + 256 * ihi[..., 2])
    keep = np.ones(key.shape, dtype=bool)
    keep[:, 1:] = key[:, 1:] != key[:, :-1]
    rows, seg = np.nonzero(keep)
    lo_k = ilo[rows, seg]
    hi_k = ihi[rows, seg]
    span = hi_k - lo_k
    for dx in range(3):
        okx = span[:, 0] >= dx
        for dy in range(3):
            oky = okx & (span[:, 1] >= dy)
            for dz in range(3):
                ok = oky & (span[:, 2] >= dz)
                sel = lo_k[ok]
                idx = ((sel[:, 0] + dx) * LOCAL_N + sel[:, 1] + dy) * LOCAL_N + sel[:, 2] + dz
                out[rows[ok], idx] = True
    return out


def _grow(omega: np.ndarray) -> np.ndarray:
    h = 1.0 / N_SEGMENTS
    return 0.5 - TOUCH_TOL + 3.0 * omega**2 * R_MAX * h * h / 8.0


def build_end(type_name: str, end: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Clouds of every transition of one type with ``end`` fixed: (indptr, cells, self_hit)."""
    s = np.linspace(0.0, 1.0, N_SEGMENTS + 1)
    j = CHAIN_JOINTS[end]
    m1, m2, m3 = MOVING_CUBES[end]
    fixed = np.array([FIXED_CUBE_OF[end], 0, 0], float)
    home = {c: np.array([c, 0, 0], float) for c in range(4)}
    tf = [_joint_paths(type_name, end, jj, s) for jj in j]

    def compose(x, y):
        rx, tx = x
        ry, ty = y
        return rx @ ry, (rx @ ty[..., None])[..., 0] + tx

    r0, t0, w0 = tf[0]
    # first three joints: (9, 16, 9) step-pair combinations
    g_r, g_t = compose(
        compose(
            (r0[:, None, None], t0[:, None, None]),
            (tf[1][0][None, :, None], tf[1][1][None, :, None]),
        ),
        (tf[2][0][None, None], tf[2][1][None, None]),
    )
    g_r = g_r.reshape(N_PATH3, len(s), 3, 3)
    g_t = g_t.reshape(N_PATH3, len(s), 3)
    w3 = (w0[:, None, None] + tf[1][2][None, :, None] + tf[2][2][None, None, :]).reshape(-1)
    # last two joints, applied first to cube m3's home centre: (9, 16) combinations
    l_r, l_t = compose((tf[3][0][:, None], tf[3][1][:, None]), (tf[4][0][None], tf[4][1][None]))
    local3 = ((l_r @ home[m3]) + l_t).reshape(N_PATH2, len(s), 3)
    w2 = (tf[3][2][:, None] + tf[4][2][None, :]).reshape(-1)

    c1 = (r0 @ home[m1]) + t0 - fixed  # (9, S, 3)
    c2 = (g_r @ home[m2]) + g_t - fixed  # (1296, S, 3)
    mask1 = _mark(c1, _grow(w0))
    mask2 = _mark(c2, _grow(w3))
    fixed_bit = int(local_index(np.zeros(3, dtype=np.int64)))
    d2_fixed = np.linalg.norm(c2, axis=-1).min(axis=1)  # cube m2 against the fixed cube

    counts = np.zeros(N_ROWS, dtype=np.int64)
    cells_chunks = []
    self_hit = np.zeros(N_ROWS, dtype=bool)
    chunk = 32
    for start in range(0, N_PATH3, chunk):
        p3 = np.arange(start, min(start + chunk, N_PATH3))
        g = g_r[p3][:, None]
        c3 = np.empty((len(p3), N_PATH2, len(s), 3), dtype=np.float32)
        for i in range(3):
            c3[..., i] = (
                g[..., i, 0] * local3[..., 0]
                + g[..., i, 1] * local3[..., 1]
                + g[..., i, 2] * local3[..., 2]
                + (g_t[p3][:, None, :, i] - fixed[i])
            )
        c3 = c3.reshape(-1, len(s), 3)
        p3_rows = np.repeat(p3, N_PATH2)
        omega = w3[p3_rows] + np.tile(w2, len(p3))
        mask = _mark(c3, _grow(omega))
        by_p3 = mask.reshape(len(p3), N_PATH2, N_LOCAL)
        by_p3 |= (mask2[p3] | mask1[p3 // 144])[:, None, :]
        mask[:, fixed_bit] = True
        lim = (1.0 - SELF_TOL) ** 2
        d_fixed = np.einsum("psi,psi->ps", c3, c3).min(axis=1)
        rel = c3 - c1[p3_rows // 144].astype(np.float32)
        d_m1 = np.einsum("psi,psi->ps", rel, rel).min(axis=1)
        hit = (np.minimum(d_fixed, d_m1) < lim) | (d2_fixed[p3_rows] < 1.0 - SELF_TOL)
        rows = slice(start * N_PATH2, start * N_PATH2 + len(p3_rows))
        self_hit[rows] = hit
        r, c = np.nonzero(mask)
        counts[rows] = np.bincount(r, minlength=len(p3_rows))
        cells_chunks.append(c.astype(np.int16))
    indptr = np.zeros(N_ROWS + 1, dtype=np.int64)
    np.cumsum(counts, out=indptr[1:])
    return indptr, np.concatenate(cells_chunks), self_hit


@dataclass(frozen=True)
class CloudTable:
    """The collision-cloud look-up table of one metamodule type (both fixed ends)."""

    type_name: str
    key: str
    indptr: tuple[np.ndarray, np.ndarray]
    """Per end, (N_ROWS + 1,) start of each row's cells in ``cells``."""
    cells: tuple[np.ndarray, np.ndarray]
    """Per end, local cell indices (see LOCAL_OFFSETS), fixed part's frame."""
    self_hit: tuple[np.ndarray, np.ndarray]
    """Per end, (N_ROWS,) True where the metamodule hits itself during the transition."""
    path: pathlib.Path | None = None

    def rows(self, end: int, a: np.ndarray | int, b: np.ndarray | int) -> np.ndarray:
        """Rows of transitions between configuration indices a and b (broadcast)."""
        steps = all_steps()
        return row_index(end, steps[np.asarray(a)], steps[np.asarray(b)])

    def cloud_offsets(self, end: int, a: int, b: int) -> np.ndarray:
        """(n, 3) cells touched going from configuration a to b, relative to the fixed cell."""
        r = int(self.rows(end, a, b))
        return LOCAL_OFFSETS[self.cells[end][self.indptr[end][r] : self.indptr[end][r + 1]]]

    def gather(self, end: int, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The local cell indices of the clouds of ``rows``, concatenated, and their (len(rows)
        + 1,) segment starts: row i's cells are ``local[seg[i]:seg[i + 1]]``."""
        indptr = self.indptr[end]
        starts = indptr[rows]
        lens = indptr[rows + 1] - starts
        seg = np.zeros(len(rows) + 1, dtype=np.int64)
        np.cumsum(lens, out=seg[1:])
        local = self.cells[end][np.arange(int(seg[-1])) - np.repeat(seg[:-1] - starts, lens)]
        return local, seg

    def self_collides(self, end: int, a: int, b: int) -> bool:
        """Whether the metamodule hits itself going from configuration a to b."""
        return bool(self.self_hit[end][int(self.rows(end, a, b))])

    def stats(self) -> CloudStats:
        """Counts over all transitions between distinct configurations, both ends."""
        n_cfg = int(np.prod(STEPS_PER_TURN))
        transitions = 2 * n_cfg * (n_cfg - 1)
        # each row stands for the 3 x 3 step pairs of the end cube's spin joint
        rejected = 9 * int(self.self_hit[0].sum() + self.self_hit[1].sum())
        sizes = np.concatenate([np.diff(p) for p in self.indptr])
        return CloudStats(
            type_name=self.type_name,
            transitions=transitions,
            table_rows=2 * N_ROWS,
            rejected_self_collision=rejected,
            mean_cloud_cells=float(sizes.mean()),
            max_cloud_cells=int(sizes.max()),
        )


@dataclass(frozen=True)
class CloudStats:
    """CloudTable.stats: counts over all transitions between distinct configurations."""

    type_name: str
    transitions: int
    """Both ends."""
    table_rows: int
    rejected_self_collision: int
    """Transitions in which the metamodule hits itself."""
    mean_cloud_cells: float
    max_cloud_cells: int

    def as_json(self) -> dict[str, Any]:
        return {
            "type": self.type_name,
            "transitions": self.transitions,
            "table_rows": self.table_rows,
            "rejected_self_collision": self.rejected_self_collision,
            "mean_cloud_cells": self.mean_cloud_cells,
            "max_cloud_cells": self.max_cloud_cells,
        }


def cache_dir() -> pathlib.Path:
    """Where tables are cached: $ROOMBOTS_CACHE, else the user cache directory."""
    env = os.environ.get("ROOMBOTS_CACHE")
    if env:
        return pathlib.Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return pathlib.Path(base) / "roombots"


def any_per_segment(hit: np.ndarray, seg: np.ndarray) -> np.ndarray:
    """(len(seg) - 1,) whether any of ``hit[seg[i]:seg[i + 1]]`` is true (False when empty)."""
    total = int(seg[-1])
    if not total:
        return np.zeros(len(seg) - 1, dtype=bool)
    return np.logical_or.reduceat(hit, seg[:-1].clip(max=total - 1)) & (np.diff(seg) > 0)


def cached_pickle(path: pathlib.Path, build: Callable[[], T]) -> T:
    """``build()``, kept as a pickle at ``path``: loaded when it is there and readable, else
    built and written atomically (a temporary file, then a rename); a cache that cannot be read
    or written only costs the rebuild."""
    try:
        with open(path, "rb") as f:
            return pickle.load(f)
    except (OSError, pickle.PickleError, EOFError, AttributeError):
        pass
    out = build()
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(f".{os.getpid()}.tmp")
        with open(tmp, "wb") as f:
            pickle.dump(out, f, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
    except OSError:
        pass
    return out


def table_path(type_name: str) -> pathlib.Path:
    return cache_dir() / f"clouds-{type_name}-{kinematics_key(type_name)}"


def _load(type_name: str, path: pathlib.Path) -> CloudTable:
    def arr(name):
        return np.load(path / f"{name}.npy")

    return CloudTable(
        type_name=type_name,
        key=kinematics_key(type_name),
        indptr=(arr("indptr0"), arr("indptr1")),
        cells=(arr("cells0"), arr("cells1")),
        self_hit=(arr("self0"), arr("self1")),
        path=path,
    )


def _build_job(args: tuple[str, int]):
    return build_end(*args)


def build_tables(type_names: tuple[str, ...] = TYPE_NAMES, workers: int = 2) -> dict[str, float]:
    """Build and cache the tables of ``type_names`` (both ends) on ``workers`` processes.

    Returns the build time (s) of each table that was missing.
    """
    todo = [t for t in type_names if not (table_path(t) / "done").exists()]
    jobs = [(t, e) for t in todo for e in (FOOT, HEAD)]
    times: dict[str, float] = {}
    if not jobs:
        return times
    t0 = time.perf_counter()
    if workers > 1 and len(jobs) > 1:
        with ProcessPoolExecutor(min(workers, len(jobs))) as pool:
            results = list(pool.map(_build_job, jobs))
    else:
        results = [_build_job(j) for j in jobs]
    for t in todo:
        parts = {e: results[jobs.index((t, e))] for e in (FOOT, HEAD)}
        _save(t, parts)
        times[t] = time.perf_counter() - t0
    return times


def _save(type_name: str, parts: dict) -> None:
    final = table_path(type_name)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = pathlib.Path(tempfile.mkdtemp(prefix=final.name + ".", dir=final.parent))
    for e, (indptr, cells, hit) in parts.items():
        np.save(tmp / f"indptr{e}.npy", indptr)
        np.save(tmp / f"cells{e}.npy", cells)
        np.save(tmp / f"self{e}.npy", hit)
    (tmp / "done").write_text(kinematics_key(type_name))
    try:
        tmp.rename(final)
    except OSError:  # another process finished first: its table is the same
        shutil.rmtree(tmp, ignore_errors=True)


@functools.cache
def cloud_table(type_name: str) -> CloudTable:
    """The cloud table of ``type_name``, loaded from the cache or built (and cached) first."""
    if type_name not in TYPES:
        raise ValueError(f"unknown metamodule type {type_name!r}; valid: {', '.join(TYPE_NAMES)}")
    path = table_path(type_name)
    if not (path / "done").exists():
        from planner.geometry.shipped import cloud_parts

        shipped = cloud_parts(path.name)
        if shipped is not None:
            _save(type_name, shipped)
        else:
            build_tables((type_name,))
    return _load(type_name, path)
