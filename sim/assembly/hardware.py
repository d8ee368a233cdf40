"""The metamodules in MuJoCo: their servos, their end welds, and what the world senses of them.

``Hardware`` holds the compiled scene (sim.assembly.scene) and its ``MjData``: it poses a
metamodule on its lattice state, sets servo targets, latches and unlatches an end (a weld to
the world body with the connector's pose in ``model.eq_data``), steps the physics, and reads
back the poses the world checks: an end against its connector, a metamodule against its
lattice pose, the latched ends against their welds, and the contacts between metamodules.

Sleep (``AssemblyPhysics.sleep``): a metamodule with a transition under way is kept awake
(its tree's sleep policy "never"); at rest it may sleep, and MuJoCo wakes it when an awake
tree touches it. Servo targets and welds do not wake a tree, so every change the world makes
to a metamodule wakes it first (a write of -0.0 to a velocity: no change to the state).
"""

from __future__ import annotations

import time

import mujoco
import numpy as np

from planner.geometry.configurations import config_table
from planner.navigation.moves import MetamoduleState
from sim.assembly.docking import END_PART, mat_quat, pose_error, state_body_poses, weld_data
from sim.assembly.frames import Frame
from sim.assembly.params import AssemblyPhysics
from sim.assembly.scene import OBSTACLE_OWNER, Scene

WELD_SETTLE_S = 0.5
"""A weld pulls its end in while latching: its error counts once it has held this long (s)."""


