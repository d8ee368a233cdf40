"""What the browser tests share: a studio on a random loopback port over a fresh library, a
chromium page connected to it, and waiting on the studio's state."""

from __future__ import annotations

import random
import shutil
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest

from studio.web.browser_flags import CHROMIUM

CANVAS = 'canvas[data-engine^="three.js"]'
"""viser's three.js canvas: on the page once the client has loaded."""


def skip_without_chromium() -> None:
    """Skip the calling test module (before its studio starts) when Debian's chromium is not
    installed."""
    if shutil.which(CHROMIUM) is None:
        pytest.skip(
            f"{CHROMIUM} is missing: run scripts/install-system-deps.sh", allow_module_level=True
        )


@contextmanager
def studio_ui(
    library_dir: Path | None,
    max_running: int = 2,
    before: Callable[[Any], None] | None = None,
    **kwargs: Any,
) -> Iterator[Any]:
    """A StudioUI with the default job kinds over a library in ``library_dir`` (none: the
    studio's own defaults); ``before`` gets the library before the studio opens it."""
    from studio.core.job_kinds import register_default_kinds
    from studio.core.jobs import JobManager
    from studio.core.library import Library
    from studio.ui.app import StudioUI

    port = random.randint(20000, 40000)
    if library_dir is None:
        app = StudioUI(port=port, environment=False, **kwargs)
        yield app
        app.close()
        return
    lib = Library(library_dir / "designs.sqlite3")
    if before is not None:
        before(lib)
    jobs = register_default_kinds(JobManager(max_running=max_running))
    app = StudioUI(port=port, library=lib, jobs=jobs, environment=False, **kwargs)
    yield app
    app.close()
    jobs.shutdown()


def open_page(
    browser: Any,
    port: int,
    size: tuple[int, int] = (1280, 800),
    init_script: str | None = None,
    **kwargs: Any,
) -> Any:
    """A new chromium page on the studio at ``port``, its scene drawn and its client connected."""
    page = browser.new_page(viewport={"width": size[0], "height": size[1]}, **kwargs)
    if init_script is not None:
        page.add_init_script(init_script)
    page.goto(f"http://127.0.0.1:{port}/")
    page.wait_for_selector(CANVAS, timeout=60_000)
    page.get_by_text("Connected").wait_for(timeout=60_000)
    return page


def wait_until(predicate: Callable[[], object], timeout: float = 20.0) -> bool:
    """Whether ``predicate`` came true within ``timeout`` seconds (polled every 0.05 s)."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return False
