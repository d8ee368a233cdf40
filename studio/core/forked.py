"""What a process forked from the studio does first, so that it never outlives the studio nor
holds what is the studio's (its port, its clients' connections, the far end of its own pipe).

Used by the job children (studio.core.job_kinds) and the recipe solves (studio.core.solve_pool).
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import signal
import stat
import sys

PR_SET_PDEATHSIG = 1
"""prctl(2)'s option: the signal a process gets when its parent (thread) dies."""


def die_with(parent: int) -> None:
    """Have the kernel kill this process when the thread that forked it dies (Linux's parent-
    death signal), and end now if the parent is already gone: a studio killed with SIGKILL
    leaves no child behind, blocked on a pipe nobody reads."""
    if sys.platform == "linux":
        with contextlib.suppress(OSError, AttributeError):
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
    if os.getppid() != parent:
        os._exit(1)


def drop_sockets(keep: int) -> None:
    """Put /dev/null in place of every socket inherited from the studio but ``keep`` (the pipe):
    its listening sockets, its clients' connections and the parent's end of the pipe, so that a
    child outliving the studio never keeps its port taken or its pipe open. /dev/null, not a
    close: the numbers stay taken, so no object here that still names one reaches a file this
    process opens later."""
    null = os.open(os.devnull, os.O_RDWR)
    try:
        for name in os.listdir("/proc/self/fd"):
            fd = int(name)
            if fd in (keep, null):
                continue
            with contextlib.suppress(OSError):
                if stat.S_ISSOCK(os.fstat(fd).st_mode):
                    os.dup2(null, fd)
    except OSError:  # no /proc: nothing to go through
        pass
    finally:
        os.close(null)
