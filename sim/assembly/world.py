"""The MuJoCo assembly world: the unchanged controllers of planner/ drive physical metamodules.

It runs the event loop of every world (planner.worlds.base: broadcasts, decisions, wake-ups,
dead-locks) but physics owns time and motion:

- a Move becomes joint targets along planner.geometry.motion's joint path at the hardware
  speeds (sim.assembly.motion); the transition ends when every servo is within tolerance of its
  target, so its duration is the physical time it takes;
- a step ends with a latch: the free end is tested against its connector's pose (position and
  angle tolerance), its weld is switched on with that pose, and after the connector's latch
  time the old end's weld is switched off (controller.moved) (sim.assembly.hardware);
- a contact between two metamodules (or with an obstacle) during a motion is a collision: it is
  counted and the mover is driven back along its path, then told ``bumped``; a failed latch or a
  servo that does not reach its target also reverses the transition and is counted; a
  metamodule whose parts leave their lattice pose (toppled, weld torn) ends the run;
- a plan (planner.control.roles: a room, a reshape) is the lattice world's: a metamodule that
  starts as part of the furniture (``built``, or a leaver before its turn) stands welded in its
  pose from t=0 like a filled seed; a leaver lets go as every mover does, at its first step's
  latch; leaving, left and parked are events, and the run ends when ``finished``.

``MujocoWorld.stream()`` yields Frames (sim.assembly.frames) at ``frame_rate_hz``;
``run_mujoco_assembly`` is the one call (same inputs as planner.worlds.assemble.run_assembly
plus the frame stream). docs/mujoco_assembly.md has the event kinds and the measurements.
"""

from __future__ import annotations

import heapq
import pathlib
import time
from collections.abc import Callable, Iterator
from typing import TYPE_CHECKING

import mujoco
import numpy as np

from planner.control.force import STRATEGIES, StrategyName
from planner.control.messages import Leaving, Left, Message, Move, Parked, SeedFilled, SeedTaken
from planner.control.params import DEFAULT_PARAMS, ControllerParams
from planner.control.roles import Plan
from planner.geometry.configurations import all_steps
from planner.geometry.lattice import PITCH_M
from planner.geometry.motion import joint_deltas
from planner.navigation.moves import MetamoduleState
from planner.worlds.base import EventWorld
from planner.worlds.grid import CellsLike, world_grid
from planner.worlds.results import state_json
from planner.worlds.starts import default_starts
from sim.assembly.docking import END_PART, state_body_poses
from sim.assembly.floor import floor_box, plate_cells
from sim.assembly.frames import Frame, FrameRecorder
from sim.assembly.hardware import Hardware
from sim.assembly.motion import Motion, Reversal
from sim.assembly.params import AssemblyPhysics
from sim.assembly.results import MujocoAssemblyResult
from sim.assembly.scene import OBSTACLE_OWNER, Scene, build_scene
from sim.assembly.stepping import MoverSteps, step_times

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe

MAX_IDLE_STEPS = 50
"""Most physics steps taken in one call while no metamodule moves (dead-lock checks between)."""


