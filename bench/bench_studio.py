"""Studio figures, ours against the old path side by side in one run: edit -> recipe latency on a
chair (server side and until visible in the browser), drawn frames per second of the assembly
stream of 8 metamodules in headless chromium (while the run is computed, and replaying), and 5
browser clients at once.

The old path is the studio before the stream work: the default light's cascaded shadow maps on,
chromium's default WebGL antialiasing, the design floor's grid shader under the metamodules, one
batched mesh per part kind (4 nodes, 8 messages a frame), the control panel floating over the
scene and the design view's camera. Ours: no shadow maps, ``--webgl-antialiasing-mode=none``,
the floor as line segments, one batched mesh for all parts (1 node, one atomic update a frame)
with the low-poly hemisphere, the panel docked beside the canvas (no pixel drawn under it), the
camera framing the assembly's floor, the foot traces as flat ribbons (straight runs merged), the
player sending 80 poses/s. Browser flags: studio/web/browser_flags.py.

Run: .venv/bin/python bench/bench_studio.py [--edits 20] [--seconds 5] [--clients 5]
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

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from studio.core import service  # noqa: E402
from studio.core.job_kinds import register_default_kinds  # noqa: E402
from studio.core.jobs import JobManager  # noqa: E402
from studio.ui.app import StudioUI  # noqa: E402
from studio.ui.view_geometry import centred  # noqa: E402
from studio.web.browser_flags import ARGS, CHROMIUM, OLD_ARGS  # noqa: E402

CANVAS = 'canvas[data-engine^="three.js"]'
VIEWPORT = {"width": 960, "height": 640}

# counts animation frames in which WebGL drew something, and of those the new ones: drawn after
# a scene update from the server came in (viser keeps drawing for 250 ms after each update, so a
# frame may repeat the last pose; the slider's GUI updates do not count); the longest gap is
# between new frames
COUNTERS = """
window.__draws = 0; window.__frames = 0; window.__fresh = 0; window.__last = 0; window.__gap = 0;
window.__msg = false;
const proto = WebGL2RenderingContext.prototype;
for (const name of ["drawElements", "drawArrays", "drawElementsInstanced", "drawArraysInstanced"]) {
  const orig = proto[name];
  proto[name] = function(...a) { window.__draws++; return orig.apply(this, a); };
}
const RealWorker = window.Worker;  // viser's websocket runs in a worker that posts each message
window.Worker = function(...a) {  // a new frame needs a scene update, not only a GUI one
  const w = new RealWorker(...a);
  w.addEventListener("message", (e) => {
    const batch = e.data && e.data.messages;
    if (batch && batch.some((m) => m.type === "SceneNodeUpdateMessage")) window.__msg = true;
  });
  return w;
};
window.Worker.prototype = RealWorker.prototype;
(function tick(now) {
  if (window.__draws > 0) {
    window.__frames++; window.__draws = 0;
    if (window.__msg) {
      window.__fresh++; window.__msg = false;
      if (window.__last) window.__gap = Math.max(window.__gap, now - window.__last);
      window.__last = now;
    }
  }
  requestAnimationFrame(tick);
})();
"""
# when the page first shows a recipe summary: the wall-clock time (Date.now(), the clock Python's
# time.time() reads) of the second animation frame after the text changed in the DOM, by when
# the frame painting it has been produced
SHOWN = """
window.__shown = {};
(function watch() {
  if (!document.body) { requestAnimationFrame(watch); return; }
  let last = null;
  new MutationObserver(() => {
    const m = document.body.textContent.match(/Recipe: (\\d+)/);
    if (!m || m[1] === last) return;
    last = m[1];
    const key = m[0];
    requestAnimationFrame(() => requestAnimationFrame(() => { window.__shown[key] = Date.now(); }));
  }).observe(document.body, {subtree: true, childList: true, characterData: true});
})();
"""
RESET = "() => { window.__frames = 0; window.__fresh = 0; window.__gap = 0; window.__last = 0; "
RESET += "window.__t0 = performance.now(); }"
READ = "() => [window.__fresh, window.__gap, performance.now() - window.__t0, window.__frames]"


def load() -> str:
    return " ".join(f"{v:.1f}" for v in os.getloadavg())


def _profiles() -> dict[str, list[int]]:
    """Chromium processes by their --user-data-dir (one per launched browser, shared by its
    GPU, renderer and utility processes)."""
    out: dict[str, list[int]] = {}
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                cmd = f.read().replace(b"\0", b" ").decode(errors="replace")
        except OSError:
            continue
        if "chrom" not in cmd or "--user-data-dir=" not in cmd:
            continue
        out.setdefault(cmd.split("--user-data-dir=")[1].split()[0], []).append(int(pid))
    return out


def launch(p, args: list[str]):
    """(browser, its profile directory) for CPU accounting."""
    before = set(_profiles())
    browser = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=args)
    new = [d for d in _profiles() if d not in before]
    return browser, (new[0] if new else None)


def chromium_cpu(profile: str | None) -> float:
    """CPU seconds used so far by the live processes of one launched browser."""
    if profile is None:
        return float("nan")
    tick = os.sysconf("SC_CLK_TCK")
    total = 0.0
    for pid in _profiles().get(profile, []):
        try:
            with open(f"/proc/{pid}/stat") as f:
                st = f.read().rsplit(")", 1)[1].split()
        except OSError:
            continue
        total += (int(st[11]) + int(st[12])) / tick
    return total


class CpuMeter:
    """Browser CPU milliseconds per drawn frame over a measurement (all its processes)."""

    def __init__(self, profile: str | None) -> None:
        self.profile = profile
        self.c0 = chromium_cpu(profile)

    def per_frame(self, fps: float, seconds: float) -> float:
        return 1000.0 * (chromium_cpu(self.profile) - self.c0) / max(fps * seconds, 1e-9)


def _toggle_edit(ui: StudioUI, n: int) -> None:
    b = ui.session.bounds
    with ui.session.lock:
        if n % 2 == 0:  # a 4-cell line on the floor in front of the chair: 11 seeds
            ui.session.editor.box((b.nx // 2 - 2, 2, 0), (b.nx // 2 + 1, 2, 0))
        else:
            ui.session.editor.undo()
    ui.session.edited()


def edit_latency(ui: StudioUI, edits: int) -> list[float]:
    """Seconds from an edit to its recipe being in the UI state (server side)."""
    got = threading.Event()
    ui.listeners.append(lambda: got.set() if ui.session.recipe_is_current() else None)
    lat = []
    for n in range(edits):
        got.clear()
        t0 = time.perf_counter()
        _toggle_edit(ui, n)
        if not got.wait(30):
            raise RuntimeError("no recipe within 30 s")
        lat.append(time.perf_counter() - t0)
        assert ui.session.outcome is not None and ui.session.outcome.ok, (
            ui.session.outcome and ui.session.outcome.error
        )
    ui.session.listeners.pop()
    return lat


def browser_latency(ui: StudioUI, pages, edits: int) -> tuple[list[float], list[float]]:
    """Seconds from an edit until every page shows the new recipe summary: (on screen, from
    the page's own clock (SHOWN); seen by Playwright's polling, which adds its own delay)."""
    shown, seen = [], []
    for n in range(edits):
        want = "Recipe: 11" if n % 2 == 0 else "Recipe: 10"
        for p in pages:
            p.evaluate("() => { window.__shown = {}; }")
        t0, w0 = time.perf_counter(), time.time()
        _toggle_edit(ui, n)
        for p in pages:
            p.get_by_text(want).first.wait_for(timeout=30_000)
        seen.append(time.perf_counter() - t0)
        at = []
        for p in pages:
            p.wait_for_function(f"() => window.__shown['{want}'] !== undefined", timeout=30_000)
            at.append(p.evaluate(f"() => window.__shown['{want}']") / 1000.0 - w0)
        shown.append(max(at))
    return shown, seen


def canvas_size(page) -> str:
    """The three.js canvas: drawing buffer (device pixels) and CSS size, in the window."""
    w, h, cw, ch = page.evaluate(
        "() => { const c = document.querySelector('" + CANVAS + "'); "
        "return [c.width, c.height, c.clientWidth, c.clientHeight]; }"
    )
    return f"canvas {cw}x{ch} drawn at {w}x{h} in a {VIEWPORT['width']}x{VIEWPORT['height']} window"


def drawn(pages, seconds: float) -> list[tuple[float, float, float]]:
    """(frames/s drawn, longest gap between frames in s) of each page over about ``seconds``,
    each page's rate over its own measured interval (the calls into 5 pages take seconds)."""
    for p in pages:
        p.evaluate(RESET)
    time.sleep(seconds)
    out = []
    for p in pages:
        fresh, gap, ms, frames = p.evaluate(READ)
        out.append((fresh / (ms / 1000.0), gap / 1000.0, frames / (ms / 1000.0)))
    return out


