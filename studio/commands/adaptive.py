"""What `roombots room`, `roombots reshape` and `roombots assemble --fail` share: the world
engine, the arguments, running one seed or many, and the report."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from typing import Any

import numpy as np

from planner.control.force import STRATEGIES
from planner.control.params import DEFAULT_PARAMS, with_overrides
from studio.cli import UsageError
from studio.core.job_kinds import WORLDS

MUJOCO_ENGINE = "sim.assembly.adaptive"
"""Where sim's MuJoCo engine for adaptive runs lives (``mujoco_engine``)."""


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--strategy", default="reserve", choices=STRATEGIES)
    p.add_argument("--world", default="lattice", choices=WORLDS)
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--seeds", type=int, default=None, help="run seeds 0..N-1 and summarise")
    p.add_argument("--fail", type=int, default=0, help="N metamodules stop for good (faults)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="set a controller parameter (a ControllerParams field); repeatable",
    )


def engine(world: str) -> Any:
    """The world's engine (planner.adaptive.engine.Engine)."""
    if world == "lattice":
        from planner.adaptive import lattice_engine

        return lattice_engine
    from studio.core import service

    try:
        return service.optional_module(MUJOCO_ENGINE, "the MuJoCo engine").mujoco_engine
    except (service.Unavailable, AttributeError) as exc:
        raise UsageError(f"--world mujoco: {exc}") from exc


def checked(args: argparse.Namespace) -> argparse.Namespace:
    """``args`` with ``params`` parsed; UsageError naming a bad --param, --seeds or --fail."""
    try:
        args.params = with_overrides(DEFAULT_PARAMS, args.param)
    except ValueError as exc:
        raise UsageError(f"--param: {exc}") from exc
    if args.seeds is not None and not 1 <= args.seeds <= 10000:
        raise UsageError(f"--seeds must be 1..10000, got {args.seeds}")
    if not 0 <= args.fail <= 64:
        raise UsageError(f"--fail must be 0..64, got {args.fail}")
    return args


def progress_bar(desc: str = "seeds filled") -> Callable[[int, int, float], None]:
    from tqdm import tqdm

    bar = tqdm(total=None, unit="seed", desc=desc, file=sys.stderr, leave=False)

    def progress(filled: int, total: int, t: float) -> None:
        bar.total = total
        bar.n = filled
        bar.set_postfix_str(f"t={t:.0f} s")
        bar.refresh()

    return progress


def run_seeds(args: argparse.Namespace, one: Callable[..., Any]) -> int:
    """``one(seed, progress)`` -> AdaptiveResult for --seed, or for seeds 0..N-1 (summarised);
    prints the result. ValueError from a run is a UsageError (nothing was written)."""
    try:
        if args.seeds is None:
            out = one(args.seed, progress_bar()).to_json()
            out.pop("moves_per_metamodule", None)
            return _print(args, out)
        from tqdm import tqdm

        results = [
            one(seed, None).to_json()
            for seed in tqdm(range(args.seeds), desc="runs", file=sys.stderr, leave=False)
        ]
    except ValueError as exc:
        raise UsageError(str(exc)) from exc
    return _print(args, summary(results))


def summary(results: list[dict[str, Any]]) -> dict[str, Any]:
    """Success and moves over runs, and whatever the runs report beside them."""
    ok = np.array([r["success"] for r in results], dtype=float)
    moves = np.array([r["moves_total"] for r in results], dtype=float)
    coll = np.array([r["collisions"] for r in results], dtype=float)
    wall = np.array([r["wall_time_s"] for r in results], dtype=float)
    out: dict[str, Any] = {
        "runs": len(results),
        "success_rate": float(ok.mean()),
        "moves_mean": float(moves.mean()),
        "collisions_total": int(coll.sum()),
        "collision_free_rate": float((coll == 0).mean()),
        "wall_time_s_mean": float(wall.mean()),
        "wall_time_s_max": float(wall.max()),
        "deadlocks": [r["deadlock"] for r in results if r["deadlock"]],
    }
    welds = [r["max_weld_error_mm"] for r in results if r.get("max_weld_error_mm") is not None]
    if welds:
        out["max_weld_error_mm"] = float(max(welds))
        out["collisions_per_run"] = [int(c) for c in coll]
    scratch = [r["moves_from_scratch"] for r in results if r.get("moves_from_scratch")]
    if scratch:
        ratio = [
            r["moves_total"] / r["moves_from_scratch"]
            for r in results
            if r.get("moves_from_scratch")
        ]
        out["moves_from_scratch_mean"] = float(np.mean(scratch))
        out["moves_ratio_mean"] = float(np.mean(ratio))
        out["moves_ratio_max"] = float(np.max(ratio))
        out["kept_metamodules"] = results[0].get("kept_metamodules")
    fails = [r["failures"] for r in results if "failures" in r]
    if fails:
        out["failures"] = {
            "finished_rate": float(np.mean([f["finished"] for f in fails])),
            "seeds_retaken": int(sum(f["seeds_retaken"] for f in fails)),
            "dead_in_furniture": int(sum(len(f["in_furniture"]) for f in fails)),
            "why_not": [f["why"] for f in fails if f["why"]],
            "closed_by_dead": int(sum(1 for f in fails if f.get("closed_by_dead"))),
        }
    return out


def _print(args: argparse.Namespace, out: dict[str, Any]) -> int:
    if args.json:
        print(json.dumps(out))
    else:
        for key, value in out.items():
            print(f"{key}: {value}")
    return 0 if out.get("success", out.get("success_rate", 0)) else 1
