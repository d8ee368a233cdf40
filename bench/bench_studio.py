"""Studio figures: edit -> recipe latency on a chair, assembly stream fps in headless chromium,
responsiveness with 5 browser clients.

Run: .venv/bin/python bench/bench_studio.py [--edits 20] [--seconds 5]
Prints one line per figure (and the machine load, since the 2 cores are shared).
"""

from __future__ import annotations

import argparse
import os
import random
import statistics
import sys
import threading
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from studio import service  # noqa: E402
from studio.job_kinds import register_default_kinds  # noqa: E402
from studio.jobs import JobManager  # noqa: E402
from studio.ui.app import StudioUI  # noqa: E402
from studio.ui.design_panel import centred  # noqa: E402

CHROMIUM = "/usr/bin/chromium"
ARGS = ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
        "--disable-background-networking", "--disable-component-update", "--disable-sync",
        "--no-first-run", "--disable-background-timer-throttling",
        "--disable-renderer-backgrounding", "--disable-backgrounding-occluded-windows"]
CANVAS = 'canvas[data-engine^="three.js"]'

# counts animation frames in which WebGL drew something (viser renders on demand, so these are
# the frames the user sees change); viser's websocket lives in a worker, so updates received
# are not counted in the page
COUNTERS = """
window.__draws = 0; window.__frames = 0;
const proto = WebGL2RenderingContext.prototype;
for (const name of ["drawElements", "drawArrays", "drawElementsInstanced", "drawArraysInstanced"]) {
  const orig = proto[name];
  proto[name] = function(...a) { window.__draws++; return orig.apply(this, a); };
}
(function tick() {
  if (window.__draws > 0) { window.__frames++; window.__draws = 0; }
  requestAnimationFrame(tick);
})();
"""


def load() -> str:
    return " ".join(f"{v:.1f}" for v in os.getloadavg())