def timed(fn, counter):
    """Run ``fn()``; returns (its result, counter() increase per second of wall time)."""
    c0, t0 = counter(), time.perf_counter()
    out = fn()
    return out, (counter() - c0) / (time.perf_counter() - t0)


def timed2(fn, counter, counter2):
    """``timed`` with two counters: (result, rate of counter, rate of counter2)."""
    c0, d0, t0 = counter(), counter2(), time.perf_counter()
    out = fn()
    dt = time.perf_counter() - t0
    return out, (counter() - c0) / dt, (counter2() - d0) / dt


def motion_rate(fps: float, sent: float, poses: float) -> float:
    """New frames per second of motion: the scene holds still between some moves (an update
    then repeats the pose and viser sends nothing), so only ``poses / sent`` of the time has
    anything new to draw."""
    return fps * sent / poses if poses > 0 else float("nan")


def open_page(browser, port: int, timeout_ms: int = 90_000):
    ctx = browser.new_context(viewport=VIEWPORT)
    ctx.add_init_script(COUNTERS)
    ctx.add_init_script(SHOWN)
    page = ctx.new_page()
    t0 = time.perf_counter()
    page.goto(f"http://127.0.0.1:{port}/")
    page.wait_for_selector(CANVAS, timeout=timeout_ms)
    page.get_by_text("Connected").first.wait_for(timeout=timeout_ms)
    return ctx, page, time.perf_counter() - t0


