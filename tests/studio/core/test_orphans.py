"""A studio killed with SIGKILL while a forked job child runs leaves no orphan: the child dies
with it and never held the studio's sockets, so the studio restarts on the same port."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]

SERVER = """
import os, sys, time
from pathlib import Path
from studio.core import job_kinds
from studio.core.jobs import JobManager
from studio.core.library import Library
from studio.web.server import start_api

def forever(params, ctx):
    Path(params["pid_file"]).write_text(str(os.getpid()))
    while True:  # streams until its pipe is full, then blocks writing, as an assembly would
        ctx.stream({"record": "x" * 1000})

def job(params, ctx):
    return job_kinds._in_child(params, ctx, forever)

jobs = JobManager(max_running=1)
jobs.register("forever", job)
api = start_api(Library(sys.argv[1]), jobs, "127.0.0.1", int(sys.argv[2]))
jobs.submit("forever", {"pid_file": sys.argv[3]})
print(api.port, flush=True)
time.sleep(600)
"""


def _gone(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError):
        return True
    return state in ("Z", "X")  # a zombie waits for PID 1 to reap it: it holds nothing


def _port_free(port: int) -> bool:
    with socket.socket() as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # as uvicorn binds
        try:
            s.bind(("127.0.0.1", port))
        except OSError:
            return False
        return True


def _start(tmp_path: Path, port: int) -> tuple[subprocess.Popen, int, int]:
    pid_file = tmp_path / f"child-{port}.pid"
    pid_file.unlink(missing_ok=True)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    server = subprocess.Popen(
        [sys.executable, "-c", SERVER, str(tmp_path / "l.sqlite3"), str(port), str(pid_file)],
        stdout=subprocess.PIPE,
        env=env,
        cwd=ROOT,
        text=True,
    )
    assert server.stdout is not None
    bound = int(server.stdout.readline())
    deadline = time.monotonic() + 30
    while not pid_file.is_file() or not pid_file.read_text():
        assert time.monotonic() < deadline, "the job child did not start"
        time.sleep(0.05)
    time.sleep(0.5)  # its pipe fills up: it blocks writing
    return server, bound, int(pid_file.read_text())


@pytest.mark.slow
@pytest.mark.skipif(sys.platform != "linux", reason="the parent-death signal is Linux's")
def test_kill_9_leaves_no_orphan_and_the_port_comes_back(tmp_path):
    server, port, child = _start(tmp_path, 0)
    for _ in range(3):
        assert not _gone(child)
        os.kill(server.pid, signal.SIGKILL)
        server.wait(10)
        deadline = time.monotonic() + 3
        while not (_gone(child) and _port_free(port)):
            if time.monotonic() > deadline:
                if not _gone(child):
                    os.kill(child, signal.SIGKILL)
                pytest.fail(
                    f"after kill -9: child gone {_gone(child)}, port free {_port_free(port)}"
                )
            time.sleep(0.05)
        server, again, child = _start(tmp_path, port)  # the same port, at once
        assert again == port
    os.kill(server.pid, signal.SIGKILL)
    server.wait(10)


WARMER = """
import sys, time
from studio.core.warmup import start_warmup
proc = start_warmup()
print(proc.pid, flush=True)
time.sleep(600)
"""


def test_the_warm_up_dies_with_a_killed_studio(tmp_path):
    env = {**os.environ, "ROOMBOTS_CACHE": str(tmp_path), "PYTHONPATH": str(ROOT)}
    studio = subprocess.Popen(
        [sys.executable, "-c", WARMER], stdout=subprocess.PIPE, text=True, env=env, cwd=ROOT
    )
    warm = None
    try:
        assert studio.stdout is not None
        warm = int(studio.stdout.readline())
        assert not _gone(warm)
        os.kill(studio.pid, signal.SIGKILL)  # the studio alone, not its group
        studio.wait(10)
        deadline = time.monotonic() + 10
        while not _gone(warm) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert _gone(warm), "the warm-up outlived the studio"
    finally:
        studio.kill()
        if warm is not None and not _gone(warm):
            os.kill(warm, signal.SIGKILL)
