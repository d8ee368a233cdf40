"""Long jobs (assembly, gait optimisation): a bounded pool with a queue, progress and cancel.

A job is a function ``fn(params, ctx) -> result`` (a JSON object) run in one of ``max_running`` worker threads;
further jobs wait in FIFO order. ``ctx.progress(fraction, message)`` reports progress and raises
``Cancelled`` once the job was cancelled, so cancellation takes effect at the next report.
``ctx.stream(item)`` appends an item (a pose record or frame) to the job's stream, which listeners
see at once and the API serves by index while the job runs. An exception in a job marks it failed
with its message; it never reaches the server.
"""

from __future__ import annotations

import secrets
import threading
import time
import traceback
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Literal

JobState = Literal["queued", "running", "done", "failed", "cancelled"]
QUEUED: JobState = "queued"
RUNNING: JobState = "running"
DONE: JobState = "done"
FAILED: JobState = "failed"
CANCELLED: JobState = "cancelled"
FINISHED: tuple[JobState, ...] = (DONE, FAILED, CANCELLED)
MAX_STREAM = 200_000
"""Items kept in a job's stream (later ones still reach the listeners)."""


class Cancelled(Exception):
    """Raised inside a job by ``ctx.progress`` once the job has been cancelled."""


class JobError(ValueError):
    """A bad request about jobs (unknown id, unknown kind, queue full)."""


@dataclass
class Job:
    id: str
    kind: str
    params: dict[str, Any]
    state: JobState = QUEUED
    progress: float = 0.0
    message: str = "queued"
    result: dict[str, Any] | None = None
    error: str | None = None
    created: float = field(default_factory=time.time)
    started: float | None = None
    finished: float | None = None
    cancel_event: threading.Event = field(default_factory=threading.Event, repr=False)
    listeners: list[Callable[[Job, Any], None]] = field(default_factory=list, repr=False)
    stream: list[Any] = field(default_factory=list, repr=False)
    """Items the job streamed so far (``JobContext.stream``), oldest first."""

    def status(self) -> dict[str, Any]:
        return {
            "id": self.id,
            "kind": self.kind,
            "state": self.state,
            "progress": round(self.progress, 4),
            "message": self.message,
            "error": self.error,
            "created": self.created,
            "started": self.started,
            "finished": self.finished,
            "streamed": len(self.stream),
        }


class JobContext:
    """What a running job sees: its parameters, progress reports, the cancel flag."""

    def __init__(self, job: Job) -> None:
        self.job = job

    @property
    def cancelled(self) -> bool:
        return self.job.cancel_event.is_set()

    def progress(self, fraction: float, message: str = "", data: Any = None) -> None:
        """Report progress in [0, 1]; ``data`` (e.g. poses) goes to the job's listeners."""
        if self.cancelled:
            raise Cancelled()
        self.job.progress = min(max(float(fraction), 0.0), 1.0)
        if message:
            self.job.message = message
        self._tell(data)

    def stream(self, item: Any) -> None:
        """Append ``item`` to the job's stream and hand it to the listeners (as ``data``)."""
        if self.cancelled:
            raise Cancelled()
        if len(self.job.stream) < MAX_STREAM:
            self.job.stream.append(item)
        self._tell(item)

    def _tell(self, data: Any) -> None:
        for fn in list(self.job.listeners):
            try:
                fn(self.job, data)
            except Exception:  # noqa: BLE001 - a viewer's failure must not stop the job
                traceback.print_exc()


JobFn = Callable[[dict[str, Any], JobContext], dict[str, Any]]


def new_job_id(kind: str) -> str:
    """``kind-`` and 128 random bits: an id another page cannot guess (and so cannot cancel or
    read the job by), never the order the jobs came in."""
    return f"{kind}-{secrets.token_urlsafe(16)}"