class MujocoWorld(EventWorld[AssemblyPhysics]):
    """One physical assembly of ``recipe`` by metamodules starting at ``starts``."""

    def __init__(
        self,
        recipe: Recipe,
        starts: list[MetamoduleState],
        strategy: StrategyName,
        rng: np.random.Generator,
        physics: AssemblyPhysics | None = None,
        obstacles: CellsLike | None = None,
        frame_rate_hz: float = 30.0,
        params: ControllerParams = DEFAULT_PARAMS,
        plan: Plan | None = None,
        floor: tuple[int, int, int, int] | None = None,
        around: CellsLike | None = None,
    ) -> None:
        if strategy not in STRATEGIES:
            raise ValueError(f"unknown strategy {strategy!r}; valid: {', '.join(STRATEGIES)}")
        if not frame_rate_hz > 0:
            raise ValueError(f"frame_rate_hz must be positive, got {frame_rate_hz}")
        physics = AssemblyPhysics() if physics is None else physics
        if plan is not None and len(plan.roles) != len(starts):
            raise ValueError(f"plan has {len(plan.roles)} roles for {len(starts)} starts")
        grid = world_grid(recipe, starts, obstacles, floor, around)
        super().__init__(recipe, starts, strategy, grid, rng, physics, params, plan)
        self.frame_dt = 1.0 / frame_rate_hz
        obst = None if obstacles is None else np.asarray(obstacles).reshape(-1, 3)
        scene = build_scene(
            recipe.type_name,
            len(starts),
            physics,
            plate_cells(grid, self._furniture_cells()),
            obst,
            floor_box(grid),
        )
        self.hw = Hardware(scene, physics, starts)
        self.motions: dict[int, Motion] = {}
        self.outcome: dict[int, str] = {}
        """How each metamodule's last transition ended: "done" or why it was reversed."""
        self.events: list[dict] = []
        self._pending: list[dict] = []
        """Events since the last frame."""
        self.failed_latches = 0
        self.servo_failures = 0
        self.failure: str | None = None
        self.result: MujocoAssemblyResult | None = None
        self.movers = MoverSteps(self.hw)

    @property
    def now(self) -> float:
        return self.hw.time

    def _furniture_cells(self) -> np.ndarray:
        """(M, 3) the recipe's cells and those of the metamodules standing in place at the
        start (a reshape's old piece)."""
        cells = [np.array(self.recipe.cells, dtype=np.int64).reshape(-1, 3)]
        cells += [self.ctl[i].state.cells() for i in sorted(self._in_place)]
        return np.concatenate(cells)

    @property
    def scene(self) -> Scene:
        return self.hw.scene

    @property
    def model(self) -> mujoco.MjModel:
        return self.hw.model

    @property
    def data(self) -> mujoco.MjData:
        return self.hw.data

    @property
    def max_weld_error(self) -> float:
        """Largest distance of a latched end from its weld pose seen at any check (m)."""
        return self.hw.max_weld_error

    # ------------------------------------------------------------------ events
    def _event(self, kind: str, mm: int, **info) -> None:
        ev = {"time": round(self.now, 4), "kind": kind, "metamodule": mm, **info}
        self.events.append(ev)
        self._pending.append(ev)

    def _sent(self, sender: int, msg: Message) -> None:
        """Seed and structure news is an event; a seed taken is progress here (the lattice
        world counts filled seeds, leavers gone and metamodules parked only: base.py)."""
        if isinstance(msg, SeedTaken):
            self._event("seed_taken", sender, seed=int(msg.seed))
            self.last_progress = self.now
        elif isinstance(msg, SeedFilled):
            self._event("seed_filled", sender, seed=int(msg.seed))
        elif isinstance(msg, Leaving):
            # its cells leave the structure (base._structure_news); physically it lets go of
            # it as every mover does: the weld it stands on switches off at its first step
            self._event("leaving", sender, cells=[list(c) for c in msg.cells])
        elif isinstance(msg, Left):
            self._event("left", sender, cell=list(self.ctl[sender].state.cell))
        elif isinstance(msg, Parked):
            self._event("parked", sender, cell=list(self.ctl[sender].state.cell))

    # ------------------------------------------------------------------ motion
    def start_move(self, i: int, move: Move) -> None:
        now = self.now
        steps = all_steps()
        delta = joint_deltas(steps[self.ctl[i].state.config], steps[move.target])
        theta, scale = self.hw.theta[i].copy(), self.cfg.path_time_scale
        mo = Motion.begin(move, theta, delta, now, self.hw.joints(i), scale)
        self.motions[i] = mo
        self.hw.keep_awake(i, True)
        if mo.duration <= 0.0:  # arrived folded: nothing moves
            self._finish(i, mo, now)

    def _drive(self, now: float) -> None:
        """Servo targets of the moving metamodules at ``now``; with ``path_lag_rad`` set, a
        path whose joints lag further behind its targets waits for them (one step)."""
        lag_tol = self.cfg.path_lag_rad
        for i, mo in self.motions.items():
            if mo.phase == "latch":
                continue
            lagging = (
                lag_tol is not None
                and mo.held < self.cfg.servo_timeout_s
                and mo.lag(self.hw.joints(i), now) > lag_tol
            )
            if lagging:  # for servo_timeout_s at most: a joint that never arrives still fails
                mo.hold(self.model.opt.timestep)
            self.hw.drive(i, mo.servo_targets(now))

    def _settle(self, i: int, mo: Motion, now: float) -> None:
        """The path's targets have arrived: finish once the servos (and, for a step, the free
        end) are there; after servo_timeout_s it is a failed latch or a servo failure."""
        reached = self.hw.reached(i, mo.target)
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
        dp, da = self.hw.end_error(i, part, pos[part], rot[part])
        if dp <= self.cfg.latch_pos_tol_m and da <= self.cfg.latch_angle_tol_rad:
            self.hw.latch(i, after.fixed_end, pos, rot)
            self._event(
                "attach",
                i,
                end=int(after.fixed_end),
                cell=list(after.cell),
                error_mm=round(1e3 * dp, 2),
            )
            mo.phase, mo.t_end = "latch", now + self._pause()
        elif now - mo.t_end > self.cfg.servo_timeout_s:
            self._fail(
                i,
                mo,
                now,
                "latch_failed" if reached else "servo_failed",
                cell=list(after.cell),
                error_mm=round(1e3 * dp, 2),
                error_deg=round(float(np.degrees(da)), 2),
            )

    def _fail(self, i: int, mo: Motion, now: float, why: Reversal, **info) -> None:
        if why == "latch_failed":
            self.failed_latches += 1
        else:
            self.servo_failures += 1
        self._event(why, i, target=int(mo.move.target), **info)
        mo.reverse(now, why)

    def _finish(self, i: int, mo: Motion, now: float) -> None:
        """The transition is complete (the new end latched, or a turn or fold done)."""
        move = mo.move
        c = self.ctl[i]
        if move.kind == "step":
            old = c.state.fixed_end
            self.hw.unlatch(i, old)
            self._event("detach", i, end=int(old), cell=list(c.state.cell))
        self._emit(self._record(i, move, mo.t_start, now, collided=False))
        del self.motions[i]
        self.outcome[i] = "done"
        self.hw.rest(i, mo.target)  # the last drive was a step short
        self.hw.keep_awake(i, False)
        self._broadcast(i, self._moved(i, move))
        self._check_pose(i)
        if not c.idle and not (self.faults and self._stopped(i)):
            self._push(now, "decide", i)

    def _back_done(self, i: int, mo: Motion, now: float) -> None:
        """A reversed transition is back where it started."""
        self._emit(self._record(i, mo.move, mo.t_start, now, collided=mo.why == "collision"))
        del self.motions[i]
        assert mo.why is not None  # a motion comes back only once reversed
        self.outcome[i] = mo.why
        self.hw.drive(i, self.hw.theta[i])
        self.hw.keep_awake(i, False)
        self._check_pose(i)
        self._bumped(i)

    # ------------------------------------------------------------------ checks
    def _check_pose(self, i: int) -> None:
        """A metamodule at rest must be in its lattice pose; one that is not has toppled."""
        err = self.hw.pose_error_m(i, self.ctl[i].state)
        if err > self.cfg.topple_tol_m and self.failure is None:
            self._event("toppled", i, error_mm=round(1e3 * err, 1))
            self.failure = f"metamodule {i} left its lattice pose by {1e3 * err:.0f} mm (toppled)"

    def _check(self, now: float) -> None:
        """Welds, collisions, and the motions whose phase is due to end."""
        self.hw.track_welds(now)
        if not self.motions:
            return
        self._collisions(now)
        for i, mo in list(self.motions.items()):
            if now < mo.t_end:
                continue
            if mo.phase == "go":
                self._settle(i, mo, now)
            elif mo.phase == "back":
                if self.hw.reached(i, mo.a0) or now - mo.t_end > self.cfg.servo_timeout_s:
                    self._back_done(i, mo, now)
            else:
                self._finish(i, mo, now)

    def _collisions(self, now: float) -> None:
        """A metamodule going toward its target that touches another (or an obstacle) is
        driven back."""
        for a, b in self.hw.contacts():
            for me, other in ((a, b), (b, a)):
                mo = self.motions.get(me) if me >= 0 else None
                if mo is None or mo.phase != "go":
                    continue
                self.collisions += 1
                self.collision_log.append({"time": round(now, 4), "metamodules": [me, other]})
                self._event("collision", me, other="obstacle" if other == OBSTACLE_OWNER else other)
                mo.reverse(now, "collision")

    # ------------------------------------------------------------------ running
    def _frame(self) -> Frame:
        ev, self._pending = tuple(self._pending), []
        return self.hw.frame(ev)

    def _handle_due(self, now: float) -> None:
        """The events due at ``now``."""
        while self.queue and self.queue[0].time <= now:
            self._handle(heapq.heappop(self.queue))

    def _advance(self, now: float, next_frame: float, step: int) -> int:
        """Step the physics (while something moves: to the next check, event or frame, the
        servo targets of each step computed at once; else straight to the next event or frame:
        the same physics as one step per call, no Python between the steps); the checks every
        check_every steps. Returns the number of steps taken so far."""
        if self.motions and (self.cfg.batch_steps and self.cfg.path_lag_rad is None):
            k = self._step_moving(now, next_frame, step)
        elif self.motions:
            self._drive(now)
            k = 1
            self.hw.step(k)
        else:
            t_next = min(self.queue[0].time if self.queue else np.inf, next_frame)
            dt = self.model.opt.timestep
            k = int(min(MAX_IDLE_STEPS, max(1.0, np.ceil((t_next - now) / dt - 1e-9))))
            self.hw.step(k)
        if (step + k) // self.cfg.check_every > step // self.cfg.check_every:
            self._check(self.now)
        return step + k

    def _step_moving(self, now: float, next_frame: float, step: int) -> int:
        """Steps while something moves, up to the next check and short of any step at whose
        start ``stream`` would act; the same steps as one per call. Returns their number."""
        most = self.cfg.check_every - step % self.cfg.check_every
        times = step_times(
            now, self.model.opt.timestep, most, lambda t: self._acts_at(t, next_frame)
        )
        self.movers.run(self.motions, times)
        return len(times)

    def _acts_at(self, t: float, next_frame: float) -> bool:
        """Whether ``stream`` does anything at the start of a step at ``t`` but step on."""
        return (
            bool(self.queue and self.queue[0].time <= t)
            or t >= next_frame - 1e-9
            or self._stop_reason(t) is not None
        )

    def stream(self) -> Iterator[Frame]:
        """Run the assembly, yielding a Frame every 1 / frame_rate_hz of physics time (and a
        last one at the end); ``self.result`` holds the result afterwards."""
        t_wall = time.perf_counter()
        self._first_decisions()
        stop: str | None = None
        next_frame = 0.0
        step = 0
        while True:
            now = self.now
            self._handle_due(now)
            if self.finished or self.failure is not None:
                break
            stop = self._stop_reason(now)
            if stop is None and not self.queue and not self.motions:
                stop = "no events left"
            if stop is not None:
                break
            if now >= next_frame - 1e-9:
                yield self._frame()
                next_frame += self.frame_dt
            step = self._advance(now, next_frame, step)
        yield self._frame()
        self.result = self._result(time.perf_counter() - t_wall, stop)

    def _result(self, wall: float, stop: str | None) -> MujocoAssemblyResult:
        success = self.finished and self.failure is None
        t = self.now
        # after t: the settling is for the placement error alone (the welds are not tracked)
        self.hw.step(int(round(self.cfg.placement_settle_s / self.model.opt.timestep)))
        return MujocoAssemblyResult(
            success=success,
            moves_total=sum(self.moves),
            moves_per_metamodule=list(self.moves),
            collisions=self.collisions,
            deadlock=False if success or self.failure else (stop or "no events left"),
            sim_time_s=t,
            wall_time_s=wall,
            seeds_filled=len(self.filled),
            physics_time_s=t,
            real_time_factor=t / max(wall, 1e-9),
            max_weld_error_mm=1e3 * self.hw.max_weld_error,
            failed_latches=self.failed_latches,
            servo_failures=self.servo_failures,
            failure=self.failure,
            placement_error_mm=self.placement_error_mm(),
            physics_wall_s=self.hw.step_wall_s,
            trace=self.trace,
            final_cells=self._final_cells(),
            final_states=[state_json(c.state) for c in self.ctl],
            starts=self.starts,
            collision_log=self.collision_log,
            events=self.events,
        )

    def execute(self, i: int, move: Move, max_s: float = 30.0) -> str:
        """Run one transition of metamodule ``i`` to its end, outside ``stream`` (tests, demos):
        "done", or why it was reversed ("collision", "latch_failed", "servo_failed"), or
        "timeout" after ``max_s`` of physics time."""
        self.start_move(i, move)
        t_end = self.now + max_s
        step = 0
        while i in self.motions and self.now < t_end:
            self._drive(self.now)
            self.hw.step()
            step += 1
            if step % self.cfg.check_every == 0:
                self._check(self.now)
        if i in self.motions:
            return "timeout"
        return self.outcome[i]

    def placement_errors(self) -> dict[int, float]:
        """For each placed metamodule: the largest distance (m) of one of its cube centres
        from the nearest cell centre of its seed."""
        out = {}
        for i, c in enumerate(self.ctl):
            if not c.done or c.seed is None:
                continue
            want = (np.array(self.recipe.seeds[c.seed].cells, dtype=np.float64) + 0.5) * PITCH_M
            got = self.hw.cube_centres(i)
            dist = np.linalg.norm(got[:, None, :] - want[None, :, :], axis=2).min(axis=1)
            out[i] = float(dist.max())
        return out

    def placement_error_mm(self) -> float | None:
        """Largest distance (mm) of a placed metamodule's cube centre from the centre of the
        nearest of its seed's cells; None when nothing is placed."""
        errs = self.placement_errors()
        return None if not errs else 1e3 * max(errs.values())


