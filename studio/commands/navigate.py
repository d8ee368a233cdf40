"""`roombots navigate`: a steerable gait walks to a target round obstacles (sim.locomotion.steering).

Everything is checked before the physics starts (the gait file and its steering object, the
target, the heading, the obstacle file, the frames file): a bad input exits 2 with one line
naming it and writes nothing.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
from typing import TYPE_CHECKING, Any

import numpy as np

from planner.floor_nav import FloorMap, NavError, Obstacles, load_obstacles, open_floor
from studio.commands.outputs import writable_file
from studio.commands.replay import load_gait

if TYPE_CHECKING:
    from sim.locomotion.steering.rough_floor import RoughFloor

MAX_TIME_S = 600.0
FRAME_RATE_HZ = 25.0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("navigate", help="walk a steerable gait to a target round obstacles")
    p.add_argument("gait", help="steerable gait file (web_assets/gaits/<ROBOT>.json)")
    p.add_argument("--to", required=True, metavar="X,Y", help="target (m, from the start)")
    p.add_argument("--heading", type=float, help="arrive travelling along this heading (deg)")
    p.add_argument("--obstacles", help="obstacle file (roombots-obstacles, docs/formats.md)")
    p.add_argument("--seed", type=int, default=0, help="seed of the start's perturbation")
    p.add_argument("--max-time", type=float, default=120.0, help="give up after (s)")
    p.add_argument("--frames", help="write the pose stream (roombots-frames .npz)")
    p.add_argument("--threads", type=int, default=1, help="physics threads (1..64)")
    p.add_argument(
        "--controller",
        choices=("predictive", "feedback"),  # sim.locomotion.steering.record.CONTROLLERS
        help="the navigator (default: the gait file's steering.controller, else feedback)",
    )
    p.add_argument(
        "--bumps-cm",
        type=float,
        default=0.0,
        help="an unstructured floor: seeded smooth bumps this high (cm, up to 10; 0: flat)",
    )
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def parse_target(text: str) -> tuple[float, float]:
    """``X,Y`` in metres, else UsageError naming --to."""
    from studio.cli import UsageError

    parts = text.split(",")
    try:
        if len(parts) != 2:
            raise ValueError
        x, y = float(parts[0]), float(parts[1])
    except ValueError:
        raise UsageError(f"--to must be X,Y in metres, got {text[:60]!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)):
        raise UsageError(f"--to must be finite numbers, got {text[:60]!r}")
    return x, y


def prepare(args: argparse.Namespace) -> dict[str, Any]:
    """Every input checked (UsageError on the first bad one), nothing run or written."""
    from sim.locomotion.steering.optimize import law_from_record
    from sim.locomotion.steering.record import check_axis_parts, check_steering
    from studio.cli import UsageError
    from studio.commands.replay import robot_of

    target = parse_target(args.to)
    if args.heading is not None and not math.isfinite(args.heading):
        raise UsageError(f"--heading must be a finite angle in degrees, got {args.heading}")
    if not 1.0 <= args.max_time <= MAX_TIME_S:
        raise UsageError(f"--max-time must be in [1, {MAX_TIME_S:g}] s, got {args.max_time}")
    if not 0 <= args.seed < 2**32:
        raise UsageError(f"--seed must be in 0..2^32-1, got {args.seed}")
    if not 1 <= args.threads <= 64:
        raise UsageError(f"--threads must be 1..64, got {args.threads}")
    if not 0 <= args.bumps_cm <= 10:  # also refuses nan
        raise UsageError(f"--bumps-cm must be in [0, 10] cm, got {args.bumps_cm}")
    path = pathlib.Path(args.gait)
    record = load_gait(path)
    robot = robot_of(record["robot"], path)
    try:
        steering = check_steering(record, robot.n_joints, len(robot.edges))
        check_axis_parts(steering, robot.part_names)
    except ValueError as exc:
        raise UsageError(f"{path}: {exc}") from None
    try:
        obstacles = load_obstacles(args.obstacles) if args.obstacles else open_floor([target])
        fmap = FloorMap.build(obstacles, float(steering["radius_m"]))
        from sim.locomotion.steering.navigate import check_targets

        heading = None if args.heading is None else np.array([math.radians(args.heading)])
        check_targets(fmap, np.array([target]), heading)
    except NavError as exc:
        raise UsageError(str(exc)) from None
    frames = writable_file(args.frames, "--frames")
    return {
        "record": record,
        "robot": robot,
        "law": law_from_record(record, robot),
        "steering": steering,
        "obstacles": obstacles,
        "target": target,
        "heading": heading,
        "frames": frames,
        "floor": rough_floor(args.bumps_cm, args.seed, obstacles),
    }


def rough_floor(bumps_cm: float, seed: int, obstacles: Obstacles) -> RoughFloor | None:
    """The bumps of ``--bumps-cm`` over the map, 10 m round the start at most (None: flat)."""
    if bumps_cm <= 0:
        return None
    from sim.locomotion.steering.rough_floor import RoughFloor

    half = min(10.0, max(abs(v) for v in obstacles.bounds) + 0.5)  # 1001 x 1001 samples at most
    return RoughFloor(height_m=bumps_cm / 100.0, half_m=half, seed=seed)


def run(args: argparse.Namespace) -> int:
    from sim.assembly.frames import FrameRecorder
    from sim.locomotion.steering.navigate import NavParams, navigate
    from sim.locomotion.steering.world import WalkWorld
    from sim.model_builder import PhysicsParams

    job = prepare(args)
    record = job["record"]
    params = PhysicsParams(**record.get("physics", {}))
    world = WalkWorld(
        job["robot"], params, job["obstacles"], nthread=args.threads, floor=job["floor"]
    )
    recorder = FrameRecorder(
        list(world.part_names),
        {
            "robot": str(record["robot"]),
            "gait": str(args.gait),
            "target_m": list(job["target"]),
            "heading_deg": args.heading,
            "seed": args.seed,
            "frame_rate_hz": FRAME_RATE_HZ,
            "origin_m": [float(v) for v in world.origin],
        },
    )
    every = max(1, int(round(1.0 / (FRAME_RATE_HZ * world.model.opt.timestep))))
    import mujoco

    from sim.assembly.frames import Frame

    data = mujoco.MjData(world.model)

    def on_frames(times: np.ndarray, states: np.ndarray) -> None:
        for t, s in zip(times, states, strict=True):
            pos, quat = world.part_poses(s, data)
            recorder.add(Frame(float(t), pos.astype(np.float32), quat.astype(np.float32)))

    with world:
        res = navigate(
            world,
            job["law"],
            job["steering"],
            job["obstacles"],
            np.array([job["target"]]),
            np.random.default_rng(args.seed),
            NavParams(max_time_s=float(args.max_time), controller=args.controller),
            headings=job["heading"],
            on_frames=on_frames if job["frames"] is not None else None,
            frame_every=every,
        )[0]
    if job["frames"] is not None:
        recorder.save(job["frames"])
    out = res.as_json()
    if args.json:
        print(json.dumps({"gait": str(args.gait), "robot": str(record["robot"]), **out}))
    else:
        line = (
            f"reached {'yes' if res.reached else 'no'}  final_error_m {res.final_error_m:.3f}  "
            f"time_s {res.time_s:.1f}  path_length_m {res.path_length_m:.2f}  "
            f"collisions {res.collisions}"
        )
        if res.final_heading_error_deg is not None:
            line += f"  final_heading_error_deg {res.final_heading_error_deg:.0f}"
        print(line)
    return 0
