"""Will it hold? The finished furniture (sim.assembly.stands, every weld a real one) under a load.

The piece settles under its own weight, then the load case (sim.assembly.loads) ramps up over
1 s and is held 5 s. Over the hold it measures the torque each servo holds against its rating,
the force and moment at each connector (weld) against the connector rating, the largest
deflection of any cell from its settled pose, and whether the floor reactions' centre of
pressure leaves the feet (tipping). The servos are given no torque limit here, so that what is
measured is the torque a servo must hold, not the one at which it gives way
(docs/loadtest.md).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Literal

import mujoco
import numpy as np

from planner.geometry.lattice import PITCH_M
from planner.geometry.metamodule import TORQUE_NM
from planner.navigation.moves import MetamoduleState
from sim.assembly.docking import END_PART
from sim.assembly.loadmodel import LoadBodies, add_load_bodies, apply_loads, cell_bodies
from sim.assembly.loads import HOLD_S, RAMP_S, LoadCase
from sim.assembly.params import AssemblyPhysics
from sim.assembly.scene import joint_names
from sim.assembly.stands import furniture_spec, pose_furniture

Verdict = Literal["holds", "overloaded", "tips"]


@dataclass(frozen=True)
class Ratings:
    """What the hardware is rated to hold (docs/loadtest.md gives the reasons for each)."""

    holding_factor: float = 1.0
    """Holding torque / rated torque of a servo (the gearbox's back-drive resistance): the rated
    5 N m (centre) and 7 N m (outer) times this is what a servo holds."""
    connector_tension_n: float = 200.0
    """Pull (N) a connector holds along its face normal; a push is borne by the faces."""
    connector_shear_n: float = 200.0
    """Force (N) a connector holds across its face."""
    connector_moment_nm: float = 10.0
    """Moment (N m, bending and twist together) a connector holds about its face centre."""


@dataclass(frozen=True)
class PartLoad:
    """The worst load of one joint or connector over the hold, and its rating."""

    kind: Literal["joint", "connector"]
    name: str
    """``mm3.M1.j2`` for a joint, ``mm2.foot-mm0.M2.A_outer`` for a connector."""
    cells: tuple[tuple[int, int, int], ...]
    value: float
    """Torque (N m) of a joint; for a connector its largest ratio times its binding rating."""
    rated: float
    ratio: float
    what: str = "torque"
    """Which quantity binds: torque, tension, shear or moment."""


@dataclass(frozen=True)
class LoadResult:
    load: str
    verdict: Verdict
    max_torque_ratio: float
    max_connector_ratio: float
    max_deflection_mm: float
    tipped: bool
    """Whether the floor's reaction left the feet at some time of the hold: on a plain floor
    the piece would tip (with ``floor_latched`` the floor connectors hold it instead)."""
    overloaded: tuple[PartLoad, ...]
    """Every part whose ratio is above 1, worst first."""
    joints: tuple[PartLoad, ...] = field(repr=False)
    connectors: tuple[PartLoad, ...] = field(repr=False)
    wall_s: float = 0.0
    warnings: int = 0
    """MuJoCo's ``data.warning`` counts summed at the end (0 for a sound model)."""
    displacement: tuple[tuple[tuple[int, int, int], tuple[float, float, float]], ...] = field(
        default=(), repr=False
    )
    """Each cell and how far (m, world frame) its cube moved from the settled pose by the end of
    the hold: the deflected shape (the studio draws it exaggerated)."""


Cell = tuple[int, int, int]


def _cell(c) -> Cell:
    return (int(c[0]), int(c[1]), int(c[2]))


def _weld_rows(model: mujoco.MjModel, data: mujoco.MjData) -> np.ndarray:
    """(neq, 6) constraint forces of the welds: force (world frame) then rotation rows."""
    n = data.nefc
    rows = np.nonzero(data.efc_type[:n] == mujoco.mjtConstraint.mjCNSTR_EQUALITY)[0]
    f = data.efc_force[rows].reshape(-1, 6)
    if f.shape[0] != model.neq:  # pragma: no cover - every weld is always active
        raise AssertionError("a weld is off")
    return f


@dataclass
class _Connectors:
    """Where each weld acts: its end body, the end cube's face normal and cells."""

    body: np.ndarray
    normal: np.ndarray
    cells: list[tuple[tuple[int, int, int], ...]]
    floor: np.ndarray
    to_moment: np.ndarray = field(default_factory=lambda: np.zeros((0, 3, 3)))
    """(neq, 3, 3) world-frame moment on the end per unit of the weld's rotation rows."""

    def calibrate(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Find ``to_moment`` from the Jacobians now: MuJoCo's weld rotation rows are half the
        rotation Jacobian turned by a quaternion product that differs between welds, so the
        moment they stand for is solved for (it changes only with the tiny deflection)."""
        n = data.nefc
        rows = np.nonzero(data.efc_type[:n] == mujoco.mjtConstraint.mjCNSTR_EQUALITY)[0]
        out = np.zeros((model.neq, 3, 3))
        vec, res = np.zeros(n), np.zeros(model.nv)
        jp, jr1, jr2 = (np.zeros((3, model.nv)) for _ in range(3))
        for k in range(model.neq):
            g = np.zeros((model.nv, 3))
            for a in range(3):
                vec[:] = 0.0
                vec[rows[6 * k + 3 + a]] = 1.0
                mujoco.mj_mulJacTVec(model, data, res, vec)
                g[:, a] = res
            mujoco.mj_jacBody(model, data, jp, jr1, model.eq_obj1id[k])
            jr2[:] = 0.0
            if model.eq_obj2id[k] > 0:
                mujoco.mj_jacBody(model, data, jp, jr2, model.eq_obj2id[k])
            out[k] = np.linalg.lstsq((jr1 - jr2).T, g, rcond=None)[0]
        self.to_moment = out

    def moments(self, f: np.ndarray) -> np.ndarray:
        """(neq, 3) world-frame moment on each end about its cube centre."""
        return np.einsum("kij,kj->ki", self.to_moment, f[:, 3:])

    @classmethod
    def of(cls, states: list[MetamoduleState], welds, bodies: np.ndarray) -> _Connectors:
        body, normal, cells, floor = [], [], [], []
        for i, part, j, _ in welds:
            s = states[i]
            end = END_PART.index(part)
            face = s.fixed_face() if end == s.fixed_end else s.free_face()
            cell = _cell(s.cells()[0 if part == 0 else 3])
            body.append(bodies[8 * i + part])
            normal.append(np.asarray(face, dtype=np.float64))
            nb = _cell(np.asarray(cell) + np.asarray(face))
            cells.append((cell,) if j is None else (cell, nb))
            floor.append(j is None)
        return cls(np.array(body), np.array(normal), cells, np.array(floor))


def _connector_ratios(con: _Connectors, f: np.ndarray, r: Ratings) -> np.ndarray:
    """(neq, 3) tension, shear and moment ratios of every connector now."""
    force = f[:, :3]
    moment = con.moments(f)
    # about the face centre, half a cell from the cube centre the weld holds
    arm = -0.5 * PITCH_M * con.normal
    moment = moment + np.cross(arm, force)
    axial = np.einsum("ki,ki->k", force, con.normal)
    shear = np.linalg.norm(force - axial[:, None] * con.normal, axis=1)
    return np.stack(
        [
            np.maximum(axial, 0.0) / r.connector_tension_n,
            shear / r.connector_shear_n,
            np.linalg.norm(moment, axis=1) / r.connector_moment_nm,
        ],
        axis=1,
    )


def _hull(points: np.ndarray) -> np.ndarray:
    """Convex hull (counter-clockwise) of 2-D points (monotone chain)."""
    pts = sorted(set(map(tuple, np.round(points, 9).tolist())))
    if len(pts) < 3:
        return np.array(pts)

    def turn(o, a, b) -> float:
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    def half(seq):
        out: list = []
        for p in seq:
            while len(out) >= 2 and turn(out[-2], out[-1], p) <= 0:
                out.pop()
            out.append(p)
        return out[:-1]

    return np.array(half(pts) + half(pts[::-1]))


def _inside(hull: np.ndarray, p: np.ndarray, tol: float = 1e-6) -> bool:
    nxt = np.roll(hull, -1, axis=0)
    cross = (nxt[:, 0] - hull[:, 0]) * (p[1] - hull[:, 1]) - (nxt[:, 1] - hull[:, 1]) * (
        p[0] - hull[:, 0]
    )
    return bool((cross >= -tol).all())


def _footprint(con: _Connectors) -> np.ndarray:
    """The support polygon: the hull of the floor end faces' squares (m)."""
    corners = []
    for cells, on_floor in zip(con.cells, con.floor, strict=True):
        if on_floor:
            x, y, _ = cells[0]
            corners += [(x + a, y + b) for a in (0, 1) for b in (0, 1)]
    return _hull(np.array(corners, dtype=np.float64) * PITCH_M)


def _tips(con: _Connectors, data: mujoco.MjData, f: np.ndarray, hull: np.ndarray) -> bool:
    """Whether the floor's reaction could not be given by a floor the piece merely stands on:
    a net pull, or a centre of pressure outside the feet."""
    fl = con.floor
    pos = data.xpos[con.body[fl]]
    force = f[fl, :3]
    moment = con.moments(f)[fl] + np.cross(pos, force)
    fz = float(force[:, 2].sum())
    total = moment.sum(axis=0)
    if fz <= 1e-9:
        return True
    cop = np.array([-total[1] / fz, total[0] / fz])
    return not _inside(hull, cop, tol=1e-9)


def load_test(
    states: list[MetamoduleState],
    case: LoadCase,
    physics: AssemblyPhysics | None = None,
    ratings: Ratings | None = None,
    settle_s: float = 0.5,
    hold_s: float = HOLD_S,
    sample_every: int = 5,
    floor_latched: bool = False,
) -> LoadResult:
    """Settle ``states`` under its own weight, ramp ``case`` up over 1 s, hold it ``hold_s``
    and report the worst joint and connector loads, deflection and tipping over the hold.

    The feet are welded to the floor either way; ``floor_latched`` says whether that weld is
    real (latched floor connectors: a pull on a foot is a connector load, the piece cannot tip)
    or stands for a plain floor (the verdict is "tips" when the floor would have to pull)."""
    t0 = time.perf_counter()
    physics = AssemblyPhysics() if physics is None else physics
    ratings = Ratings() if ratings is None else ratings
    fm = furniture_spec(states, physics)
    by_cell = cell_bodies(states)
    loads: LoadBodies = add_load_bodies(fm.spec, case, by_cell)
    model = fm.spec.compile()
    model.actuator_forcelimited[:] = 0  # measure the torque needed, not where a servo gives way
    data = mujoco.MjData(model)
    bodies, _ = pose_furniture(fm, model, data)
    loads.bind(model, bodies)
    con = _Connectors.of(states, fm.welds, bodies)
    hull = _footprint(con)
    acts = [model.actuator(jn).id for i in range(len(states)) for jn in joint_names(i)]
    rated = np.tile(TORQUE_NM, len(states)) * ratings.holding_factor
    dt = model.opt.timestep
    mujoco.mj_forward(model, data)
    apply_loads(loads, data, 0.0)
    mujoco.mj_step(model, data, nstep=int(round(settle_s / dt)))
    settled = data.xpos[bodies].copy()
    con.calibrate(model, data)
    loads.place(model, data, bodies)
    torque = np.zeros(len(acts))
    conr = np.zeros((model.neq, 3))
    defl, tipped = 0.0, False
    for k in range(int(round(RAMP_S / dt))):
        apply_loads(loads, data, (k + 1) * dt)
        mujoco.mj_step(model, data)
    apply_loads(loads, data, RAMP_S)
    for _ in range(int(round(hold_s / dt)) // sample_every):
        mujoco.mj_step(model, data, nstep=sample_every)
        torque = np.maximum(torque, np.abs(data.actuator_force[acts]))
        f = _weld_rows(model, data)
        conr = np.maximum(conr, _connector_ratios(con, f, ratings))
        defl = max(defl, float(np.linalg.norm(data.xpos[bodies] - settled, axis=1).max()))
        tipped = tipped or _tips(con, data, f, hull)
    moved = data.xpos[bodies] - settled
    joints = _joint_loads(states, torque, rated)
    connectors = _connector_loads(fm.names, con, conr, ratings)
    over = tuple(sorted((p for p in joints + connectors if p.ratio > 1.0), key=lambda p: -p.ratio))
    verdict: Verdict = (
        "tips" if tipped and not floor_latched else ("overloaded" if over else "holds")
    )
    return LoadResult(
        case.name,
        verdict,
        max((p.ratio for p in joints), default=0.0),
        max((p.ratio for p in connectors), default=0.0),
        1e3 * defl,
        tipped,
        over,
        joints,
        connectors,
        time.perf_counter() - t0,
        int(data.warning.number.sum()),
        _cell_moves(states, moved),
    )


def _cell_moves(states, moved: np.ndarray):
    """(cell, displacement) per cube: the mean of its two parts' (8 parts per metamodule)."""
    out = []
    for i, s in enumerate(states):
        for q, c in enumerate(s.cells().tolist()):
            d = 0.5 * (moved[8 * i + 2 * q] + moved[8 * i + 2 * q + 1])
            out.append((_cell(c), (float(d[0]), float(d[1]), float(d[2]))))
    return tuple(out)


_JOINT_CUBES = ((0,), (0, 1), (1,), (2,), (2, 3), (3,))
"""The cubes (0..3, foot first) each metamodule joint 1..6 lies in or between."""


def _joint_loads(states, torque: np.ndarray, rated: np.ndarray) -> tuple[PartLoad, ...]:
    out = []
    for i, s in enumerate(states):
        cells = [_cell(c) for c in s.cells().tolist()]
        for k, jn in enumerate(joint_names(i)):
            a = 6 * i + k
            out.append(
                PartLoad(
                    "joint",
                    jn,
                    tuple(cells[q] for q in _JOINT_CUBES[k]),
                    float(torque[a]),
                    float(rated[a]),
                    float(torque[a] / rated[a]),
                )
            )
    return tuple(out)


def _connector_loads(names, con: _Connectors, conr: np.ndarray, r: Ratings):
    what = ("tension", "shear", "moment")
    limits = (r.connector_tension_n, r.connector_shear_n, r.connector_moment_nm)
    out = []
    for k, name in enumerate(names):
        w = int(np.argmax(conr[k]))
        ratio = float(conr[k, w])
        out.append(
            PartLoad("connector", name, con.cells[k], ratio * limits[w], limits[w], ratio, what[w])
        )
    return tuple(out)


__all__ = ["LoadResult", "PartLoad", "Ratings", "Verdict", "load_test"]
