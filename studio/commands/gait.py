"""`roombots gait`: optimise a gait for a robot and write the gait file (sim.locomotion.optimize)."""

from __future__ import annotations

import argparse
import json

from tqdm import tqdm

from sim.locomotion.evaluate import EpisodeSpec
from sim.locomotion.gait import SETTINGS
from sim.locomotion.optimize import OPTIMIZERS, run_gait
from sim.locomotion.robots import ROBOT_NAMES
from studio.commands.outputs import writable_file, write_text
from studio.commands.replay import robot_of
from studio.core.gait_file import MAX_DURATION


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("gait", help="optimise a CPG gait in MuJoCo (two-layer PSO or a baseline)")
    p.add_argument(
        "--robot", required=True, help=f"{'|'.join(ROBOT_NAMES)} or a structure JSON file"
    )
    p.add_argument("--mode", required=True, choices=tuple(SETTINGS), help="joint-mode setting")
    p.add_argument("--optimizer", default="pso", choices=tuple(OPTIMIZERS))
    p.add_argument("--particles", type=int, default=50, help="swarm / population size")
    p.add_argument("--iterations", type=int, default=100, help="iterations (generations)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--duration", type=float, default=EpisodeSpec.duration, help="episode (s)")
    p.add_argument("--threads", type=int, default=2, help="physics threads")
    p.add_argument("-o", "--output", required=True, help="gait file to write (JSON)")
    p.add_argument("--json", action="store_true", help="print the validated result as JSON")
    p.add_argument(
        "--steerable",
        action="store_true",
        help="a steerable gait for `roombots navigate`: oscillation on 24 s episodes, then the "
        "steering directions and the measured steering map (docs/locomotion.md)",
    )
    p.add_argument("--generations", type=int, default=6, help="steering search generations")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from studio.cli import UsageError

    if not 2 <= args.particles <= 10_000 or not 1 <= args.iterations <= 100_000:
        raise UsageError("--particles must be 2..10000 and --iterations 1..100000")
    if not EpisodeSpec.settle < args.duration <= MAX_DURATION:
        raise UsageError(
            f"--duration must be over the {EpisodeSpec.settle:g} s settling time and at most "
            f"{MAX_DURATION:g} s, got {args.duration}"
        )
    if not 1 <= args.threads <= 64:
        raise UsageError(f"--threads must be 1..64, got {args.threads}")
    output = writable_file(args.output, "-o")
    assert output is not None
    robot_of(args.robot, "--robot")
    bar = tqdm(total=args.iterations, desc=f"gait {args.robot} {args.mode}", unit="it")

    def progress(it: int, best: float) -> None:
        bar.update(1)
        bar.set_postfix(best=f"{best * 100:.2f} cm/s")

    if args.steerable:
        return _steerable(args, output, bar)
    try:
        record = run_gait(
            args.robot,
            args.mode,
            args.optimizer,
            args.particles,
            args.iterations,
            args.seed,
            EpisodeSpec(duration=args.duration),
            nthread=args.threads,
            progress=progress,
        )
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    finally:
        bar.close()
    write_text(output, json.dumps(record, indent=1), "-o")
    val = record["validated"]
    if args.json:
        print(json.dumps({"output": args.output, **val}))
    else:
        modes = " ".join(j["mode"][:3] for j in record["joints"])
        sel = record.get("selection", {})
        chosen = ""
        if sel.get("chosen", -1) >= 0:
            k = sel["chosen"]
            chosen = (
                f"; chosen: its no. {k + 1} of {len(sel['search_cm_s'])} best, "
                f"{sel['search_cm_s'][k]:.2f} cm/s in the search, {sel['rescored_cm_s'][k]:.2f} "
                f"re-scored from {sel['starts']} starts"
            )
        print(
            f"{args.robot} {args.mode} ({args.optimizer}, seed {args.seed}): validated "
            f"{val['mean_cm_s']:.2f} +- {val['spread_cm_s']:.2f} cm/s over 10 perturbed starts "
            f"(best during search {record['best_fitness_cm_s']:.2f} cm/s{chosen}; modes {modes}; "
            f"{record['diverged_episodes']} diverged episodes) -> {args.output}"
        )
    return 0


def _steerable(args: argparse.Namespace, output, bar: tqdm) -> int:  # noqa: ANN001 - a Path
    from sim.locomotion.steering.optimize import steerable_gait
    from studio.cli import UsageError

    if args.mode != "oscillation":
        raise UsageError("--steerable gaits use --mode oscillation")
    if not 1 <= args.generations <= 1000:
        raise UsageError(f"--generations must be 1..1000, got {args.generations}")

    def progress(stage: str, it: int, best: float) -> None:
        if stage == "base":
            bar.update(1)
        else:
            bar.set_postfix(steering=f"{it}/{args.generations} {best:.3f} rad/s")

    try:
        record = steerable_gait(
            args.robot,
            args.particles,
            args.iterations,
            args.seed,
            generations=args.generations,
            nthread=args.threads,
            progress=progress,
        )
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    finally:
        bar.close()
    write_text(output, json.dumps(record, indent=1), "-o")
    st = record["steering"]
    if args.json:
        print(json.dumps({"output": args.output, "steering": st["map"]}))
    else:
        rates = ", ".join(
            f"{e['turn']:+g}: {e['turn_rate_rad_s']:+.3f}" for e in st["map"] if e["speed"] == 1
        )
        print(
            f"{args.robot} steerable: straight {st['fit']['speed_m_s'] * 100:.2f} cm/s; turn "
            f"rate (rad/s) by turn input {rates} -> {args.output}"
        )
    return 0
