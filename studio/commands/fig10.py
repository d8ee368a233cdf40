"""`roombots fig10`: the paper's Fig. 10 campaign (resumable, local or on Ray) -> DIR/fig10.*."""

from __future__ import annotations

import argparse
import json

from tqdm import tqdm

from sim.locomotion.evaluate import EpisodeSpec
from sim.locomotion.fig10 import (
    BASELINES,
    PAPER_BUDGET,
    ROBOTS,
    campaign,
    load_record,
    run_campaign,
    summarise,
    write_outputs,
)
from sim.locomotion.gait import SETTINGS
from studio.commands.outputs import writable_folder


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("fig10", help="regenerate the paper's Fig. 10 (gait optimisation campaign)")
    p.add_argument(
        "--budget",
        default=None,
        choices=("paper",),
        help="paper: 50 particles x 100 iterations, 10 runs per cell, every setting and baseline "
        "(options given explicitly still win)",
    )
    p.add_argument("--runs", type=int, default=None, help="runs per robot and setting (10)")
    p.add_argument("--particles", type=int, default=None, help="(50)")
    p.add_argument("--iterations", type=int, default=None, help="(100)")
    p.add_argument("--duration", type=float, default=EpisodeSpec.duration, help="episode (s)")
    p.add_argument("--robots", nargs="+", default=list(ROBOTS), help="robots (default all five)")
    p.add_argument("--settings", nargs="+", default=list(SETTINGS), choices=tuple(SETTINGS))
    p.add_argument(
        "--optimizer",
        default="pso",
        choices=("pso", "pso-paper"),
        help="optimiser of the settings' columns: ours (pso) or the paper's two-layer PSO",
    )
    p.add_argument(
        "--baselines",
        nargs="*",
        default=list(BASELINES),
        choices=BASELINES,
        help="optimisers run beside in the hybrid setting (none: --baselines)",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the first run")
    p.add_argument("--backend", default="local", choices=("local", "ray"))
    p.add_argument(
        "--address",
        default=None,
        help="Ray cluster address, e.g. auto or HOST:6379 (default: start a local one)",
    )
    p.add_argument("--threads", type=int, default=2, help="physics threads (local backend)")
    p.add_argument(
        "--report",
        action="store_true",
        help="run nothing: write fig10.* from the runs already in --out (a campaign still going)",
    )
    p.add_argument("--out", default="fig10", help="output directory (runs are kept there)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from studio.cli import UsageError

    budget = (
        PAPER_BUDGET if args.budget == "paper" else {"runs": 10, "particles": 50, "iterations": 100}
    )
    runs = budget["runs"] if args.runs is None else args.runs
    particles = budget["particles"] if args.particles is None else args.particles
    iterations = budget["iterations"] if args.iterations is None else args.iterations
    if runs < 1 or particles < 2 or iterations < 1:
        raise UsageError("--runs and --iterations must be >= 1 and --particles >= 2")
    out = writable_folder(args.out, "--out")
    specs = campaign(
        runs,
        particles,
        iterations,
        args.duration,
        args.robots,
        args.settings,
        args.baselines,
        args.seed,
        args.optimizer,
    )
    if args.report:
        records = {}
        for spec in specs:
            path = out / "runs" / f"{spec.key}.json"
            if path.is_file():
                try:
                    records[spec.key] = load_record(path, spec)
                except (ValueError, json.JSONDecodeError) as exc:
                    raise UsageError(str(exc)) from None
        if not records:
            raise UsageError(f"--report: no finished run of this campaign in {out / 'runs'}")
    else:
        kept = sum((out / "runs" / f"{s.key}.json").is_file() for s in specs)
        # the estimate counts only the runs done in this sitting, not those resumed from disk
        bar = tqdm(total=len(specs), initial=kept, desc="fig10 runs", unit="run", smoothing=0.1)

        def on_done(spec, record, cached):
            v = record["validated"]
            if not cached:
                bar.update(1)
            tag = "kept" if cached else f"{record['optimisation_s']:.0f}s"
            bar.write(f"{spec.key}: {v['mean_cm_s']:.2f} +- {v['spread_cm_s']:.2f} cm/s ({tag})")

        try:
            records = run_campaign(out, specs, args.backend, args.address, args.threads, on_done)
        except ValueError as exc:
            raise UsageError(str(exc)) from None
        finally:
            bar.close()
    summary = summarise(specs, records)
    write_outputs(out, summary)
    print((out / "fig10.md").read_text())
    print(f"wrote {out / 'fig10.json'}, {out / 'fig10.md'}, {out / 'fig10.png'}")
    return 0