class Hardware:
    """The servos, welds and sensed poses of the metamodules of ``scene``, posed at ``starts``."""

    def __init__(
        self, scene: Scene, physics: AssemblyPhysics, starts: list[MetamoduleState]
    ) -> None:
        self.scene = scene
        self.model = scene.model
        self.cfg = physics
        self.data = mujoco.MjData(self.model)
        self._weld_flat = scene.weld.reshape(-1)
        self._end_bodies = scene.part_body[:, [0, 7]].reshape(-1)
        self.theta = np.zeros((len(starts), 6))
        """Joint targets of each metamodule at rest (rad, unwrapped)."""
        self.weld_pos = np.zeros((len(starts), 2, 3))
        """Where each end's weld holds it (m)."""
        self.weld_since = np.zeros((len(starts), 2))
        """When each end's weld was switched on (s)."""
        self.max_weld_error = 0.0
        """Largest distance of a latched end from its weld pose seen at any check (m)."""
        self.step_wall_s = 0.0
        """Wall time spent in mj_step (s): the physics share of the run's cost."""
        for i, s in enumerate(starts):
            self.pose(i, s)
        mujoco.mj_forward(self.model, self.data)

    @property
    def time(self) -> float:
        """Physics time (s)."""
        return float(self.data.time)

    # ------------------------------------------------------------------ acting
    def pose(self, i: int, s: MetamoduleState) -> None:
        """Put metamodule ``i`` in its lattice pose, its servos on it and its fixed end latched."""
        pos, rot = state_body_poses(s)
        sc, d = self.scene, self.data
        a = sc.free_qadr[i]
        d.qpos[a : a + 3] = pos[0]
        d.qpos[a + 3 : a + 7] = mat_quat(rot[0])
        self.theta[i] = config_table(s.type_name).angles[s.config]
        d.qpos[sc.joint_qadr[i]] = self.theta[i]
        d.ctrl[sc.act[i]] = self.theta[i]
        self.latch(i, s.fixed_end, pos, rot)

    def latch(self, i: int, end: int, pos: np.ndarray, rot: np.ndarray) -> None:
        """Weld end ``end`` of ``i`` to the world where the body poses ``pos``, ``rot`` put it."""
        self.wake(i)
        part = END_PART[end]
        eq = self.scene.weld[i, end]
        self.model.eq_data[eq, :11] = weld_data(pos[part], rot[part])
        self.data.eq_active[eq] = 1
        self.weld_pos[i, end] = pos[part]
        self.weld_since[i, end] = self.data.time

    def unlatch(self, i: int, end: int) -> None:
        self.wake(i)
        self.data.eq_active[self.scene.weld[i, end]] = 0

    def wake(self, i: int) -> None:
        """Wake ``i`` if it sleeps (MuJoCo wakes a tree whose velocity is written non-zero
        bytewise; -0.0 is that, and changes nothing else)."""
        if self.cfg.sleep and self.data.tree_asleep[self.scene.tree[i]] >= 0:
            self.data.qvel[self.scene.free_dofadr[i]] = -0.0

    def keep_awake(self, i: int, awake: bool) -> None:
        """``awake``: ``i`` starts a transition and must not sleep until it ends; else it is
        at rest and may sleep once still."""
        if not self.cfg.sleep:
            return
        never, allowed = mujoco.mjtSleepPolicy.mjSLEEP_NEVER, mujoco.mjtSleepPolicy.mjSLEEP_ALLOWED
        self.model.tree_sleep_policy[self.scene.tree[i]] = int(never if awake else allowed)
        self.wake(i)

    def drive(self, i: int, targets: np.ndarray) -> None:
        """Servo targets (6,) of ``i`` (rad)."""
        self.wake(i)
        self.data.ctrl[self.scene.act[i]] = targets

    def rest(self, i: int, targets: np.ndarray) -> None:
        """``i`` holds ``targets`` (6,) from now on (rad)."""
        self.theta[i] = targets
        self.drive(i, self.theta[i])

    def step(self, k: int = 1) -> None:
        """``k`` physics steps."""
        t = time.perf_counter()
        mujoco.mj_step(self.model, self.data, nstep=k)
        self.step_wall_s += time.perf_counter() - t

    def step_driven(self, acts: np.ndarray, targets: np.ndarray) -> None:
        """One physics step per row of ``targets`` (k, A), the servos ``acts`` (A,) set to
        that row before it (the movers: awake, so the targets need no wake)."""
        m, d = self.model, self.data
        t = time.perf_counter()
        for row in targets:
            d.ctrl[acts] = row
            mujoco.mj_step(m, d)
        self.step_wall_s += time.perf_counter() - t

    # ------------------------------------------------------------------ sensing
    def reached(self, i: int, target: np.ndarray) -> bool:
        """Whether every joint of ``i`` is within the servo tolerance of ``target`` (6,)."""
        q = self.data.qpos[self.scene.joint_qadr[i]]
        return bool(np.abs(q - target).max() <= self.cfg.servo_tol_rad)

    def joints(self, i: int) -> np.ndarray:
        """(6,) joint angles of ``i`` now (rad)."""
        return self.data.qpos[self.scene.joint_qadr[i]].copy()

    def end_error(
        self, i: int, part: int, want_pos: np.ndarray, want_rot: np.ndarray
    ) -> tuple[float, float]:
        """Position (m) and angle (rad) of part ``part`` of ``i`` from the wanted pose."""
        body = self.scene.part_body[i, part]
        xr = self.data.xmat[body].reshape(3, 3)
        return pose_error(self.data.xpos[body], xr, want_pos, want_rot)

    def pose_error_m(self, i: int, state: MetamoduleState) -> float:
        """Largest distance of a part of ``i`` from its pose in lattice state ``state`` (m)."""
        pos, _ = state_body_poses(state)
        return float(np.linalg.norm(self.data.xpos[self.scene.part_body[i]] - pos, axis=1).max())

    def cube_centres(self, i: int) -> np.ndarray:
        """(4, 3) centres of the cubes of ``i`` (m)."""
        return self.data.xpos[self.scene.part_body[i, ::2]]

    def track_welds(self, now: float) -> None:
        """Keep ``max_weld_error`` up to date with the latched ends at ``now``."""
        d = self.data
        held = now - self.weld_since.ravel() > WELD_SETTLE_S
        active = (d.eq_active[self._weld_flat] > 0) & held
        if active.any():
            diff = d.xpos[self._end_bodies[active]] - self.weld_pos.reshape(-1, 3)[active]
            err = float(np.sqrt((diff * diff).sum(axis=1).max()))
            self.max_weld_error = max(self.max_weld_error, err)

    def contacts(self) -> list[tuple[int, int]]:
        """Owners (metamodule, or OBSTACLE_OWNER) of each contact deeper than the collision
        depth between two metamodules or a metamodule and an obstacle."""
        d = self.data
        if d.ncon == 0:
            return []
        geom = d.contact.geom[: d.ncon]
        dist = d.contact.dist[: d.ncon]
        own = self.scene.geom_owner[geom]
        deep = dist < -self.cfg.contact_depth_m
        mm_pair = (own[:, 0] >= 0) & (own[:, 1] >= 0) & (own[:, 0] != own[:, 1])
        obst = ((own == OBSTACLE_OWNER).any(axis=1)) & (own >= 0).any(axis=1)
        return [(int(a), int(b)) for a, b in own[deep & (mm_pair | obst)]]

    def frame(self, events: tuple[dict, ...]) -> Frame:
        """Every part's pose now, with ``events``."""
        body = self.scene.part_body.reshape(-1)
        return Frame(
            float(self.data.time),
            self.data.xpos[body].astype(np.float32),
            self.data.xquat[body].astype(np.float32),
            events,
        )


__all__ = ["WELD_SETTLE_S", "Hardware"]