def run_mujoco_assembly(
    recipe: Recipe,
    strategy: StrategyName = "reserve",
    seed: int = 0,
    starts: list[MetamoduleState] | None = None,
    condition: int = 0,
    obstacles: CellsLike | None = None,
    physics: AssemblyPhysics | None = None,
    frame_rate_hz: float = 30.0,
    on_frame: Callable[[Frame], None] | None = None,
    frames_path: str | pathlib.Path | None = None,
    params: ControllerParams = DEFAULT_PARAMS,
    plan: Plan | None = None,
    floor: tuple[int, int, int, int] | None = None,
) -> MujocoAssemblyResult:
    """Assemble ``recipe`` in MuJoCo physics; same inputs and seed give the same result.

    ``on_frame(frame)`` gets every Frame as it is computed; ``frames_path`` writes them all to a
    frames file (sim.assembly.frames); ``params``: the controllers' parameters. ``plan``: a
    room's or a reshape's roles, one per start (planner.adaptive); ``floor`` (i0, j0, i1, j1):
    the connector floor, else the whole world box. The recipe is built in its own order (a
    room's and a reshape's recipes come ordered; the lattice world's ``reorder`` is not here)."""
    starts = default_starts(recipe, condition=condition) if starts is None else starts
    built = 0 if plan is None else len(plan.built)
    if len(starts) < len(recipe.seeds) - built:
        raise ValueError(
            f"{len(recipe.seeds)} seeds need at least as many metamodules, got {len(starts)}"
        )
    rng = np.random.default_rng(seed)
    world = MujocoWorld(
        recipe, starts, strategy, rng, physics, obstacles, frame_rate_hz, params, plan, floor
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
    if rec is not None and frames_path is not None:
        rec.save(frames_path)
    assert world.result is not None
    return world.result


__all__ = ["MAX_IDLE_STEPS", "MujocoWorld", "run_mujoco_assembly"]
