"""Numbers of the physical assembly world, kept apart from the locomotion defaults.

The locomotion models (sim.model_builder.PhysicsParams) use soft servos (kp 60) and default
welds; assembly needs a latched metamodule to hold its pose within a few millimetres, so it has
stiffer servos and welds (docs/mujoco_assembly.md gives the measurements behind each number).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sim.model_builder import PhysicsParams


@dataclass(frozen=True)
class AssemblyPhysics:
    """Physics, docking tolerances and timing of the MuJoCo assembly world (SI units)."""

    timestep: float = 0.004
    """Physics step (s)."""
    kp: float = 1000.0
    """Position servo stiffness (N m / rad); torque stays limited to the hardware 7 / 5 N m."""
    kv: float = 2.0
    """Position servo velocity gain (N m s / rad): damps the swing of cantilevered parts."""
    weld_solref: tuple[float, float] = (0.008, 1.0)
    """Weld time constant (s, >= 2 timesteps or MuJoCo clamps it) and damping ratio."""
    weld_solimp: tuple[float, float, float, float, float] = (0.95, 0.99, 0.001, 0.5, 2.0)
    """Weld impedance (MuJoCo solimp)."""
    latch_pos_tol_m: float = 0.012
    """An end face latches only when its cube centre is this close to the connector's (m)."""
    latch_angle_tol_rad: float = float(np.radians(8.0))
    """... and its orientation this close to the lattice orientation (rad)."""
    servo_tol_rad: float = float(np.radians(2.0))
    """A joint has reached its target when within this angle (rad)."""
    servo_timeout_s: float = 2.0
    """Time after the trajectory's end for the joints (and a step's free end) to arrive (s)."""
    topple_tol_m: float = 0.03
    """A standing metamodule whose part is this far from its lattice pose has toppled (m)."""
    contact_depth_m: float = 0.0005
    """Penetration (m) from which a contact between two metamodules is a collision."""
    path_time_scale: float = 1.3
    """Each transition's path takes this many times the planner's duration (the joints at
    1 / scale of their rated speed): at the rated speed the loaded servos of a cantilevered
    arm lag up to 1.5 deg behind their path (torque-limited), enough to graze a neighbour
    passed one cell away (docs/mujoco_assembly.md, "Path speed"); 1: the rated speed."""
    placement_settle_s: float = 1.0
    """After a run the physics goes on this long, every servo holding, before the placement
    error is measured: the last metamodule's joints are still arriving as its seed fills
    (within servo_tol_rad; 2.5 mm off at the end, 0.5 mm a second later) (s)."""
    path_lag_rad: float | None = None
    """When set: a transition's path waits while a joint lags further than this behind its
    target, so that lagging joints (torque-limited under load) stay on the planned path;
    None: the targets run at the hardware speeds whatever the joints do (rad)."""
    sleep: bool = True
    """Metamodules at rest (no transition under way) may sleep: MuJoCo's sleeping islands take
    a tree whose velocities stay under ``sleep_tolerance`` out of the pipeline (no dynamics,
    welds or contacts among sleepers) until a contact with an awake tree or MujocoWorld wakes
    it; a mover never sleeps. False: every metamodule is stepped all the time."""
    sleep_tolerance: float = 3e-5
    """Velocity under which a resting tree may sleep (m/s; rotations scaled by the geoms'
    size, MuJoCo's ``opt.sleep_tolerance``)."""
    batch_steps: bool = True
    """Step the physics between the world's checks in one Python call, the servo targets of
    every step computed at once (the same steps as one call per step); False: one Python
    call per physics step (the benchmark's baseline)."""
    check_every: int = 5
    """Physics steps between checks of motions, contacts and welds."""
    latch_s: tuple[float, float] = (0.3, 1.2)
    """Time the connector takes to latch (uniform, seeded) before the old end lets go (s)."""
    latency_s: float = 0.05
    """Broadcast delivery delay (s), as in the lattice world."""
    deadlock_s: float = 300.0
    """No seed taken or filled for this long (physics time) is a dead-lock (s)."""
    max_time_s: float = 3000.0
    """Physics time limit of one run (s)."""

    def __post_init__(self) -> None:
        if not (np.isfinite(self.path_time_scale) and self.path_time_scale > 0):
            raise ValueError(f"path_time_scale: must be > 0, got {self.path_time_scale}")
        if not (np.isfinite(self.placement_settle_s) and self.placement_settle_s >= 0):
            raise ValueError(f"placement_settle_s: must be >= 0, got {self.placement_settle_s}")

    def model_params(self) -> PhysicsParams:
        """The model builder's parameters with this world's timestep and servo gains."""
        return PhysicsParams(timestep=self.timestep, kp=self.kp, kv=self.kv)