def edit_latency(ui: StudioUI, edits: int) -> list[float]:
    """Seconds from an edit to its recipe being in the UI state (server side)."""
    got = threading.Event()
    ui.listeners.append(lambda: got.set() if ui.recipe_is_current() else None)
    lat = []
    b = ui.bounds
    for n in range(edits):
        got.clear()
        t0 = time.perf_counter()
        with ui.lock:
            if n % 2 == 0:  # a 4-cell line on the floor in front of the chair: 11 seeds
                ui.editor.box((b.nx // 2 - 2, 2, 0), (b.nx // 2 + 1, 2, 0))
            else:
                ui.editor.undo()
        ui.edited()
        if not got.wait(30):
            raise RuntimeError("no recipe within 30 s")
        lat.append(time.perf_counter() - t0)
        assert ui.outcome is not None and ui.outcome.ok, ui.outcome and ui.outcome.error
    return lat


def browser_latency(ui: StudioUI, pages, edits: int) -> list[float]:
    """Seconds from an edit until every page shows the new recipe summary."""
    lat = []
    b = ui.bounds
    for n in range(edits):
        t0 = time.perf_counter()
        with ui.lock:
            if n % 2 == 0:
                ui.editor.box((b.nx // 2 - 2, 2, 0), (b.nx // 2 + 1, 2, 0))
            else:
                ui.editor.undo()
        ui.edited()
        want = "Recipe: 11" if n % 2 == 0 else "Recipe: 10"
        for p in pages:
            p.get_by_text(want).first.wait_for(timeout=30_000)
        lat.append(time.perf_counter() - t0)
    return lat


def stream_fps(ui: StudioUI, page, seconds: float) -> tuple[float, float]:
    """(server frames/s sent, browser frames/s rendered) while replaying an assembly."""
    ap = ui.assembly_panel
    page.evaluate("() => { window.__frames = 0; }")
    f0 = ap.frames_shown
    ap.time.value = 0.0
    ap._replay("Play")
    time.sleep(seconds)
    ap._replay("Pause")
    server = (ap.frames_shown - f0) / seconds
    frames = page.evaluate("() => window.__frames")
    return server, frames / seconds


def eight_metamodule_recipe_cells() -> list[tuple[int, int, int]]:
    """Two 16-cell cubes side by side: 8 metamodules."""
    cube = service.load_template("cube16")[1]
    w = max(c[0] for c in cube) + 1
    return cube + [(c[0] + w, c[1], c[2]) for c in cube]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--edits", type=int, default=20)
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--clients", type=int, default=5)
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    jobs = register_default_kinds(JobManager(1))
    ui = StudioUI(port=random.randint(20000, 40000), jobs=jobs, environment=False)
    try:
        print(f"load average at start: {load()}")
        ui.load_cells("chair", centred(service.load_template("chair")[1], ui.bounds))
        ui.worker.wait_idle(60)
        lat = edit_latency(ui, args.edits)
        print(f"edit -> recipe (chair, 40/44 cells, SRZ), server side: median "
              f"{statistics.median(lat):.3f} s, max {max(lat):.3f} s over {len(lat)} edits "
              f"(target < 0.5 s)")
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
            ctx = browser.new_context(viewport={"width": 960, "height": 640})
            ctx.add_init_script(COUNTERS)
            page = ctx.new_page()
            page.goto(f"http://127.0.0.1:{ui.port}/")
            page.wait_for_selector(CANVAS, timeout=60_000)
            page.get_by_text("Recipe: 10").first.wait_for(timeout=60_000)
            lat = browser_latency(ui, [page], max(4, args.edits // 2))
            print(f"edit -> recipe visible in 1 browser: median {statistics.median(lat):.3f} s, "
                  f"max {max(lat):.3f} s")

            cells = centred(eight_metamodule_recipe_cells(), ui.bounds)
            ui.load_cells("two cubes", cells)
            ui.worker.wait_idle(60)
            assert ui.outcome is not None and ui.outcome.ok, ui.outcome and ui.outcome.error
            n = len(ui.outcome.recipe.seeds)
            ui.assembly_panel.start()
            jobs.wait(ui.assembly_panel.job_id, 300)
            while ui.assembly_panel.timeline is None:
                time.sleep(0.1)
            ui.assembly_panel.speed.value = "10x"
            server, rendered = stream_fps(ui, page, args.seconds)
            print(f"assembly stream, {n} metamodules, 1 headless client 960x640: server "
                  f"sent {server:.1f} frames/s, browser rendered {rendered:.1f} frames/s "
                  f"(target >= 30)")
            ctx.close()  # every client renders every update: measure one at a time
            low_ctx = browser.new_context(viewport={"width": 960, "height": 640})
            low_ctx.add_init_script(COUNTERS)
            low = low_ctx.new_page()  # viser's half-resolution mode for software renderers
            low.goto(f"http://127.0.0.1:{ui.port}/?fixedDpr=0.5")
            low.wait_for_selector(CANVAS, timeout=120_000)
            time.sleep(2)
            server, rendered = stream_fps(ui, low, args.seconds)
            print(f"same, 960x640 at ?fixedDpr=0.5: server sent {server:.1f} frames/s, "
                  f"browser rendered {rendered:.1f} frames/s")
            page = low
            pages = [page]
            for k in range(args.clients - 1):  # one browser context (window) per client
                other = browser.new_context(viewport={"width": 960, "height": 640})
                pg = other.new_page()
                t0 = time.perf_counter()
                pg.goto(f"http://127.0.0.1:{ui.port}/?fixedDpr=0.5")
                try:
                    pg.wait_for_selector(CANVAS, state="attached", timeout=90_000)
                except Exception:  # noqa: BLE001 - a figure, not a crash
                    print(f"client {k + 2} did not show the scene within 90 s")
                    continue
                print(f"client {k + 2} loaded in {time.perf_counter() - t0:.1f} s")
                pages.append(pg)
            server, rendered = stream_fps(ui, page, args.seconds)
            print(f"assembly stream with {len(pages)} clients (fixedDpr=0.5): server sent "
                  f"{server:.1f} frames/s, client 1 rendered {rendered:.1f} frames/s")
            ui.assembly_panel._replay("Close")
            ui.load_cells("chair", centred(service.load_template("chair")[1], ui.bounds))
            ui.worker.wait_idle(60)
            for pg in pages:
                pg.get_by_text("Recipe: 10").first.wait_for(timeout=60_000)
            lat = browser_latency(ui, pages, 4)
            print(f"edit -> recipe visible in all {len(pages)} browsers: median "
                  f"{statistics.median(lat):.3f} s, max {max(lat):.3f} s")
            browser.close()
        print(f"load average at end: {load()}")
    finally:
        ui.close()
        jobs.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
