"""Navigation benchmark (issue 21's figures): steerable gaits walking to targets.

For each walker (default PER and Quad6, their web_assets/gaits/<ROBOT>.json):
- open floor: ``--targets`` targets 2 m away, their directions drawn by ``--seed``, one start
  each (perturbed by the same seed); a target counts when the robot comes to rest within
  0.15 m of it at an average speed (2 m / time) of at least half its straight gait's speed
  (the steering map's turn 0, speed 1 entry, or the base gait's before a closed-loop search
  changed it, whichever is faster: sim.locomotion.steering.record.straight_speed);
- a wall between: the same targets, each with a 1.2 m x 0.1 m wall across the straight line at
  its middle; the same test.
Then the stool template's current-design robot (its recipe's metamodules in their design
configurations, studio.core.design_robot): a small steerable-gait search and one 1 m target.

    nice -n 10 python bench/bench_navigate.py [--robots PER Quad6] [--targets 10] [--seed 0]
        [--no-stool] [--controller predictive|feedback] [--bumps-cm H] [--model-friction F]
        [--out FILE.json] [--plot FILE.png]

``--controller`` overrides each gait file's navigator (steering.controller); ``--bumps-cm``
puts the walks on an unstructured floor (sim.locomotion.steering.rough_floor, drawn by the
seed), which the predictive navigator's model of the robot does not know; ``--model-friction``
gives that model F x the world's friction (a model wrong by that much).

``--plot`` draws each walker's open-floor tracks, one panel per target (the times along them in
s), into a PNG.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from planner.floor_nav import Box, Obstacles
from sim.locomotion.robots import get_robot
from sim.locomotion.steering.navigate import NavParams, PredictiveParams, navigate
from sim.locomotion.steering.optimize import law_from_record, steerable_gait
from sim.locomotion.steering.record import CONTROLLERS, straight_speed
from sim.locomotion.steering.rough_floor import RoughFloor
from sim.locomotion.steering.world import WalkWorld
from sim.model_builder import PhysicsParams

ROOT = Path(__file__).resolve().parents[1]
GAITS = ROOT / "web_assets" / "gaits"
DIST_M = 2.0
TOLERANCE_M = 0.15


def targets(n: int, seed: int, dist: float = DIST_M) -> np.ndarray:
    ang = np.random.default_rng(np.random.SeedSequence([seed, 21])).uniform(0, 2 * np.pi, n)
    return np.stack([dist * np.cos(ang), dist * np.sin(ang)], axis=1)


def wall_across(t: np.ndarray, half: float = 3.5) -> Obstacles:
    """A 1.2 m x 0.1 m wall across the line from the origin to ``t`` at its middle (a box
    rotated to the nearest axis-aligned box that still crosses the line: the map holds only
    axis-aligned boxes, so the wall is the one of the line's dominant axis)."""
    mx, my = t / 2
    if abs(t[0]) >= abs(t[1]):
        box = Box((mx - 0.05, my - 0.6), (mx + 0.05, my + 0.6))
    else:
        box = Box((mx - 0.6, my - 0.05), (mx + 0.6, my + 0.05))
    return Obstacles((-half, -half, half, half), (box,), "wall")


def open_map(half: float = 3.5) -> Obstacles:
    return Obstacles((-half, -half, half, half), (), "open")


def score(res, straight: float) -> dict:
    """The run's figures: ``counts`` with the average speed over the straight 2 m, and
    ``counts_on_path`` over the first planned path (round a wall it is 2.6 to 2.8 m)."""
    avg = DIST_M / res.time_s if res.time_s > 0 else 0.0
    avg_path = res.planned_length_m / res.time_s if res.time_s > 0 else 0.0
    near = res.reached and res.final_error_m <= TOLERANCE_M
    return {
        **res.as_json(),
        "avg_speed_m_s": avg,
        "avg_speed_on_path_m_s": avg_path,
        "counts": bool(near and avg >= 0.5 * straight),
        "counts_on_path": bool(near and avg_path >= 0.5 * straight),
    }


def run_walker(
    name: str,
    n: int,
    seed: int,
    max_time: float,
    gaits: Path = GAITS,
    tracks: list | None = None,
    controller: str | None = None,
    bumps_cm: float = 0.0,
    model_friction: float = 1.0,
) -> dict:
    """The walker's figures; with ``tracks`` (a list) its open-floor walk is appended to it."""
    rec = json.loads((gaits / f"{name}.json").read_text())
    robot = get_robot(str(rec["robot"]))
    law = law_from_record(rec, robot)
    params = PhysicsParams(**rec.get("physics", {}))
    straight = straight_speed(rec["steering"])
    tg = targets(n, seed)
    out: dict = {"walker": name, "straight_m_s": straight}
    t0 = time.process_time()
    floor = RoughFloor(height_m=bumps_cm / 100.0, seed=seed) if bumps_cm > 0 else None
    predictive = PredictiveParams(model_friction_scale=model_friction)
    with WalkWorld(robot, params, open_map(), nthread=2, floor=floor) as w:
        res = navigate(
            w,
            law,
            rec["steering"],
            open_map(),
            tg,
            np.random.default_rng(seed),
            NavParams(max_time_s=max_time, controller=controller),
            on_walk=None if tracks is None else tracks.append,
            predictive=predictive,
        )
    out["open"] = [score(r, straight) for r in res]
    walls = []
    for k, t in enumerate(tg):
        obs = wall_across(t)
        with WalkWorld(robot, params, obs, nthread=2, floor=floor) as w:
            r = navigate(
                w,
                law,
                rec["steering"],
                obs,
                t[None],
                np.random.default_rng([seed, k]),
                NavParams(max_time_s=max_time, controller=controller),
                predictive=predictive,
            )[0]
        walls.append(score(r, straight))
    out["wall"] = walls
    out["cpu_s"] = time.process_time() - t0
    return out


def plot_tracks(path: str, walks: list, figures: list[dict], tg: np.ndarray) -> None:
    """One row of panels per walker: each open-floor target's track, the target a star."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, cols = len(walks), len(tg)
    fig, axes = plt.subplots(rows, cols, figsize=(2.6 * cols, 2.8 * rows), squeeze=False)
    for row, (walk, f) in enumerate(zip(walks, figures, strict=True)):
        seg = float(walk.times[1] - walk.times[0]) if len(walk.times) > 1 else 1.0
        for p, ax in enumerate(axes[row]):
            r = f["open"][p]
            k = min(len(walk.times) - 1, int(round(r["time_s"] / seg)))
            xy = walk.xy[p, : k + 1]
            ax.plot(xy[:, 0], xy[:, 1], lw=0.8)
            ax.plot(*tg[p], "r*", ms=10)
            ax.plot(0, 0, "ko", ms=4)
            for i in range(0, k, int(round(10 / seg))):
                ax.annotate(f"{i * seg:.0f}", xy[i], fontsize=6)
            mark = "counts" if r["counts"] else ("reached" if r["reached"] else "missed")
            ax.set_title(f"{f['walker']}: {r['time_s']:.0f} s, {mark}", fontsize=8)
            ax.set_aspect("equal")
            ax.tick_params(labelsize=6)
    fig.tight_layout()
    fig.savefig(path, dpi=80)


def stool(seed: int, max_time: float, controller: str | None = None) -> dict:
    from planner.io.templates import load_template
    from planner.recipes.solver import solve_recipe
    from studio.core.design_robot import design_structure

    shape = load_template("stool")
    recipe = solve_recipe(list(shape.cells), "SRZ", 20.0, "stool")
    ds = design_structure(recipe, "stool")
    path = Path(tempfile.mkdtemp()) / "stool.structure.json"
    path.write_text(json.dumps(ds.structure))
    t0 = time.process_time()
    rec = steerable_gait(str(path), particles=8, iterations=6, seed=seed, popsize=6, generations=3)
    robot = get_robot(str(path))
    st = rec["steering"]
    straight = next(e["speed_m_s"] for e in st["map"] if e["turn"] == 0 and e["speed"] == 1)
    out = {
        "modules": ds.modules,
        "turned_modules": ds.turned,
        "validated_cm_s": rec["validated"]["mean_cm_s"],
        "collided_starts": rec["validated"]["collided"],
        "straight_m_s": straight,
        "map": st["map"],
    }
    target = np.array([[1.0, 0.0]])
    obs = Obstacles((-3, -3, 3, 3), (), "open")
    with WalkWorld(robot, PhysicsParams(**rec.get("physics", {})), obs, nthread=2) as w:
        r = navigate(
            w,
            law_from_record(rec, robot),
            st,
            obs,
            target,
            np.random.default_rng(seed),
            NavParams(max_time_s=max_time, controller=controller),
        )[0]
    out["navigate_1m"] = r.as_json()
    out["cpu_s"] = time.process_time() - t0
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="Navigation benchmark (issue 21)")
    ap.add_argument("--robots", nargs="+", default=["PER", "Quad6"])
    ap.add_argument("--targets", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--max-time", type=float, default=120.0)
    ap.add_argument("--no-stool", action="store_true")
    ap.add_argument(
        "--gaits", type=Path, default=GAITS, help="folder of <ROBOT>.json steerable gait files"
    )
    ap.add_argument(
        "--controller",
        choices=CONTROLLERS,
        default=None,
        help="the navigator: predictive (on the robot's model) or the heading feedback law "
        "(default: each gait file's steering.controller, else feedback)",
    )
    ap.add_argument(
        "--bumps-cm",
        type=float,
        default=0.0,
        help="walk on an unstructured floor: seeded bumps this high (cm; the seed's)",
    )
    ap.add_argument(
        "--model-friction",
        type=float,
        default=1.0,
        help="the predictive navigator's model has this share of the world's friction",
    )
    ap.add_argument("--out", help="write the figures as JSON")
    ap.add_argument("--plot", help="draw the open-floor tracks into this PNG")
    args = ap.parse_args(argv)
    figures: dict = {
        "controller": args.controller,
        "seed": args.seed,
        "targets": args.targets,
        "walkers": [],
    }
    walks: list = []
    for name in args.robots:
        f = run_walker(
            name,
            args.targets,
            args.seed,
            args.max_time,
            args.gaits,
            walks if args.plot else None,
            args.controller,
            args.bumps_cm,
            args.model_friction,
        )
        figures["walkers"].append(f)
        for what in ("open", "wall"):
            rs = f[what]
            print(
                f"{name} {what}: {sum(r['counts'] for r in rs)}/{len(rs)} "
                f"({sum(r['counts_on_path'] for r in rs)} by the speed along the planned path) within "
                f"{TOLERANCE_M} m at >= half the straight speed ({f['straight_m_s'] * 100:.1f} "
                f"cm/s); reached {sum(r['reached'] for r in rs)}; median error "
                f"{np.median([r['final_error_m'] for r in rs]):.2f} m; collisions "
                f"{sum(r['collisions'] for r in rs)}; cpu {f['cpu_s']:.0f} s",
                flush=True,
            )
    if not args.no_stool:
        s = stool(args.seed, args.max_time, args.controller)
        figures["stool"] = s
        n = s["navigate_1m"]
        print(
            f"stool design robot: {s['modules']} modules ({s['turned_modules']} turned), "
            f"straight {s['straight_m_s'] * 100:.2f} cm/s (validated {s['validated_cm_s']:.2f}, "
            f"{s['collided_starts']} collided starts); 1 m target: reached {n['reached']}, "
            f"error {n['final_error_m']:.2f} m, {n['time_s']:.0f} s",
            flush=True,
        )
    if args.out:
        Path(args.out).write_text(json.dumps(figures, indent=1))
    if args.plot:
        plot_tracks(args.plot, walks, figures["walkers"], targets(args.targets, args.seed))
        print(f"tracks: {args.plot}")

    return 0


if __name__ == "__main__":
    sys.exit(main())
