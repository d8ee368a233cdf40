"""`roombots clouds --type T [--json]`: build or load the collision-cloud look-up table."""

from __future__ import annotations

import argparse
import json
import time

from planner.geometry.clouds import build_tables, cloud_table, table_path
from planner.geometry.metamodule import TYPE_NAMES


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("clouds", help="build or load the collision-cloud look-up table of a type")
    p.add_argument("--type", required=True, choices=TYPE_NAMES, help="metamodule type")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    path = table_path(args.type)
    cached = (path / "done").exists()
    t0 = time.perf_counter()
    if not cached:
        build_tables((args.type,))
    built = time.perf_counter() - t0
    t1 = time.perf_counter()
    table = cloud_table(args.type)
    loaded = time.perf_counter() - t1
    out = table.stats().as_json() | {
        "cached": cached,
        "build_time_s": None if cached else round(built, 3),
        "load_time_s": round(loaded, 4),
        "cache_path": str(path),
    }
    if args.json:
        print(json.dumps(out))
        return 0
    print(f"type {out['type']}: {out['transitions']} transitions ({out['table_rows']} table rows)")
    print(f"  rejected for self-collision: {out['rejected_self_collision']}")
    print(f"  mean cloud size: {out['mean_cloud_cells']:.1f} cells (max {out['max_cloud_cells']})")
    if not cached:
        print(f"  built in {built:.2f} s")
    print(f"  loaded in {loaded * 1000:.1f} ms from {path}")
    return 0