class JobManager:
    """Runs jobs of registered kinds, at most ``max_running`` at once, ``max_queued`` waiting."""

    def __init__(self, max_running: int = 2, max_queued: int = 32, keep: int = 200) -> None:
        self.max_running = max_running
        self.max_queued = max_queued
        self.keep = keep
        self.kinds: dict[str, JobFn] = {}
        self._jobs: dict[str, Job] = {}
        self._queue: deque[Job] = deque()
        self._cv = threading.Condition()
        self._stopped = False
        self._threads = [
            threading.Thread(target=self._loop, name=f"job-worker-{n}", daemon=True)
            for n in range(max_running)
        ]
        for t in self._threads:
            t.start()

    def register(self, kind: str, fn: JobFn) -> None:
        self.kinds[kind] = fn

    def submit(
        self,
        kind: str,
        params: dict[str, Any],
        listener: Callable[[Job, Any], None] | None = None,
        prepare: Callable[[dict[str, Any]], dict[str, Any]] | None = None,
    ) -> Job:
        """Queue a job (JobError when the queue is full). ``prepare(params) -> params`` runs
        once the job has its place, so that a refused job leaves nothing behind (a file it
        would have read)."""
        if kind not in self.kinds:
            raise JobError(f"unknown job kind {kind!r}; valid: {', '.join(sorted(self.kinds))}")
        with self._cv:
            if len(self._queue) >= self.max_queued:
                raise JobError(f"too many queued jobs ({self.max_queued}); try again later")
            if prepare is not None:
                params = prepare(dict(params))
            job = Job(id=new_job_id(kind), kind=kind, params=dict(params))
            if listener is not None:
                job.listeners.append(listener)
            self._jobs[job.id] = job
            self._queue.append(job)
            self._forget_old()
            self._cv.notify_all()
        return job

    def get(self, job_id: str) -> Job:
        with self._cv:
            job = self._jobs.get(job_id)
        if job is None:
            raise JobError(f"no job with id {job_id!r}")
        return job

    def list(self) -> list[Job]:
        with self._cv:
            return list(self._jobs.values())

    def cancel(self, job_id: str) -> Job:
        job = self.get(job_id)
        with self._cv:
            if job.state in FINISHED:
                return job
            job.cancel_event.set()
            if job.state == QUEUED:
                self._queue.remove(job)
                self._finish(job, CANCELLED, "cancelled before it started")
            else:
                job.message = "cancelling ..."
        return job

    def wait(self, job_id: str, timeout: float | None = None) -> Job:
        job = self.get(job_id)
        with self._cv:
            self._cv.wait_for(lambda: job.state in FINISHED, timeout)
        return job

    def shutdown(self) -> None:
        with self._cv:
            self._stopped = True
            for job in list(self._queue):
                self._finish(job, CANCELLED, "server stopped")
            self._queue.clear()
            for job in self._jobs.values():
                job.cancel_event.set()
            self._cv.notify_all()
        for t in self._threads:
            t.join(timeout=5)

    def _forget_old(self) -> None:
        done = [j for j in self._jobs.values() if j.state in FINISHED]
        for j in done[: max(0, len(self._jobs) - self.keep)]:
            del self._jobs[j.id]

    def _finish(self, job: Job, state: JobState, message: str) -> None:
        job.state = state
        job.message = message
        job.finished = time.time()
        self._cv.notify_all()

    def _loop(self) -> None:
        while True:
            with self._cv:
                self._cv.wait_for(lambda: self._queue or self._stopped)
                if self._stopped:
                    return
                job = self._queue.popleft()
                job.state = RUNNING
                job.started = time.time()
                job.message = "running"
            ctx = JobContext(job)
            try:
                result = self.kinds[job.kind](job.params, ctx)
            except Cancelled:
                with self._cv:
                    self._finish(job, CANCELLED, "cancelled")
            except Exception as exc:  # noqa: BLE001 - a failing job reports, never kills
                with self._cv:
                    job.error = f"{type(exc).__name__}: {exc}"
                    self._finish(job, FAILED, job.error)
            else:
                with self._cv:
                    if job.cancel_event.is_set():
                        self._finish(job, CANCELLED, "cancelled")
                    else:
                        job.result = result
                        job.progress = 1.0
                        self._finish(job, DONE, "done")
