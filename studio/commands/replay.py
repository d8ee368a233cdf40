"""`roombots replay GAIT.json`: re-evaluate a gait file and print its validated speed.

The file is checked against its schema first (studio.core.gait_file: types, bounds, no unknown
keys, one entry per joint of its robot): a bad one exits 2 with one line naming the field.
"""

from __future__ import annotations

import argparse
import json
import pathlib
from typing import Any

from planner.io.formats import FormatError, load_json_file
from sim.locomotion.optimize import replay
from studio.core.gait_file import check_against_robot, check_gait
from studio.core.service import BadInput


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("replay", help="re-evaluate a gait file in MuJoCo")
    p.add_argument("gait", help="gait file written by `roombots gait`")
    p.add_argument("--threads", type=int, default=2, help="physics threads (1..64)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def load_gait(path: pathlib.Path) -> dict[str, Any]:
    """The gait file at ``path``, checked against its schema and its robot (UsageError)."""
    from studio.cli import UsageError

    try:
        record = check_gait(load_json_file(path))
    except (FormatError, BadInput) as exc:
        raise UsageError(f"{path}: {exc}") from None
    robot = robot_of(record["robot"], path)
    try:
        check_against_robot(record, robot.n_joints, len(robot.edges))
    except BadInput as exc:
        raise UsageError(f"{path}: {exc}") from None
    return record


def robot_of(name: str, path: pathlib.Path | str) -> Any:
    """sim's robot ``name`` (a built-in one or a structure file), else UsageError."""
    from sim.locomotion.robots import get_robot
    from studio.cli import UsageError

    try:
        return get_robot(name)
    # a structure file is read by sim as it is: whatever it raises on a bad one is a bad file
    except (OSError, ValueError, KeyError, TypeError, IndexError, AttributeError) as exc:
        raise UsageError(f"{path}: robot {name[:80]!r}: {str(exc)[:200]}") from None


def run(args: argparse.Namespace) -> int:
    from studio.cli import UsageError

    if not 1 <= args.threads <= 64:
        raise UsageError(f"--threads must be 1..64, got {args.threads}")
    path = pathlib.Path(args.gait)
    record = load_gait(path)
    try:
        val = replay(record, nthread=args.threads)
    except ValueError as exc:
        raise UsageError(f"cannot replay {path}: {exc}") from None
    said = record.get("validated", {}).get("mean_cm_s")
    if args.json:
        print(json.dumps({"gait": str(path), "robot": record["robot"], **val}))
    else:
        print(
            f"{record['robot']} {record['mode']}: {val['mean_cm_s']:.2f} +- "
            f"{val['spread_cm_s']:.2f} cm/s over 10 perturbed starts"
            + ("" if said is None else f" (file says {said:.2f})")
        )
    return 0
