"""`roombots assemble RECIPE.json --world mujoco`: the physical assembly (sim.assembly.world).

With ``--seeds N`` it runs both worlds for seeds 0..N-1 and reports whether they agree on
success, and why they differ where they do (sim.assembly.compare).
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Mapping
from typing import Any

from studio.cli import UsageError
from studio.commands.report import print_result


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--frames", help="--world mujoco: write the pose stream to this .npz file")
    p.add_argument(
        "--frame-rate", type=float, default=30.0, help="--world mujoco: frames per second (30)"
    )
    p.add_argument(
        "--max-time",
        type=float,
        default=None,
        help="--world mujoco: physics time limit in seconds (default 3000)",
    )


def run(args: argparse.Namespace, recipe, starts) -> int:
    from sim.assembly.compare import compare_worlds
    from sim.assembly.params import AssemblyPhysics
    from sim.assembly.world import run_mujoco_assembly

    if not 0 < args.frame_rate <= 1000:
        raise UsageError(f"--frame-rate must be in (0, 1000], got {args.frame_rate}")
    physics = None
    if args.max_time is not None:
        if not args.max_time > 0:
            raise UsageError(f"--max-time must be positive, got {args.max_time}")
        physics = AssemblyPhysics(max_time_s=args.max_time)
    if args.frames and args.seeds is not None:
        raise UsageError("--frames writes one run: give --seed, not --seeds")
    try:
        if args.seeds is not None:
            summary = compare_worlds(
                recipe,
                args.strategy,
                range(args.seeds),
                starts,
                args.condition,
                physics,
                params=args.params,
                progress=lambda row: print(
                    f"seed {row.seed}: lattice {row.lattice['success']}, mujoco "
                    f"{row.mujoco['success']}",
                    file=sys.stderr,
                ),
            )
            _print_summary(summary, args.json)
            return 0
        result = run_mujoco_assembly(
            recipe,
            args.strategy,
            args.seed,
            starts,
            args.condition,
            physics=physics,
            frame_rate_hz=args.frame_rate,
            frames_path=args.frames,
            params=args.params,
        )
    except ValueError as exc:
        raise UsageError(str(exc)) from exc
    return print_result(args, result)


def _print_summary(summary: Mapping[str, Any], as_json: bool) -> None:
    if as_json:
        print(json.dumps(summary))
        return
    print(f"{summary['runs']} seeds, {summary['type']} {summary['recipe']}, {summary['strategy']}")
    print(f"  lattice success: {100 * summary['lattice_success']:.0f} %")
    print(f"  mujoco success:  {100 * summary['mujoco_success']:.0f} %")
    print(f"  agreement:       {100 * summary['agreement']:.0f} %")
    for row in summary["rows"]:
        if not row["agree"]:
            print(f"  seed {row['seed']}: {row['why']}")
