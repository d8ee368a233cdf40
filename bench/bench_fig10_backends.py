"""Evaluation throughput of the Fig. 10 campaign on Ray against the local backend.

    python bench/bench_fig10_backends.py [--repeats 3] [--runs 4] [--particles 8] [--iterations 4]

The same small campaign (PER and SRZ, oscillation, ``--runs`` / 2 seeds each) runs on both
backends in a fresh directory each time, interleaved ``--repeats`` times: local (one run after
the other, 2 physics threads) and a local Ray cluster of 2 CPUs (two runs at a time, one thread
each; started and its workers warmed before the clock, as a campaign of hours amortises them).
Episodes per second = every episode simulated (searches, re-scoring, validation) / wall time,
and per CPU second = the same / the CPU time of this process and all its descendants (Ray's
GCS, raylet and workers included; read from /proc), which other jobs' load does not inflate
the way it does wall time; the ratios Ray / local are printed per repeat and as medians.
Results are identical on both backends (tests/sim/locomotion/test_ray.py), so only the time
differs.
"""

from __future__ import annotations

import argparse
import os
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


def _tree_cpu() -> float:
    """CPU seconds (user + system) of this process and every live descendant (Linux /proc)."""
    tick = os.sysconf("SC_CLK_TCK")
    parent: dict[int, int] = {}
    cpu: dict[int, float] = {}
    for stat in pathlib.Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:  # gone meanwhile
            continue
        fields = text[text.rindex(")") + 2 :].split()
        pid = int(stat.parent.name)
        parent[pid] = int(fields[1])
        cpu[pid] = (int(fields[11]) + int(fields[12])) / tick
    me = os.getpid()
    total = 0.0
    for pid in cpu:
        p = pid
        while p not in (0, 1, me) and p in parent:
            p = parent[p]
        if p == me:
            total += cpu[pid]
    return total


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
    ratios: list[float] = []
    cpu_ratios: list[float] = []
    try:
        for rep in range(args.repeats):
            rate, cpu_rate = {}, {}
            for backend in ("local", "ray"):
                with tempfile.TemporaryDirectory() as tmp:
                    c0, t0 = _tree_cpu(), time.perf_counter()
                    recs = run_campaign(pathlib.Path(tmp), specs, backend)
                    wall, cpu = time.perf_counter() - t0, _tree_cpu() - c0
                n = _episodes(recs)
                rate[backend], cpu_rate[backend] = n / wall, n / cpu
                print(
                    f"repeat {rep} {backend}: {n} episodes, {wall:.1f} s wall, {cpu:.1f} s CPU, "
                    f"{rate[backend]:.2f} episodes/s, {cpu_rate[backend]:.2f} per CPU s",
                    flush=True,
                )
            ratios.append(rate["ray"] / rate["local"])
            cpu_ratios.append(cpu_rate["ray"] / cpu_rate["local"])
            print(
                f"repeat {rep}: ray / local = {ratios[-1]:.3f} wall, {cpu_ratios[-1]:.3f} CPU",
                flush=True,
            )
    finally:
        ray.shutdown()
    for name, rs in (("wall-time", ratios), ("CPU-time", cpu_ratios)):
        print(
            f"median ray / local {name} throughput: {statistics.median(rs):.3f} "
            f"(repeats: {', '.join(f'{r:.3f}' for r in rs)})"
        )


if __name__ == "__main__":
    main()