def eight_metamodule_recipe_cells() -> list[tuple[int, int, int]]:
    """Two 16-cell cubes side by side: 8 metamodules."""
    cube = service.load_template("cube16")[1]
    w = max(c[0] for c in cube) + 1
    return cube + [(c[0] + w, c[1], c[2]) for c in cube]


def old_scene(ui: StudioUI, on: bool) -> None:
    """Switch the design scene between the old path (shadow maps, viser's grid with its opaque
    plane under the voxels) and ours (no shadow maps, the floor as line segments)."""
    from studio.ui.scene import FLOOR_COLOUR

    scene = ui.server.scene
    scene.configure_default_lights(enabled=True, cast_shadow=on)
    if on:  # the old layout: the panel floating over the scene (drawn under it)
        ui.server.gui.main_panel.float()
    else:
        ui.server.gui.main_panel.dock_right()
    if on:
        b = ui.session.bounds
        ui._old_grid = scene.add_grid(  # type: ignore[attr-defined]
            "/old/grid",
            width=b.nx,
            height=b.ny,
            cell_size=1.0,
            section_size=5.0,
            position=(b.nx / 2, b.ny / 2, 0.002),
            shadow_opacity=0.0,
            plane_color=FLOOR_COLOUR,
            plane_opacity=1.0,
        )
    elif getattr(ui, "_old_grid", None) is not None:
        ui._old_grid.remove()  # type: ignore[attr-defined]
        ui._old_grid = None  # type: ignore[attr-defined]


