"""A burst of recipe solves against a running studio: does the API stay responsive, do solves
keep their time limit, does the memory come back?

Starts `roombots studio --headless` (this checkout, or --root DIR: another one, for a before and
after), sends N concurrent `POST /api/recipes/generate` of a 400-cell shape (a 10 x 10 x 4 box)
with an 8 s limit, and meanwhile asks `/api/health` every 0.1 s. Prints the answers by status,
the solves' wall times, /api/health's latency (median, 99th percentile, worst), and the server's
resident memory before, at its peak and 30 s after the burst. Loopback only.

Run: .venv/bin/python bench/bench_burst.py [--requests 40] [--root DIR]
"""

from __future__ import annotations

import argparse
import collections
import os
import socket
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parents[1]
POLLER = """
import os, sys, time, httpx
url, stop = sys.argv[1], sys.argv[2]
with httpx.Client() as c:
    while not os.path.exists(stop):
        t0 = time.perf_counter()
        try:
            c.get(url, timeout=120)
        except httpx.HTTPError:
            pass
        print(time.perf_counter() - t0, flush=True)
        time.sleep(0.1)
"""


def _rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--requests", type=int, default=40)
    ap.add_argument("--limit", type=float, default=8.0, help="each solve's time_limit_s")
    ap.add_argument("--root", type=Path, default=ROOT, help="the checkout whose studio to run")
    ap.add_argument("--after", type=float, default=30.0, help="memory read this long after")
    args = ap.parse_args()
    port = _free_port()
    db = Path(tempfile.mkdtemp(prefix="roombots-burst-")) / "lib.sqlite3"
    cmd = [sys.executable, "-m", "studio.cli", "studio", "--headless", "--api-port", str(port)]
    server = subprocess.Popen(
        [*cmd, "--db", str(db)],
        cwd=args.root,
        env={**os.environ, "PYTHONPATH": str(args.root)},
        stdout=subprocess.DEVNULL,
    )
    base = f"http://127.0.0.1:{port}"
    try:
        while True:
            try:
                if httpx.get(f"{base}/api/health", timeout=1).status_code == 200:
                    break
            except httpx.HTTPError:
                time.sleep(0.2)
        cells = [[i, j, k] for i in range(10) for j in range(10) for k in range(4)]
        body = {"cells": cells, "type": "SRZ", "time_limit_s": args.limit}
        httpx.post(f"{base}/api/recipes/generate", json={**body, "cells": cells[:4]}, timeout=60)
        rss = {"start": _rss_mb(server.pid), "peak": 0.0}
        statuses: collections.Counter = collections.Counter()
        walls: list[float] = []
        solved: list[float] = []
        done = threading.Event()

        def solve() -> None:
            t0 = time.perf_counter()
            try:
                r = httpx.post(f"{base}/api/recipes/generate", json=body, timeout=600)
                statuses[r.status_code] += 1
                if r.status_code in (200, 422) and "wall_s" in r.json():
                    solved.append(float(r.json()["wall_s"]))
            except httpx.HTTPError as exc:
                statuses[type(exc).__name__] += 1
            walls.append(time.perf_counter() - t0)

        # /api/health is timed from a process of its own: this one's 40 sending threads would
        # delay its answers as much as the server could
        stop = db.parent / "stop"
        poller = subprocess.Popen(
            [sys.executable, "-c", POLLER, f"{base}/api/health", str(stop)],
            stdout=subprocess.PIPE,
            text=True,
        )

        def watch_memory() -> None:
            while not done.is_set():
                rss["peak"] = max(rss["peak"], _rss_mb(server.pid))
                time.sleep(0.1)

        watcher = threading.Thread(target=watch_memory, daemon=True)
        watcher.start()
        t0 = time.perf_counter()
        threads = [threading.Thread(target=solve) for _ in range(args.requests)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        burst = time.perf_counter() - t0
        done.set()
        stop.touch()
        out, _ = poller.communicate(timeout=180)
        health = [float(v) for v in out.split()]
        watcher.join()
        time.sleep(args.after)
        rss["after"] = _rss_mb(server.pid)
    finally:
        server.kill()
        server.wait(10)
    health.sort()
    p99 = health[min(len(health) - 1, int(0.99 * len(health)))]
    print(
        f"studio of {args.root}: {args.requests} concurrent solves of 400 cells, limit {args.limit:g} s"
    )
    print(f"  answers: {dict(statuses)}; burst over in {burst:.1f} s")
    print(
        f"  request wall: median {statistics.median(walls):.1f} s, worst {max(walls):.1f} s; "
        f"solver time of the {len(solved)} solved: worst {max(solved, default=0):.1f} s "
        f"(limit {args.limit:g} s)"
    )
    print(
        f"  /api/health ({len(health)} asks): median {statistics.median(health) * 1000:.0f} ms, "
        f"p99 {p99 * 1000:.0f} ms, worst {health[-1] * 1000:.0f} ms"
    )
    print(
        f"  server RSS: {rss['start']:.0f} MB at start, {rss['peak']:.0f} MB at peak, "
        f"{rss['after']:.0f} MB {args.after:g} s after"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
