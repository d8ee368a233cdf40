"""The result print of `roombots assemble`, shared by the lattice and the MuJoCo world."""

from __future__ import annotations

import argparse
import json

from studio.commands.outputs import write_text


def print_result(args: argparse.Namespace, result) -> int:
    """Writes ``--trace`` if asked, prints the result (``--json`` or one ``key: value`` a line)."""
    if args.trace:
        write_text(args.trace, json.dumps(result.as_json(with_trace=True)), "--trace")
    out = result.as_json()
    if args.json:
        print(json.dumps(out))
    else:
        for key, value in out.items():
            print(f"{key}: {value}")
    return 0
