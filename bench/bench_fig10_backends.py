"""Evaluation throughput of the Fig. 10 campaign on Ray against the local backend.

    python bench/bench_fig10_backends.py [--repeats 3] [--runs 4] [--particles 8] [--iterations 4]

The same small campaign (PER and SRZ, oscillation, ``--runs`` / 2 seeds each) runs on both
backends in a fresh directory each time, interleaved ``--repeats`` times: local (one run after
the other, 2 physics threads) and a local Ray cluster of 2 CPUs (two runs at a time, one thread
each; started and its workers warmed before the clock, as a campaign of hours amortises them).
Episodes per second = every episode simulated (searches, re-scoring, validation) / wall time;
the ratio Ray / local is printed per repeat and as the median. Results are identical on both
backends (tests/sim/locomotion/test_ray.py), so only the time differs.
"""

from __future__ import annotations

import argparse
import pathlib
import statistics
import sys
import tempfile
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from sim.locomotion.fig10 import campaign, run_campaign  # noqa: E402
from sim.locomotion.optimize import VALIDATION_STARTS  # noqa: E402


def _episodes(records: dict) -> int:
    return sum(
        r["evaluations"] + r["selection"]["evaluations"] + VALIDATION_STARTS
        for r in records.values()
    )


def _warm(ray) -> None:
    @ray.remote(num_cpus=1)
    def load() -> int:
        import sim.locomotion.optimize  # noqa: F401  the import a worker's first run pays

        time.sleep(0.5)  # both workers busy at once: two processes started
        return 0

    ray.get([load.remote() for _ in range(2)])


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--runs", type=int, default=4, help="runs per campaign (even)")
    p.add_argument("--particles", type=int, default=8)
    p.add_argument("--iterations", type=int, default=4)
    p.add_argument("--duration", type=float, default=10.0)
    args = p.parse_args()
    import ray

    specs = campaign(
        args.runs // 2,
        args.particles,
        args.iterations,
        args.duration,
        robots=("PER", "SRZ"),
        settings=("oscillation",),
        baselines=(),
    )
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    _warm(ray)
    ratios = []
    try:
        for rep in range(args.repeats):
            rate = {}
            for backend in ("local", "ray"):
                with tempfile.TemporaryDirectory() as tmp:
                    t0 = time.perf_counter()
                    recs = run_campaign(pathlib.Path(tmp), specs, backend)
                    wall = time.perf_counter() - t0
                rate[backend] = _episodes(recs) / wall
                print(
                    f"repeat {rep} {backend}: {_episodes(recs)} episodes, {wall:.1f} s, "
                    f"{rate[backend]:.1f} episodes/s",
                    flush=True,
                )
            ratios.append(rate["ray"] / rate["local"])
            print(f"repeat {rep}: ray / local = {ratios[-1]:.3f}", flush=True)
    finally:
        ray.shutdown()
    print(
        f"median ray / local throughput: {statistics.median(ratios):.3f} "
        f"(repeats: {', '.join(f'{r:.3f}' for r in ratios)})"
    )


if __name__ == "__main__":
    main()
