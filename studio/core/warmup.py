"""The caches a first assembly needs, filled in the background when the studio starts
(planner.worlds.prepare in a low-priority child process: the studio's own process keeps its
interpreter for the UI). A user who presses Assemble before it is done computes what is still
missing as before; the caches' writes are atomic, so the two never see half a file."""

from __future__ import annotations

import os
import subprocess
import sys

from studio.core.forked import die_with

NICE = 10
"""The warm-up's priority below the studio's (it must not slow the user's own jobs much)."""


def start_warmup(type_name: str = "SRZ") -> subprocess.Popen | None:
    """Start `python -m planner.worlds.prepare TYPE` at low priority, its output discarded,
    killed by the kernel if the studio dies (a `kill -9` of the studio leaves no warm-up
    running on); None where it cannot start (the studio works without it)."""
    parent = os.getpid()

    def lower() -> None:
        die_with(parent)
        os.nice(NICE)

    try:
        return subprocess.Popen(
            [sys.executable, "-m", "planner.worlds.prepare", type_name],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            preexec_fn=lower,
        )
    except OSError:
        return None
