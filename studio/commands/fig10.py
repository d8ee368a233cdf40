"""`roombots fig10`: the paper's Fig. 10 campaign (resumable, local or on Ray) -> DIR/fig10.*."""

from __future__ import annotations

import argparse

from tqdm import tqdm

from sim.locomotion.evaluate import EpisodeSpec
from sim.locomotion.fig10 import BASELINES, ROBOTS, campaign, run_campaign, summarise, write_outputs
from sim.locomotion.gait import SETTINGS
from studio.commands.outputs import writable_folder


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("fig10", help="regenerate the paper's Fig. 10 (gait optimisation campaign)")
    p.add_argument("--runs", type=int, default=10, help="runs per robot and setting")
    p.add_argument("--particles", type=int, default=50)
    p.add_argument("--iterations", type=int, default=100)
    p.add_argument("--duration", type=float, default=EpisodeSpec.duration, help="episode (s)")
    p.add_argument("--robots", nargs="+", default=list(ROBOTS), help="robots (default all five)")
    p.add_argument("--settings", nargs="+", default=list(SETTINGS), choices=tuple(SETTINGS))
    p.add_argument(
        "--baselines",
        nargs="*",
        default=list(BASELINES),
        choices=BASELINES,
        help="baselines run in the hybrid setting (none: --baselines)",
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the first run")
    p.add_argument("--backend", default="local", choices=("local", "ray"))
    p.add_argument("--address", default=None, help="Ray cluster address (default: start local)")
    p.add_argument("--threads", type=int, default=2, help="physics threads (local backend)")
    p.add_argument("--out", default="fig10", help="output directory (runs are kept there)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from studio.cli import UsageError

    if args.runs < 1 or args.particles < 2 or args.iterations < 1:
        raise UsageError("--runs and --iterations must be >= 1 and --particles >= 2")
    out = writable_folder(args.out, "--out")
    specs = campaign(
        args.runs,
        args.particles,
        args.iterations,
        args.duration,
        args.robots,
        args.settings,
        args.baselines,
        args.seed,
    )
    bar = tqdm(total=len(specs), desc="fig10 runs", unit="run")

    def on_done(spec, record, cached):
        bar.update(1)
        v = record["validated"]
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
