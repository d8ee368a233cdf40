"""`roombots table1 [--out DIR]`: the paper's Table I regenerated (plus our strategy)."""

from __future__ import annotations

import argparse
import json
import sys
import time

from studio.cli import UsageError
from studio.commands.outputs import writable_folder


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("table1", help="regenerate the paper's Table I (and our strategy)")
    p.add_argument("--out", default="out/table1", help="output directory (default out/table1)")
    p.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from planner.experiments.table1 import run_table1, table1_markdown
    from studio.commands.table1_plots import write_plots

    if not 1 <= args.workers <= 64:
        raise UsageError(f"--workers must be 1..64, got {args.workers}")
    out = writable_folder(args.out, "--out")
    t0 = time.perf_counter()
    bar = tqdm(total=48, desc="Table I runs", file=sys.stderr)

    def progress(done: int, total: int) -> None:
        bar.total = total
        bar.n = done
        bar.refresh()

    runs = run_table1(args.workers, progress)
    bar.close()
    wall = time.perf_counter() - t0
    (out / "table1.json").write_text(
        json.dumps([{k: v for k, v in r.items() if k != "trace"} for r in runs], indent=1)
    )
    (out / "table1.md").write_text(table1_markdown(runs) + f"\nWall time: {wall:.1f} s\n")
    pngs = write_plots(runs, out)
    print((out / "table1.md").read_text())
    print(f"wrote {out / 'table1.md'}, {out / 'table1.json'}, " + ", ".join(map(str, pngs)))
    print(f"wall time {wall:.1f} s")
    return 0
