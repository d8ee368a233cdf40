"""How many caterpillar steps a metamodule needs to carry its fixed end to a floor cell.

On an open connector floor the answer depends only on the metamodule's fixed end, its
orientation and the offset to the cell (the floor looks the same everywhere), so it is one
table per type: a breadth-first search over feasible moves (planner.navigation.approach.expand) from a
pose at the origin, once per fixed end, turned to the other three orientations of that end by
the quarter turns about z. Following the force field greedily can trap a metamodule whose
orientation only lets it step backwards (PAR swings between two cells for ever); the table
sees the turn-around.

Computed once per type and cached on disk beside the cloud tables (a few seconds).
"""

from __future__ import annotations

import functools
import hashlib
import pathlib

import numpy as np

from planner.geometry.clouds import cache_dir, kinematics_key
from planner.geometry.kinematics import FOOT, HEAD
from planner.geometry.lattice import ROT_COMPOSE, ROTATIONS
from planner.navigation.approach import expand
from planner.navigation.moves import END_FACE
from planner.navigation.occupancy import OccupancyGrid

RADIUS = 10
"""The table covers offsets within this many cells in x and y."""
SPEED = 1.2
"""Beyond RADIUS, cells per step assumed on open floor."""
_QUARTERS = [
    next(r for r in range(24) if np.allclose(ROTATIONS[r], [[c, -s, 0], [s, c, 0], [0, 0, 1]]))
    for c, s in ((1, 0), (0, 1), (-1, 0), (0, -1))
]


def _down_rots(end: int) -> list[int]:
    return [r for r in range(24) if (ROTATIONS[r] @ END_FACE[end] == (0, 0, -1)).all()]


def _search(type_name: str, end: int, rot: int) -> np.ndarray:
    """(2R+1, 2R+1) fewest steps from (end, rot) at the origin to hold each floor cell."""
    n = 2 * RADIUS + 1
    pad = 5
    grid = OccupancyGrid((-RADIUS - pad, -RADIUS - pad, 0), (n + 2 * pad, n + 2 * pad, 8))
    grid.set_floor(-RADIUS - pad, -RADIUS - pad, RADIUS + pad + 1, RADIUS + pad + 1)
    seen = np.zeros((2, 24, *(int(v) for v in grid.shape)), dtype=bool)
    steps = np.full((n, n), -1, dtype=np.int16)
    steps[RADIUS, RADIUS] = 0
    # every configuration at the start (the one it stands in is not known in advance)
    configs = np.arange(1296, dtype=np.int64)
    front = {
        end: (np.full(len(configs), rot), np.zeros((len(configs), 3), np.int64), configs),
        1 - end: (np.zeros(0, np.int64), np.zeros((0, 3), np.int64), np.zeros(0, np.int64)),
    }
    seen[end, rot, RADIUS + pad, RADIUS + pad, 0] = True
    depth = 0
    while any(len(f[0]) for f in front.values()):
        depth += 1
        found = {}
        for e, (rots, at, cfg) in front.items():
            keep = (np.abs(at[:, :2]) <= RADIUS).all(axis=1) & (at[:, 2] == 0)
            found[1 - e] = expand(type_name, e, rots[keep], at[keep], cfg[keep], grid, seen)
        for _, at, _ in found.values():
            at = at[(np.abs(at[:, :2]) <= RADIUS).all(axis=1) & (at[:, 2] == 0)]
            cell = steps[at[:, 0] + RADIUS, at[:, 1] + RADIUS]
            steps[at[:, 0] + RADIUS, at[:, 1] + RADIUS] = np.where(cell < 0, depth, cell)
        front = found
    return steps


def floor_path(type_name: str) -> str:
    """The disk cache file of a type's table (its name holds the kinematics key)."""
    key = hashlib.sha256(f"floor-steps-v1-{RADIUS}-{kinematics_key(type_name)}".encode())
    return str(cache_dir() / f"floor-steps-{type_name}-{key.hexdigest()[:16]}.npy")


def floor_base(type_name: str) -> np.ndarray:
    """(2, 2R+1, 2R+1) the searched table of each fixed end (its first floor orientation)."""
    return np.stack([_search(type_name, e, _down_rots(e)[0]) for e in (FOOT, HEAD)])


@functools.cache
def floor_table(type_name: str) -> dict[tuple[int, int], np.ndarray]:
    """(end, rot) -> (2R+1, 2R+1) int16 steps to each floor offset (-1: unreachable), for the
    eight poses that stand on the floor. From the disk cache, else the table shipped in
    web_assets/tables/ (planner.geometry.shipped), else searched (and cached)."""
    from planner.geometry.shipped import load

    path = floor_path(type_name)
    try:
        base = np.load(path)
    except (OSError, ValueError):
        shipped = load(pathlib.Path(path).stem)
        base = shipped["steps"] if shipped is not None else floor_base(type_name)
        try:
            cache_dir().mkdir(parents=True, exist_ok=True)
            tmp = path + f".{np.random.default_rng().integers(1 << 30)}.tmp.npy"
            np.save(tmp, base)
            import os

            os.replace(tmp, path)
        except OSError:
            pass
    out = {}
    for e in (FOOT, HEAD):
        r0 = _down_rots(e)[0]
        for k, q in enumerate(_QUARTERS):
            # turning the pose by q turns every offset by q: steps_q[q o] = steps[o]
            out[(e, int(ROT_COMPOSE[q, r0]))] = np.rot90(base[e], k)
    return out


def floor_steps(type_name: str, end: int, rot: int, offsets: np.ndarray) -> np.ndarray:
    """Estimated steps for a pose (end, rot) on the floor to carry its fixed end by
    ``offsets`` (K, 2) cells; beyond RADIUS the rest is covered at SPEED cells per step.
    inf for a pose that does not stand on the floor."""
    table = floor_table(type_name).get((end, rot))
    off = np.asarray(offsets, dtype=np.float64).reshape(-1, 2)
    if table is None:
        return np.full(len(off), np.inf)
    far = np.abs(off).max(axis=1)
    scale = np.where(far > RADIUS, RADIUS / np.maximum(far, 1e-9), 1.0)
    near = np.rint(off * scale[:, None]).astype(np.int64)
    s = table[near[:, 0] + RADIUS, near[:, 1] + RADIUS].astype(np.float64)
    s[s < 0] = np.inf
    rest = np.linalg.norm(off, axis=1) - np.linalg.norm(near, axis=1)
    return s + np.maximum(rest, 0.0) / SPEED
