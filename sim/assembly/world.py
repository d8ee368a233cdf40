"""The MuJoCo assembly world: the unchanged controllers of planner/ drive physical metamodules.

It does the lattice world's job (planner.worlds.lattice: deliver broadcasts, run decisions, keep
the ground truth, count collisions, detect dead-locks) but physics owns time and motion:

- a Move becomes joint targets along planner.geometry.motion's joint path at the hardware speeds; the
  transition ends when every servo is within tolerance of its target, so its duration is the
  physical time it takes;
- a step ends with a latch: the free end is tested against its connector's pose (position and
  angle tolerance), its weld is switched on with that pose in ``model.eq_data``, and after the
  connector's latch time the old end's weld is switched off (controller.moved);
- a contact between two metamodules (or with an obstacle) during a motion is a collision: it is
  counted and the mover is driven back along its path, then told ``bumped``; a failed latch or a
  servo that does not reach its target also reverses the transition and is counted; a
  metamodule whose parts leave their lattice pose (toppled, weld torn) ends the run.

``MujocoWorld.stream()`` yields Frames (sim.assembly.frames) at ``frame_rate_hz``; ``run_mujoco_assembly``
is the one call (same inputs as planner.worlds.assemble.run_assembly plus the frame stream).
"""

from __future__ import annotations

import heapq
import itertools
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import mujoco
import numpy as np

from planner.control.controller import RETRY_S, Controller
from planner.control.force import RANGE_CELLS, STRATEGIES
from planner.control.messages import (
    MakeWay,
    Message,
    Move,
    Release,
    Reserve,
    SeedFilled,
    SeedTaken,
    Wait,
)
from planner.geometry.configurations import all_steps, config_table
from planner.geometry.motion import joint_deltas
from planner.navigation.moves import MetamoduleState
from planner.worlds.grid import world_grid
from planner.worlds.reach import RELEASE_RANGE_CELLS, RESERVE_RANGE_CELLS
from planner.worlds.results import TransitionRecord, state_json
from planner.worlds.sleepers import Sleepers
from planner.worlds.starts import default_starts
from sim.assembly.checks import placement_errors
from sim.assembly.docking import END_PART, mat_quat, pose_error, state_body_poses, weld_data
from sim.assembly.frames import Frame, FrameRecorder
from sim.assembly.params import AssemblyPhysics
from sim.assembly.results import MujocoAssemblyResult
from sim.assembly.scene import OBSTACLE_OWNER, Scene, build_scene

MAX_IDLE_STEPS = 50
"""Most physics steps taken in one call while no metamodule moves (dead-lock checks between)."""


@dataclass
class _Motion:
    """A transition under way."""

    move: Move
    t0: float
    """Start of the current phase (s)."""
    duration: float
    """Time of the whole path at the hardware speeds (s)."""
    a0: np.ndarray
    delta: np.ndarray
    phase: str = "go"
    """"go" (toward the target), "back" (reversing), "latch" (new end latching)."""
    s_from: float = 0.0
    """Path parameter where the current phase started."""
    t_end: float = 0.0
    """go/back: when the path's targets arrive; latch: when the old end lets go (s)."""
    why: str = ""
    """Why a transition is reversed: collision, latch_failed or servo_failed."""
    t_start: float = 0.0
    landing: tuple[np.ndarray, np.ndarray] | None = None
    """Lattice poses of the bodies after a step (computed when settling starts)."""


