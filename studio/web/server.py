"""Run the studio: the viser UI and the FastAPI app (uvicorn) in one process."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import uvicorn

from studio.core.job_kinds import register_default_kinds
from studio.core.jobs import JobManager
from studio.core.library import Library
from studio.web.api import create_app
from studio.web.guards import LOOPBACK_HOSTS
from studio.web.header_timeout import HeaderTimeoutH11


@dataclass
class ApiServer:
    """uvicorn serving the API in a background thread."""

    server: uvicorn.Server
    thread: threading.Thread

    @property
    def port(self) -> int:
        for s in self.server.servers:
            for sock in s.sockets:
                return int(sock.getsockname()[1])
        return int(self.server.config.port)

    def stop(self) -> None:
        self.server.should_exit = True
        self.thread.join(timeout=10)


def allowed_hosts(host: str, extra: Iterable[str] = ()) -> tuple[str, ...]:
    """The Host names the API answers when bound to ``host``: the loopback names, ``host``
    itself unless it is a wildcard (0.0.0.0, ::), and ``extra`` (``roombots studio
    --allow-host``)."""
    names = [*LOOPBACK_HOSTS, *extra]
    if host not in ("0.0.0.0", "::", ""):
        names.append(host)
    return tuple(dict.fromkeys(names))


def start_api(
    library: Library,
    jobs: JobManager,
    host: str = "127.0.0.1",
    port: int = 8000,
    allow_hosts: Iterable[str] = (),
    token: str | None = None,
) -> ApiServer:
    """Start the API on ``host:port`` (0 picks a free port); returns once it accepts requests.
    It answers requests naming allowed_hosts(host, allow_hosts) only, and with a ``token``
    only those that carry it."""
    app = create_app(library, jobs, allowed_hosts=allowed_hosts(host, allow_hosts), token=token)
    config = uvicorn.Config(
        app, host=host, port=port, log_level="warning", lifespan="off", http=HeaderTimeoutH11
    )
    server = uvicorn.Server(config)
    thread = threading.Thread(target=server.run, name="api-server", daemon=True)
    thread.start()
    deadline = time.monotonic() + 20
    while not server.started:
        if not thread.is_alive():
            raise OSError(f"the API server could not start on {host}:{port}")
        if time.monotonic() > deadline:
            raise TimeoutError("the API server did not start within 20 s")
        time.sleep(0.02)
    return ApiServer(server, thread)


@dataclass
class Studio:
    library: Library
    jobs: JobManager
    api: ApiServer
    ui: object | None

    def stop(self) -> None:
        if self.ui is not None:
            self.ui.close()  # type: ignore[attr-defined]
        self.api.stop()
        self.jobs.shutdown()


def start_studio(
    host: str = "127.0.0.1",
    port: int = 8080,
    api_port: int = 8000,
    db: str | Path | None = None,
    headless: bool = False,
    environment: bool = True,
    max_jobs: int = 2,
    allow_hosts: Iterable[str] = (),
    token: str | None = None,
    first_look: str | None = None,
) -> Studio:
    library = Library(db)
    jobs = register_default_kinds(JobManager(max_running=max_jobs))
    allow_hosts = tuple(allow_hosts)
    api = start_api(library, jobs, host, api_port, allow_hosts, token)
    ui = None
    if not headless:
        from studio.ui.app import StudioUI

        ui = StudioUI(
            host=host,
            port=port,
            library=library,
            jobs=jobs,
            environment=environment,
            first_look=first_look,
            allowed_hosts=allowed_hosts(host, allow_hosts),
            token=token,
        )
    return Studio(library, jobs, api, ui)