class OldMetamoduleView:
    """The old path's view: one batched mesh node per part kind (16-segment meshes)."""

    def __init__(self, server, type_name: str, n: int) -> None:
        from studio.playback.poses import PART_KINDS
        from studio.ui.metamodules import part_mesh

        self.server, self.type_name, self.n = server, type_name, n
        self.handles = [
            server.scene.add_batched_meshes_trimesh(
                f"/old/mm/{kind}",
                part_mesh(kind),
                batched_wxyzs=np.tile([1.0, 0, 0, 0], (2 * n, 1)),
                batched_positions=np.zeros((2 * n, 3)),
                lod="off",
                cast_shadow=False,
                receive_shadow=False,
            )
            for kind in PART_KINDS
        ]

    def update(self, rot: np.ndarray, pos: np.ndarray) -> None:
        import viser.transforms as vtf

        from studio.playback.poses import display_rotations

        rot = display_rotations(self.type_name, rot)
        wxyz = vtf.SO3.from_matrix(rot.reshape(-1, 3, 3)).wxyz.reshape(self.n, 8, 4)
        with self.server.atomic():
            for k, handle in enumerate(self.handles):
                parts = [k, k + 4]
                handle.batched_wxyzs = wxyz[:, parts].reshape(-1, 4)
                handle.batched_positions = pos[:, parts].reshape(-1, 3)

    def remove(self) -> None:
        for h in self.handles:
            h.remove()


def old_stream(ui: StudioUI, page, res: dict, seconds: float, profile: str | None):
    """The old path replaying ``res`` at 10x: (updates/s sent, frames/s drawn, longest gap,
    canvas size, browser CPU ms per drawn frame)."""
    from studio.playback.assembly import AssemblyTimeline

    tl = AssemblyTimeline(res["type"], res)
    view = OldMetamoduleView(ui.server, res["type"], tl.n)
    lo, hi = tl.extent()
    b = ui.session.bounds
    lo, hi = np.minimum(lo, 0) - 2, np.maximum(hi, [b.nx, b.ny, 0]) + 2
    floor = ui.server.scene.add_box(
        "/old/floor",
        color=(215, 218, 222),
        dimensions=(hi[0] - lo[0], hi[1] - lo[1], 0.08),
        position=((hi[0] + lo[0]) / 2, (hi[1] + lo[1]) / 2, -0.06),
        cast_shadow=False,
    )
    ui.scene.set_visible(False)
    stop = threading.Event()
    sent = [0]

    def loop() -> None:
        t, last = 0.0, time.monotonic()
        while not stop.is_set():
            now = time.monotonic()
            t = (t + (now - last) * 10.0) % max(tl.duration, 1.0)
            last = now
            view.update(*tl.poses(t))
            sent[0] += 1
            time.sleep(max(0.0, 1 / 30 - (time.monotonic() - now)))

    th = threading.Thread(target=loop, daemon=True)
    th.start()
    time.sleep(1.0)
    meter, t0 = CpuMeter(profile), time.perf_counter()
    ((fps, gap, every),), rate = timed(lambda: drawn([page], seconds), lambda: sent[0])
    cpu = meter.per_frame(every, time.perf_counter() - t0)
    size = canvas_size(page)
    stop.set()
    th.join()
    view.remove()
    floor.remove()
    ui.scene.set_visible(True)
    return rate, (fps, gap, every), size, cpu