class MujocoWorld:
    """One physical assembly of ``recipe`` by metamodules starting at ``starts``."""

    def __init__(
        self,
        recipe,
        starts: list[MetamoduleState],
        strategy: str,
        rng: np.random.Generator,
        physics: AssemblyPhysics | None = None,
        obstacles=None,
        frame_rate_hz: float = 30.0,
    ) -> None:
        if strategy not in STRATEGIES:
            raise ValueError(f"unknown strategy {strategy!r}; valid: {', '.join(STRATEGIES)}")
        if not frame_rate_hz > 0:
            raise ValueError(f"frame_rate_hz must be positive, got {frame_rate_hz}")
        self.recipe = recipe
        self.rng = rng
        self.cfg = AssemblyPhysics() if physics is None else physics
        self.frame_dt = 1.0 / frame_rate_hz
        self.grid = world_grid(recipe, starts, obstacles)
        child = rng.spawn(len(starts))
        self.ctl = [
            Controller(i, s, recipe, strategy, self.grid, child[i]) for i, s in enumerate(starts)
        ]
        self._check_start(starts)
        obst = None if obstacles is None else np.asarray(obstacles).reshape(-1, 3)
        self.scene: Scene = build_scene(
            recipe.type_name,
            len(starts),
            self.cfg,
            _plate_cells(self.grid, recipe),
            obst,
            _floor_box(self.grid),
        )
        self.model = self.scene.model
        self._weld_flat = self.scene.weld.reshape(-1)
        self._end_bodies = self.scene.part_body[:, [0, 7]].reshape(-1)
        self.data = mujoco.MjData(self.model)
        self.theta = np.zeros((len(starts), 6))
        """Joint targets of each metamodule at rest (rad, unwrapped)."""
        self.weld_pos = np.zeros((len(starts), 2, 3))
        self.weld_since = np.zeros((len(starts), 2))
        self.motions: dict[int, _Motion] = {}
        self.outcome: dict[int, str] = {}
        """How each metamodule's last transition ended: "done" or why it was reversed."""
        self.queue: list = []
        self.seq = itertools.count()
        self.asleep = Sleepers(self.seq)
        """Metamodules in a Wait(wake=True)."""
        self.collisions = 0
        self.collision_log: list[dict] = []
        self.moves = [0] * len(starts)
        self.trace: list[TransitionRecord] = []
        self.events: list[dict] = []
        self._pending: list[dict] = []
        self.filled: list[int] = []
        self.last_progress = 0.0
        self.failed_latches = 0
        self.servo_failures = 0
        self.failure: str | None = None
        self.max_weld_error = 0.0
        self.step_wall_s = 0.0
        """Wall time spent in mj_step (s): the physics share of the run's cost."""
        self.starts = [state_json(s) for s in starts]
        self.result: MujocoAssemblyResult | None = None
        for i, s in enumerate(starts):
            self._pose(i, s)
        mujoco.mj_forward(self.model, self.data)

    # ------------------------------------------------------------------ set-up
    def _check_start(self, starts: list[MetamoduleState]) -> None:
        seen: dict = {}
        for i, s in enumerate(starts):
            for c in map(tuple, s.cells().tolist()):
                if c in seen:
                    raise ValueError(f"metamodules {seen[c]} and {i} both start in cell {list(c)}")
                if self.grid.blocked(np.array([c]))[0]:
                    raise ValueError(f"metamodule {i} starts in blocked cell {list(c)}")
                seen[c] = i
            if not self.grid.is_connector(np.array([s.cell]), s.fixed_face()[None])[0]:
                raise ValueError(f"metamodule {i} does not start on a connector at {list(s.cell)}")

    def _pose(self, i: int, s: MetamoduleState) -> None:
        """Put metamodule ``i`` in its lattice pose, its servos on it and its fixed end latched."""
        pos, rot = state_body_poses(s)
        sc, d = self.scene, self.data
        a = sc.free_qadr[i]
        d.qpos[a : a + 3] = pos[0]
        d.qpos[a + 3 : a + 7] = mat_quat(rot[0])
        self.theta[i] = config_table(s.type_name).angles[s.config]
        d.qpos[sc.joint_qadr[i]] = self.theta[i]
        d.ctrl[sc.act[i]] = self.theta[i]
        self._latch(i, s.fixed_end, pos, rot)

    def _latch(self, i: int, end: int, pos: np.ndarray, rot: np.ndarray) -> None:
        part = END_PART[end]
        eq = self.scene.weld[i, end]
        self.model.eq_data[eq, :11] = weld_data(pos[part], rot[part])
        self.data.eq_active[eq] = 1
        self.weld_pos[i, end] = pos[part]
        self.weld_since[i, end] = self.data.time

    # ------------------------------------------------------------------ messages
    def _push(self, t: float, kind: str, mm: int, payload=None) -> None:
        heapq.heappush(self.queue, (t, next(self.seq), kind, mm, payload))

    def _event(self, kind: str, mm: int, **info) -> None:
        ev = {"time": round(float(self.data.time), 4), "kind": kind, "metamodule": mm, **info}
        self.events.append(ev)
        self._pending.append(ev)

    def _broadcast(self, sender: int, msgs: list[Message]) -> None:
        now = self.data.time
        foot = np.asarray(self.ctl[sender].state.cell)
        for msg in msgs:
            if isinstance(msg, SeedTaken):
                self._event("seed_taken", sender, seed=int(msg.seed))
                self.last_progress = now
            if isinstance(msg, SeedFilled):
                self._event("seed_filled", sender, seed=int(msg.seed))
            if isinstance(msg, (SeedTaken, SeedFilled)):
                reach = np.inf
            elif isinstance(msg, (Reserve, MakeWay)):
                reach = RESERVE_RANGE_CELLS
            elif isinstance(msg, Release):
                reach = RELEASE_RANGE_CELLS
            else:
                reach = RANGE_CELLS
            for j, other in enumerate(self.ctl):
                if j == sender:
                    continue
                if reach < np.inf and np.linalg.norm(np.subtract(other.state.cell, foot)) > reach:
                    continue
                self._push(now + self.cfg.latency_s, "deliver", j, msg)

    def _wake(self, j: int, msg) -> None:
        """A seed was taken or filled: a sleeping metamodule decides again soon."""
        token = self.asleep.wake(j, msg)
        if token is not None:
            self._push(
                float(self.data.time) + float(self.rng.uniform(0.0, 0.5)), "decide", j, token
            )

    def _pause(self) -> float:
        return float(self.rng.uniform(*self.cfg.latch_s))

    def _decide(self, i: int) -> None:
        c = self.ctl[i]
        if c.done:
            return
        now = self.data.time
        decision, msgs = c.decide(now)
        self._broadcast(i, msgs)
        if isinstance(decision, Wait):
            token = self.asleep.sleep(i) if decision.wake else None
            t = now + decision.seconds * float(self.rng.uniform(0.8, 1.2))
            self._push(t, "decide", i, token)
        elif decision.confirm:
            self._push(now + 2 * self.cfg.latency_s + 1e-6, "confirm", i, decision)
        else:
            self._start(i, decision)

    def _confirm(self, i: int, move: Move) -> None:
        now = self.data.time
        go, msgs = self.ctl[i].confirm(move, now)
        self._broadcast(i, msgs)
        if go:
            self._start(i, move)
        else:
            self._push(now + RETRY_S * float(self.rng.uniform(0.3, 1.0)), "decide", i)

    # ------------------------------------------------------------------ motion
    def _start(self, i: int, move: Move) -> None:
        now = float(self.data.time)
        steps = all_steps()
        delta = joint_deltas(steps[self.ctl[i].state.config], steps[move.target])
        mo = _Motion(move, now, float(move.duration_s), self.theta[i].copy(), delta)
        mo.t_end = now + mo.duration
        mo.t_start = now
        self.motions[i] = mo
        if mo.duration <= 0.0:  # arrived folded: nothing moves
            self._finish(i, mo, now)

    def _drive(self, now: float) -> None:
        """Servo targets of the moving metamodules at ``now``."""
        for i, mo in self.motions.items():
            if mo.phase == "latch":
                continue
            if mo.phase == "go":
                s = 1.0 if mo.duration <= 0 else min(1.0, (now - mo.t0) / mo.duration)
            else:
                s = max(0.0, mo.s_from - (now - mo.t0) / mo.duration)
            self.data.ctrl[self.scene.act[i]] = mo.a0 + s * mo.delta

    def _reached(self, i: int, target: np.ndarray) -> bool:
        q = self.data.qpos[self.scene.joint_qadr[i]]
        return bool(np.abs(q - target).max() <= self.cfg.servo_tol_rad)

    def _reverse(self, i: int, mo: _Motion, now: float, why: str) -> None:
        s = 1.0 if mo.duration <= 0 else min(1.0, (now - mo.t0) / mo.duration)
        mo.phase, mo.s_from, mo.t0, mo.why = "back", s, now, why
        mo.t_end = now + s * mo.duration

    def _settle(self, i: int, mo: _Motion, now: float) -> None:
        """The path's targets have arrived: finish once the servos (and, for a step, the free
        end) are there; after servo_timeout_s it is a failed latch or a servo failure."""
        target = mo.a0 + mo.delta
        reached = self._reached(i, target)
        if mo.move.kind != "step":
            if reached:
                self._finish(i, mo, now)
            elif now - mo.t_end > self.cfg.servo_timeout_s:
                self._fail(i, mo, now, "servo_failed")
            return
        after = mo.move.after
        if mo.landing is None:  # settling takes several checks: the pose is computed once
            mo.landing = state_body_poses(after)
        pos, rot = mo.landing
        part = END_PART[after.fixed_end]
        body = self.scene.part_body[i, part]
        xr = self.data.xmat[body].reshape(3, 3)
        dp, da = pose_error(self.data.xpos[body], xr, pos[part], rot[part])
        if dp <= self.cfg.latch_pos_tol_m and da <= self.cfg.latch_angle_tol_rad:
            self._latch(i, after.fixed_end, pos, rot)
            self._event(
                "attach",
                i,
                end=int(after.fixed_end),
                cell=list(after.cell),
                error_mm=round(1e3 * dp, 2),
            )
            mo.phase, mo.t_end = "latch", now + self._pause()
        elif now - mo.t_end > self.cfg.servo_timeout_s:
            why = "latch_failed" if reached else "servo_failed"
            self._fail(
                i,
                mo,
                now,
                why,
                cell=list(after.cell),
                error_mm=round(1e3 * dp, 2),
                error_deg=round(float(np.degrees(da)), 2),
            )

    def _fail(self, i: int, mo: _Motion, now: float, why: str, **info) -> None:
        if why == "latch_failed":
            self.failed_latches += 1
        else:
            self.servo_failures += 1
        self._event(why, i, target=int(mo.move.target), **info)
        self._reverse(i, mo, now, why)

    def _finish(self, i: int, mo: _Motion, now: float) -> None:
        """The transition is complete (the new end latched, or a turn or fold done)."""
        move = mo.move
        c = self.ctl[i]
        if move.kind == "step":
            old = c.state.fixed_end
            self.data.eq_active[self.scene.weld[i, old]] = 0
            self._event("detach", i, end=int(old), cell=list(c.state.cell))
        self._record(i, mo, now, False)
        del self.motions[i]
        self.outcome[i] = "done"
        self.theta[i] = mo.a0 + mo.delta
        self.data.ctrl[self.scene.act[i]] = self.theta[i]  # the last drive was a step short
        msgs = c.moved(move, now)
        self.moves[i] += 1
        if move.fold:
            self.filled.append(c.seed)
            self.grid.add(c.state.cells(), dockable=True)
            self.last_progress = now
        self._broadcast(i, msgs)
        self._check_pose(i)
        if not c.done:
            self._push(now, "decide", i)

    def _back_done(self, i: int, mo: _Motion, now: float) -> None:
        self._record(i, mo, now, mo.why == "collision")
        del self.motions[i]
        self.outcome[i] = mo.why
        self.data.ctrl[self.scene.act[i]] = self.theta[i]
        self._broadcast(i, self.ctl[i].bumped(now))
        self._check_pose(i)
        self._push(now + RETRY_S + self._pause(), "decide", i)

    def _record(self, i: int, mo: _Motion, t_end: float, collided: bool) -> None:
        c, move = self.ctl[i], mo.move
        self.trace.append(
            TransitionRecord(
                mo.t_start,
                t_end,
                i,
                move.kind,
                state_json(c.state),
                move.target,
                sorted(map(list, map(tuple, c.state.cells().tolist()))),
                move.after.cells().tolist(),
                [round(float(v), 4) for v in move.force],
                collided,
            )
        )

    def _check_pose(self, i: int) -> None:
        """A metamodule at rest must be in its lattice pose; one that is not has toppled."""
        pos, _ = state_body_poses(self.ctl[i].state)
        err = np.linalg.norm(self.data.xpos[self.scene.part_body[i]] - pos, axis=1).max()
        if err > self.cfg.topple_tol_m and self.failure is None:
            self._event("toppled", i, error_mm=round(1e3 * float(err), 1))
            self.failure = f"metamodule {i} left its lattice pose by {1e3 * err:.0f} mm (toppled)"

    # ------------------------------------------------------------------ checks
    def _check(self, now: float) -> None:
        d = self.data
        # a weld pulls its end in while latching: count its error once it has held for 0.5 s
        active = (d.eq_active[self._weld_flat] > 0) & (now - self.weld_since.ravel() > 0.5)
        if active.any():
            diff = d.xpos[self._end_bodies[active]] - self.weld_pos.reshape(-1, 3)[active]
            err = float(np.sqrt((diff * diff).sum(axis=1).max()))
            self.max_weld_error = max(self.max_weld_error, err)
        if not self.motions:
            return
        self._contacts(now)
        for i, mo in list(self.motions.items()):
            if mo.phase == "go" and now >= mo.t_end:
                self._settle(i, mo, now)
            elif mo.phase == "back" and now >= mo.t_end:
                if self._reached(i, mo.a0) or now - mo.t_end > self.cfg.servo_timeout_s:
                    self._back_done(i, mo, now)
            elif mo.phase == "latch" and now >= mo.t_end:
                self._finish(i, mo, now)

    def _contacts(self, now: float) -> None:
        d = self.data
        if d.ncon == 0:
            return
        geom = d.contact.geom[: d.ncon]
        dist = d.contact.dist[: d.ncon]
        own = self.scene.geom_owner[geom]
        deep = dist < -self.cfg.contact_depth_m
        mm_pair = (own[:, 0] >= 0) & (own[:, 1] >= 0) & (own[:, 0] != own[:, 1])
        obst = ((own == OBSTACLE_OWNER).any(axis=1)) & (own >= 0).any(axis=1)
        for a, b in own[deep & (mm_pair | obst)]:
            for me, other in ((a, b), (b, a)):
                mo = self.motions.get(int(me)) if me >= 0 else None
                if mo is None or mo.phase != "go":
                    continue
                key = (int(me), int(other))
                self.collisions += 1
                self.collision_log.append({"time": round(now, 4), "metamodules": list(key)})
                other_name = "obstacle" if other == OBSTACLE_OWNER else int(other)
                self._event("collision", int(me), other=other_name)
                self._reverse(int(me), mo, now, "collision")

    # ------------------------------------------------------------------ running
    def _frame(self) -> Frame:
        body = self.scene.part_body.reshape(-1)
        ev, self._pending = tuple(self._pending), []
        return Frame(
            float(self.data.time),
            self.data.xpos[body].astype(np.float32),
            self.data.xquat[body].astype(np.float32),
            ev,
        )

    def stream(self) -> Iterator[Frame]:
        """Run the assembly, yielding a Frame every 1 / frame_rate_hz of physics time (and a
        last one at the end); ``self.result`` holds the result afterwards."""
        t_wall = time.perf_counter()
        m, d, cfg = self.model, self.data, self.cfg
        for i in range(len(self.ctl)):
            self._push(float(self.rng.uniform(0.0, 1.0)), "decide", i)
        n_seeds = len(self.recipe.seeds)
        deadlock: bool | str = False
        next_frame = 0.0
        step = 0
        dt = m.opt.timestep
        while True:
            now = float(d.time)
            while self.queue and self.queue[0][0] <= now:
                _, _, kind, i, payload = heapq.heappop(self.queue)
                if kind == "deliver":
                    self._broadcast(i, self.ctl[i].receive(payload, now))
                    self._wake(i, payload)
                elif kind == "decide":
                    if self.asleep.current(i, payload):
                        self._decide(i)
                elif kind == "confirm":
                    self._confirm(i, payload)
            if len(self.filled) == n_seeds or self.failure is not None:
                break
            if now - self.last_progress > cfg.deadlock_s:
                deadlock = self._deadlock_reason()
                break
            if now > cfg.max_time_s:
                deadlock = f"time limit of {cfg.max_time_s:.0f} s reached"
                break
            if not self.queue and not self.motions:
                deadlock = "no events left"
                break
            if now >= next_frame - 1e-9:
                yield self._frame()
                next_frame += self.frame_dt
            if self.motions:
                self._drive(now)
                k = 1
            else:
                # nothing moves: step straight to the next event or frame (same physics, no
                # Python between the steps)
                t_next = min(self.queue[0][0] if self.queue else np.inf, next_frame)
                k = int(min(MAX_IDLE_STEPS, max(1.0, np.ceil((t_next - now) / dt - 1e-9))))
            t_step = time.perf_counter()
            mujoco.mj_step(m, d, nstep=k)
            self.step_wall_s += time.perf_counter() - t_step
            if (step + k) // cfg.check_every > step // cfg.check_every:
                self._check(float(d.time))
            step += k
        yield self._frame()
        wall = time.perf_counter() - t_wall
        success = len(self.filled) == n_seeds and self.failure is None
        if self.failure is not None:
            deadlock = False
        done = [i for i, c in enumerate(self.ctl) if c.done]
        final = sorted(tuple(c) for i in done for c in self.ctl[i].state.cells().tolist())
        self.result = MujocoAssemblyResult(
            success=success,
            moves_total=sum(self.moves),
            moves_per_metamodule=list(self.moves),
            collisions=self.collisions,
            deadlock=False if success or self.failure else (deadlock or "no events left"),
            sim_time_s=float(d.time),
            wall_time_s=wall,
            seeds_filled=len(self.filled),
            physics_time_s=float(d.time),
            real_time_factor=float(d.time) / max(wall, 1e-9),
            max_weld_error_mm=1e3 * self.max_weld_error,
            failed_latches=self.failed_latches,
            servo_failures=self.servo_failures,
            failure=self.failure,
            placement_error_mm=self.placement_error_mm(),
            physics_wall_s=self.step_wall_s,
            trace=self.trace,
            final_cells=[list(c) for c in final],
            final_states=[state_json(c.state) for c in self.ctl],
            starts=self.starts,
            collision_log=self.collision_log,
            events=self.events,
        )

    def execute(self, i: int, move: Move, max_s: float = 30.0) -> str:
        """Run one transition of metamodule ``i`` to its end, outside ``stream`` (tests, demos):
        "done", or why it was reversed ("collision", "latch_failed", "servo_failed"), or
        "timeout" after ``max_s`` of physics time."""
        m, d = self.model, self.data
        self._start(i, move)
        t_end = d.time + max_s
        step = 0
        while i in self.motions and d.time < t_end:
            self._drive(float(d.time))
            mujoco.mj_step(m, d)
            step += 1
            if step % self.cfg.check_every == 0:
                self._check(float(d.time))
        if i in self.motions:
            return "timeout"
        return self.outcome[i]

    def placement_error_mm(self) -> float | None:
        """Largest distance (mm) of a placed metamodule's cube centre from the centre of the
        nearest of its seed's cells; None when nothing is placed."""
        errs = placement_errors(self)
        return None if not errs else 1e3 * max(errs.values())

    def _deadlock_reason(self) -> str:
        waiting: dict = {}
        for i, c in enumerate(self.ctl):
            if not c.done:
                waiting.setdefault(c.last_reason, []).append(i)
        parts = [f"{', '.join(map(str, ids))}: {why}" for why, ids in waiting.items()]
        return (
            f"no progress for {self.cfg.deadlock_s:.0f} s at seed {len(self.filled)} "
            f"({'; '.join(parts)})"
        )


