"""`roombots replay GAIT.json`: re-evaluate a gait file and print its validated speed."""

from __future__ import annotations

import argparse
import json
import pathlib

from sim.locomotion.optimize import replay


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("replay", help="re-evaluate a gait file in MuJoCo")
    p.add_argument("gait", help="gait file written by `roombots gait`")
    p.add_argument("--threads", type=int, default=2, help="physics threads")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from studio.cli import UsageError

    path = pathlib.Path(args.gait)
    try:
        record = json.loads(path.read_text())
        val = replay(record, nthread=args.threads)
    except (OSError, ValueError, KeyError) as exc:
        raise UsageError(f"cannot replay {path}: {exc}") from None
    if args.json:
        print(json.dumps({"gait": str(path), "robot": record["robot"], **val}))
    else:
        print(
            f"{record['robot']} {record['mode']}: {val['mean_cm_s']:.2f} +- "
            f"{val['spread_cm_s']:.2f} cm/s over 10 perturbed starts "
            f"(file says {record['validated']['mean_cm_s']:.2f})"
        )
    return 0
