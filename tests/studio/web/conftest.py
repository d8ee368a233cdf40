"""The browser tests' shared check: no traceback in the studio's log.

The studio runs in the test's process; whatever it prints as a traceback (viser's callback
threads, the job runner's viewers, uvicorn's logged exceptions, a thread dying) goes through
``traceback.print_exception`` or ``threading.excepthook``. Both are recorded here, and every
browser test fails when one was printed while it ran, with the traceback in the message."""

from __future__ import annotations

import threading
import traceback

import pytest

from studio.web.browser_flags import ARGS, CHROMIUM

_printed: list[str] = []
_original_print_exception = traceback.print_exception


def _recording_print_exception(*args, **kwargs):  # noqa: ANN002, ANN003 - traceback's signature
    # the exception, value and traceback are the first three positional arguments; a file
    # may come fifth (logging's formatException passes it so)
    _printed.append("".join(traceback.format_exception(*args[:3])))
    return _original_print_exception(*args, **kwargs)


@pytest.fixture(scope="module")
def browser():
    """Debian's chromium, headless, for one test module."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        yield b
        b.close()


@pytest.fixture(scope="session", autouse=True)
def _record_tracebacks():
    traceback.print_exception = _recording_print_exception  # type: ignore[assignment]
    try:
        yield
    finally:
        traceback.print_exception = _original_print_exception


@pytest.fixture(autouse=True)
def no_traceback_in_studio_log(request):
    """Fails a browser test during which the studio printed a traceback."""
    if request.node.get_closest_marker("browser") is None:
        yield
        return
    start = len(_printed)
    hook = threading.excepthook

    def died(args: threading.ExceptHookArgs) -> None:
        _printed.append(
            "".join(traceback.format_exception(args.exc_type, args.exc_value, args.exc_traceback))
        )
        hook(args)

    threading.excepthook = died
    try:
        yield
    finally:
        threading.excepthook = hook
    new = _printed[start:]
    assert not new, f"{len(new)} traceback(s) in the studio's log:\n" + "\n".join(new)
