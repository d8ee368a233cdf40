"""How the studio's browser tests and bench launch Debian's headless chromium: one list, here.

Imported by ``tests/studio/web/test_browser_studio.py`` and ``bench/bench_studio.py`` (never by the studio
itself, which serves whatever browser a user opens). What was tried beside these flags and not
kept, with its numbers: docs/studio.md, "Where a software-rendered frame goes".
"""

from __future__ import annotations

CHROMIUM = "/usr/bin/chromium"
"""Debian's chromium (``make test`` installs it; never ``playwright install``)."""

REQUIRED = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-dev-shm-usage",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]
"""The studio issue's launch arguments (software WebGL through SwiftShader)."""

BACKGROUND = [
    "--disable-background-timer-throttling",
    "--disable-renderer-backgrounding",
    "--disable-backgrounding-occluded-windows",
]
"""Several pages of one browser (the bench's 5 clients) all keep drawing: none of them is
throttled as a background or occluded window."""

SOFTWARE_WEBGL = ["--webgl-antialiasing-mode=none"]
"""Software MSAA costs about a third of a frame (docs/studio.md); a browser with a GPU keeps its
antialiasing."""

ARGS = [*REQUIRED, *BACKGROUND, *SOFTWARE_WEBGL]
"""The launch arguments of the browser tests and of the bench's "ours"."""

OLD_ARGS = [*REQUIRED, *BACKGROUND]
"""The bench's old path: chromium's default WebGL antialiasing."""