def _floor_box(grid) -> tuple[int, int, int, int] | None:
    """Bounding box (i0, j0, i1, j1) of the grid's connector floor."""
    cells = np.argwhere(grid.floor)
    if not len(cells):
        return None
    lo, hi = cells.min(axis=0) + grid.lo[:2], cells.max(axis=0) + grid.lo[:2] + 1
    return int(lo[0]), int(lo[1]), int(hi[0]), int(hi[1])


def _plate_cells(grid, recipe, margin: int = 2) -> np.ndarray:
    """Connector cells within ``margin`` of the furniture's footprint: they get plate boxes."""
    foot = np.array(recipe.cells)[:, :2]
    lo, hi = foot.min(axis=0) - margin, foot.max(axis=0) + margin
    cells = np.argwhere(grid.floor) + grid.lo[:2]
    keep = ((cells >= lo) & (cells <= hi)).all(axis=1)
    return cells[keep]


def run_mujoco_assembly(
    recipe,
    strategy: str = "reserve",
    seed: int = 0,
    starts: list[MetamoduleState] | None = None,
    condition: int = 0,
    obstacles=None,
    physics: AssemblyPhysics | None = None,
    frame_rate_hz: float = 30.0,
    on_frame: Callable[[Frame], None] | None = None,
    frames_path=None,
) -> MujocoAssemblyResult:
    """Assemble ``recipe`` in MuJoCo physics; same inputs and seed give the same result.

    ``on_frame(frame)`` gets every Frame as it is computed; ``frames_path`` writes them all to a
    frames file (sim.assembly.frames)."""
    starts = default_starts(recipe, condition=condition) if starts is None else starts
    if len(starts) < len(recipe.seeds):
        raise ValueError(
            f"{len(recipe.seeds)} seeds need at least as many metamodules, got {len(starts)}"
        )
    world = MujocoWorld(
        recipe, starts, strategy, np.random.default_rng(seed), physics, obstacles, frame_rate_hz
    )
    rec = None
    if frames_path is not None:
        meta = {
            "type": recipe.type_name,
            "recipe": recipe.name,
            "strategy": strategy,
            "seed": seed,
            "frame_rate_hz": frame_rate_hz,
        }
        rec = FrameRecorder(world.scene.part_names(), meta)
    for frame in world.stream():
        if on_frame is not None:
            on_frame(frame)
        if rec is not None:
            rec.add(frame)
    if rec is not None:
        rec.save(frames_path)
    assert world.result is not None
    return world.result


__all__ = ["MujocoAssemblyResult", "MujocoWorld", "run_mujoco_assembly"]
