"""`roombots shapes --type T [--json]`: the repertoire of a metamodule type."""

from __future__ import annotations

import argparse
import json

from planner.geometry.metamodule import TYPE_NAMES
from planner.geometry.repertoire import repertoire


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("shapes", help="lattice configurations per shape of a metamodule type")
    p.add_argument("--type", required=True, choices=TYPE_NAMES, help="metamodule type")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    rep = repertoire(args.type)
    if args.json:
        print(json.dumps(rep.as_json()))
        return 0
    print(f"type {rep.type_name}: {rep.configurations} lattice configurations")
    for shape, count in rep.shapes.items():
        reach = "reachable" if count else "not reachable"
        print(
            f"  {shape:5s} {count:5d} configurations, "
            f"{rep.placements_per_shape[shape]:3d} placements ({reach})"
        )
    print(f"  {rep.placements} distinct foot-relative placements (foot-to-head cell paths)")
    return 0
