"""`kill -9` of the studio during running jobs: no orphan, and a restart on the same port.

For each job kind that runs in a forked child (a lattice and a MuJoCo assembly, a room, a gait),
N times: start
`roombots studio --headless` on a fixed API port, start the job through the API, wait until
its child process runs, SIGKILL the studio, then count the children still alive after 3 s and
whether a new studio binds the same port. Loopback only.

Run: .venv/bin/python bench/bench_orphans.py [--kills 20] [--only KIND ...]
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import httpx

ROOT = Path(__file__).resolve().parents[1]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _children(pid: int) -> list[int]:
    out = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        text = (task / "children").read_text() if (task / "children").is_file() else ""
        out += [int(c) for c in text.split()]
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except FileNotFoundError:
        return False
    return state not in ("Z", "X")


def _studio(port: int, db: Path) -> subprocess.Popen | None:
    cmd = [sys.executable, "-m", "studio.cli", "studio", "--headless", "--api-port", str(port)]
    proc = subprocess.Popen(
        [*cmd, "--db", str(db)],
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            return None  # it could not start (the port is taken)
        try:
            if httpx.get(f"http://127.0.0.1:{port}/api/health", timeout=1).status_code == 200:
                return proc
        except httpx.HTTPError:
            time.sleep(0.1)
    proc.kill()
    return None


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--kills", type=int, default=20)
    ap.add_argument("--only", nargs="*", default=None, help="these kinds only (default: all)")
    args = ap.parse_args()
    sys.path.insert(0, str(ROOT))
    from studio.core import service

    recipe = service.generate_recipe(service.load_template("chair")[1], "SRZ", 30.0).recipe_json
    room = json.loads((ROOT / "web_assets" / "rooms" / "two_stools.json").read_text())
    gait = {"robot": "PER", "mode": "hybrid", "particles": 50, "iterations": 20, "duration": 10}
    kinds = {
        "assembly": ("assembly", {"recipe": recipe, "strategy": "reserve"}),
        "mujoco": ("assembly", {"recipe": recipe, "strategy": "reserve", "world": "mujoco"}),
        "room": ("room", {"room": room}),
        "gait": ("gait", gait),
    }
    if args.only:
        kinds = {k: v for k, v in kinds.items() if k in args.only}
    port = _free_port()
    db = Path(tempfile.mkdtemp(prefix="roombots-orphans-")) / "lib.sqlite3"
    failed = 0
    for kind, (route, body) in kinds.items():
        orphans = restarts = no_child = 0
        for _ in range(args.kills):
            proc = _studio(port, db)
            if proc is None:
                print(f"{kind}: the studio did not start on port {port}")
                failed += 1
                break
            restarts += 1
            r = httpx.post(f"http://127.0.0.1:{port}/api/jobs/{route}", json=body, timeout=30)
            assert r.status_code == 202, r.text
            deadline = time.monotonic() + 30
            while not _children(proc.pid) and time.monotonic() < deadline:
                time.sleep(0.05)
            children = _children(proc.pid)
            no_child += not children
            time.sleep(0.3)
            proc.send_signal(signal.SIGKILL)
            proc.wait(10)
            time.sleep(3)
            left = [c for c in children if _alive(c)]
            orphans += len(left)
            for c in left:
                os.kill(c, signal.SIGKILL)
        last = _studio(port, db)
        restarts += last is not None
        if last is not None:
            last.send_signal(signal.SIGKILL)
            last.wait(10)
        print(
            f"{kind}: {args.kills} kill -9s during a running job, {orphans} orphans alive 3 s "
            f"after, {restarts}/{args.kills + 1} starts on port {port}"
            + (f" ({no_child} kills before the job's child had started)" if no_child else "")
        )
        failed += orphans > 0 or restarts != args.kills + 1
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
