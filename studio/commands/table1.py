"""`roombots table1 [--mode paper|augmented|ours ...] [--out DIR]`: the paper's Table I
regenerated, the paper's strategies as described (paper), on our navigation (augmented), and
our strategy (ours)."""

from __future__ import annotations

import argparse
import json
import sys
import time

from studio.cli import UsageError
from studio.commands.outputs import writable_folder

IN_MEMORY = ("trace", "bump_log")
"""A run's fields for the plots only, not written to table1.json (the bumps of one run can be
a few hundred)."""
MODE_NAMES = ("paper", "augmented", "ours")
"""planner.experiments.table1.MODES (not imported here: the parser stays light)."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("table1", help="regenerate the paper's Table I (and our strategy)")
    p.add_argument("--out", default="out/table1", help="output directory (default out/table1)")
    p.add_argument("--workers", type=int, default=2, help="processes (default 2)")
    p.add_argument(
        "--mode",
        action="append",
        choices=MODE_NAMES,
        help="paper: the paper's strategies as it describes them; augmented: its force fields "
        "on our navigation; ours: our strategy. Repeat for several (default: all three); the "
        "other modes' runs already in DIR/table1.json are kept",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if not 1 <= args.workers <= 64:
        raise UsageError(f"--workers must be 1..64, got {args.workers}")
    # the folder and an earlier table1.json are checked before the heavy imports (matplotlib)
    out = writable_folder(args.out, "--out")
    kept = kept_runs(out / "table1.json", tuple(args.mode or MODE_NAMES))

    from tqdm import tqdm

    from planner.experiments.table1 import MODES, Mode, run_table1, table_jobs
    from planner.experiments.table1_report import table1_markdown
    from studio.commands.table1_plots import write_plots
    from studio.commands.table1_reach import write_reach_plot

    modes: tuple[Mode, ...] = tuple(m for m in MODES if m in (args.mode or MODES))
    walls: dict[str, float] = {}
    runs = []
    bar = tqdm(total=len(table_jobs(modes)), desc="Table I runs", file=sys.stderr)
    base = 0
    for mode in modes:
        t0 = time.perf_counter()

        def progress(done: int, total: int, base: int = base) -> None:
            bar.n = base + done
            bar.refresh()

        part = run_table1(args.workers, progress, (mode,))
        base += len(part)
        walls[mode] = time.perf_counter() - t0
        for r in part:
            r["mode_wall_s"] = round(walls[mode], 1)  # kept with the runs when others re-run
        runs += part
    bar.close()
    t0 = time.perf_counter()
    every = sorted(kept + runs, key=lambda r: MODES.index(r["mode"]))
    (out / "table1.json").write_text(
        json.dumps([{k: v for k, v in r.items() if k not in IN_MEMORY} for r in every], indent=1)
    )
    (out / "table1.md").write_text(table1_markdown(every))
    pngs = write_plots(runs, out)
    reach = write_reach_plot(runs, out)
    pngs += [reach] if reach is not None else []
    print((out / "table1.md").read_text())
    print(f"wrote {out / 'table1.md'}, {out / 'table1.json'}, " + ", ".join(map(str, pngs)))
    print(
        "wall time "
        + ", ".join(f"{m} {w:.1f} s" for m, w in walls.items())
        + f", report and plots {time.perf_counter() - t0:.1f} s"
    )
    return 0


def kept_runs(path, modes: tuple[str, ...]) -> list[dict]:
    """The runs of the other modes in an earlier table1.json in the folder (none if absent or
    from before the modes)."""
    if not path.exists():
        return []
    try:
        old = json.loads(path.read_text())
    except json.JSONDecodeError as e:
        raise UsageError(f"--out: {path} is not a table1.json ({e})") from e
    if not isinstance(old, list):
        raise UsageError(f"--out: {path} is not a table1.json (not a list of runs)")
    return [r for r in old if isinstance(r, dict) and r.get("mode", modes[0]) not in modes]