def new_stream(ui: StudioUI, jobs: JobManager, pages, seconds: float, profile: str | None):
    """Ours: press Assemble and measure while the run is computed, then while replaying.
    Returns ((updates/s, [(fps, gap) per page], still running, s waited, CPU ms per frame)
    computing, (updates/s, [...], CPU ms per frame) replaying, result)."""
    ap = ui.assembly_panel
    ap.speed.value = "10x"
    ap.start()
    end = time.monotonic() + 300  # the planner plans the seed order before the world runs
    while (ap.streamed < 10 or ap.frames_while_computing < 5) and time.monotonic() < end:
        time.sleep(0.05)
    waited = 300 - (end - time.monotonic())
    shown = lambda: ap.frames_shown  # noqa: E731
    poses = lambda: ap.poses_shown  # noqa: E731
    meter, t0 = CpuMeter(profile), time.perf_counter()
    computing, rate_c, poses_c = timed2(lambda: drawn(pages, seconds), shown, poses)
    cpu_c = meter.per_frame(computing[0][2], time.perf_counter() - t0)
    still = ui.jobs.get(ap.job_id).state == "running"
    job = jobs.wait(ap.job_id, 600)
    while ap.timeline is None:
        time.sleep(0.1)
    ap.replay("Pause")
    time.sleep(0.3)
    ap.show_time(0.0)
    ap.replay("Play")
    time.sleep(1.0)
    meter, t0 = CpuMeter(profile), time.perf_counter()
    replay, rate_r, poses_r = timed2(lambda: drawn(pages, seconds), shown, poses)
    cpu_r = meter.per_frame(replay[0][2], time.perf_counter() - t0)
    ap.replay("Pause")
    return (
        (rate_c, poses_c, computing, still, waited, cpu_c),
        (rate_r, poses_r, replay, cpu_r),
        job.result,
    )


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--edits", type=int, default=20)
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--clients", type=int, default=5)
    args = ap.parse_args()
    from playwright.sync_api import sync_playwright

    jobs = register_default_kinds(JobManager(1))
    ui = StudioUI(port=random.randint(20000, 40000), jobs=jobs, environment=False)
    chair = centred(service.load_template("chair")[1], ui.session.bounds)
    try:
        print(f"load average at start: {load()}")
        ui.session.load_cells("chair", chair)
        ui.session.worker.wait_idle(60)
        lat = edit_latency(ui, args.edits)
        print(
            f"edit -> recipe (chair, 40/44 cells, SRZ), server side: median "
            f"{statistics.median(lat):.3f} s, max {max(lat):.3f} s over {len(lat)} edits "
            f"(target < 0.5 s)"
        )
        with sync_playwright() as p:
            old_b, old_prof = launch(p, OLD_ARGS)
            new_b, new_prof = launch(p, ARGS)
            n_edits = 2 * max(2, args.edits // 4)  # even: each run ends on the chair

            old_scene(ui, True)
            octx, opage, _ = open_page(old_b, ui.port)
            opage.get_by_text("Recipe: 10").first.wait_for(timeout=60_000)
            old_lat = browser_latency(ui, [opage], n_edits)
            old_scene(ui, False)
            nctx, npage, _ = open_page(new_b, ui.port)
            npage.get_by_text("Recipe: 10").first.wait_for(timeout=60_000)
            octx.close()
            new_lat = browser_latency(ui, [npage], n_edits)
            print(
                f"edit -> recipe on screen in 1 browser (page clock): ours median "
                f"{statistics.median(new_lat[0]):.3f} s (max {max(new_lat[0]):.3f}), old path "
                f"median {statistics.median(old_lat[0]):.3f} s (max {max(old_lat[0]):.3f}), "
                f"{n_edits} edits each (target < 0.5 s); load {load()}"
            )
            print(
                f"  seen by Playwright's polling: ours median {statistics.median(new_lat[1]):.3f} s "
                f"(max {max(new_lat[1]):.3f}), old path median {statistics.median(old_lat[1]):.3f} s "
                f"(max {max(old_lat[1]):.3f})"
            )

            ui.session.load_cells(
                "two cubes", centred(eight_metamodule_recipe_cells(), ui.session.bounds)
            )
            ui.session.worker.wait_idle(60)
            assert ui.session.outcome is not None and ui.session.outcome.ok, (
                ui.session.outcome and ui.session.outcome.error
            )
            n = len(ui.session.outcome.recipe.seeds)
            computing, replaying, res = new_stream(ui, jobs, [npage], args.seconds, new_prof)
            rate_c, poses_c, comp, still, waited, cpu_c = computing
            rate_r, poses_r, rep, cpu_r = replaying
            size = canvas_size(npage)
            ui.assembly_panel.replay("Close")
            nctx.close()
            old_scene(ui, True)
            octx, opage, _ = open_page(old_b, ui.port)
            rate_o, old, size_o, cpu_o = old_stream(ui, opage, res, args.seconds, old_prof)
            octx.close()
            old_scene(ui, False)
            print(f"assembly stream, {n} metamodules, 1 headless client 960x640:")
            print(
                f"  ours while computing{'' if still else ' (the run ended during it)'}, "
                f"from {waited:.1f} s after Assemble (first records): "
                f"sent {rate_c:.1f} updates/s ({poses_c:.1f} new poses/s), drawn "
                f"{comp[0][0]:.1f} new frames/s ({comp[0][2]:.1f} in all; "
                f"{motion_rate(comp[0][0], rate_c, poses_c):.1f} per second of motion), longest "
                f"gap {comp[0][1]:.2f} s, browser CPU {cpu_c:.0f} ms per drawn frame"
            )
            print(
                f"  ours replaying: sent {rate_r:.1f} updates/s ({poses_r:.1f} new poses/s), drawn "
                f"{rep[0][0]:.1f} new frames/s ({rep[0][2]:.1f} in all; "
                f"{motion_rate(rep[0][0], rate_r, poses_r):.1f} per second of motion), longest "
                f"gap {rep[0][1]:.2f} s, browser CPU {cpu_r:.0f} ms per drawn frame; {size}"
            )
            print(
                f"  old path replaying: sent {rate_o:.1f} updates/s, drawn {old[0]:.1f} new "
                f"frames/s ({old[2]:.1f} in all), longest gap {old[1]:.2f} s, browser CPU "
                f"{cpu_o:.0f} ms per drawn frame; {size_o}"
                f"   (target >= 30 frames/s); load {load()}"
            )

            pages, ctxs = [], []
            for k in range(args.clients):  # one browser context (window) per client
                try:
                    ctx, pg, dt = open_page(new_b, ui.port)
                except Exception:  # noqa: BLE001 - a figure, not a crash
                    print(f"client {k + 1} did not show the scene within 90 s")
                    continue
                print(f"client {k + 1} loaded in {dt:.1f} s")
                pages.append(pg)
                ctxs.append(ctx)
            ui.assembly_panel.show_result(res)
            ui.assembly_panel.show_time(0.0)
            ui.assembly_panel.replay("Play")
            time.sleep(1.0)
            many, rate = timed(
                lambda: drawn(pages, args.seconds), lambda: ui.assembly_panel.frames_shown
            )
            ui.assembly_panel.replay("Close")
            print(
                f"assembly replay with {len(pages)} clients: sent {rate:.1f} updates/s; new "
                f"frames/s drawn per client {', '.join(f'{f[0]:.1f}' for f in many)} (in all "
                f"{', '.join(f'{f[2]:.1f}' for f in many)}); longest gap "
                f"{max(f[1] for f in many):.2f} s"
            )
            ui.session.load_cells("chair", chair)
            ui.session.worker.wait_idle(60)
            for pg in pages:
                pg.get_by_text("Recipe: 10").first.wait_for(timeout=60_000)
            shown, seen = browser_latency(ui, pages, 4)
            print(
                f"edit -> recipe on screen in all {len(pages)} browsers (page clocks): median "
                f"{statistics.median(shown):.3f} s, max {max(shown):.3f} s; seen by Playwright: "
                f"median {statistics.median(seen):.3f} s, max {max(seen):.3f} s"
            )
            for ctx in ctxs:
                ctx.close()
            old_b.close()
            new_b.close()
        print(f"load average at end: {load()}")
    finally:
        ui.close()
        jobs.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
