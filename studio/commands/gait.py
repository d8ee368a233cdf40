"""`roombots gait`: optimise a gait for a robot and write the gait file (sim.locomotion.optimize)."""

from __future__ import annotations

import argparse
import json
import pathlib

from tqdm import tqdm

from sim.locomotion.evaluate import EpisodeSpec
from sim.locomotion.gait import SETTINGS
from sim.locomotion.optimize import OPTIMIZERS, run_gait
from sim.locomotion.robots import ROBOT_NAMES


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
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from studio.cli import UsageError

    if args.particles < 2 or args.iterations < 1:
        raise UsageError("--particles must be >= 2 and --iterations >= 1")
    bar = tqdm(total=args.iterations, desc=f"gait {args.robot} {args.mode}", unit="it")

    def progress(it: int, best: float) -> None:
        bar.update(1)
        bar.set_postfix(best=f"{best * 100:.2f} cm/s")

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
    pathlib.Path(args.output).write_text(json.dumps(record, indent=1))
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
