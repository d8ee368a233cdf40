"""End-to-end: the real viser studio page in Debian's headless chromium, driven by Playwright."""

from __future__ import annotations

import io
import os
import time
from pathlib import Path

import numpy as np
import pytest

from studio.core import service
from tests.studio.web.browser_studio import (
    CANVAS,
    open_page,
    skip_without_chromium,
    studio_ui,
    wait_until,
)

pytestmark = [pytest.mark.browser, pytest.mark.usefixtures("cloud_tables")]

# counts animation frames in which WebGL drew something (viser renders on demand)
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
DOCS = Path(__file__).resolve().parents[3] / "docs"

skip_without_chromium()


@pytest.fixture(scope="module")
def ui(tmp_path_factory):
    with studio_ui(tmp_path_factory.mktemp("lib"), max_running=1) as app:
        yield app


@pytest.fixture(scope="module")
def shared_page(ui, browser):
    pg = open_page(browser, ui.port, (960, 640), init_script=COUNTERS)
    yield pg
    pg.close()


@pytest.fixture()
def page(ui, shared_page):
    """One page for the module (a software-rendered load is slow); each test starts empty."""
    _reset(ui)
    shared_page.get_by_role("tab", name="Design").click()
    shared_page.get_by_text("0 cells").first.wait_for(timeout=20_000)
    return shared_page


def _reset(ui) -> None:
    with ui.session.lock:
        ui.session.editor.clear()
    ui.session.edited()
    ui.session.worker.wait_idle(30)


def _canvas_click(page, fx: float, fy: float, modifiers=None) -> None:
    canvas = page.locator(CANVAS)
    box = canvas.bounding_box()
    assert box is not None
    canvas.click(
        position={"x": fx * box["width"], "y": fy * box["height"]}, modifiers=modifiers or []
    )


def test_click_adds_and_shift_click_removes(ui, page):
    _reset(ui)
    page.get_by_text("0 cells").first.wait_for(timeout=10_000)
    _canvas_click(page, 0.4, 0.6)
    assert wait_until(lambda: ui.session.editor.count == 1), (
        "a click on the floor did not add a voxel"
    )
    page.get_by_text("1 cell, 11 x 11 x 11 cm").first.wait_for(timeout=10_000)
    (first,) = ui.session.editor.cells
    _canvas_click(page, 0.4, 0.6)  # the same ray now hits a face of that voxel
    assert wait_until(lambda: ui.session.editor.count == 2)
    (second,) = ui.session.editor.cells - {first}
    assert sum(abs(a - b) for a, b in zip(first, second, strict=True)) == 1  # face neighbour
    _canvas_click(page, 0.4, 0.6, modifiers=["Shift"])
    assert wait_until(lambda: ui.session.editor.count == 1)
    page.get_by_role("button", name="Undo").click()
    assert wait_until(lambda: ui.session.editor.count == 2)
    page.get_by_text("2 cells").first.wait_for(timeout=10_000)


def test_chair_template_shows_recipe(ui, page):
    if "chair" not in service.list_templates():
        pytest.skip("the chair template is not in this checkout yet")
    _reset(ui)
    page.get_by_label("Template").click()
    page.get_by_role("option", name="chair").click()
    page.get_by_role("button", name="Load template").click()
    assert wait_until(lambda: ui.session.editor.count > 0)
    n = ui.session.editor.count
    page.get_by_text(f"{n} cells").first.wait_for(timeout=10_000)
    page.get_by_text("Recipe:").first.wait_for(timeout=30_000)
    text = page.get_by_text("Recipe:").first.inner_text()
    assert f"{n // 4} " in text


def test_assemble_streams_while_computing_then_shows_result(ui, page):
    if "cube16" not in service.list_templates() or not service.feature_status()["assembly"]:
        pytest.skip("the cube16 template or planner.worlds.assemble is not in this checkout yet")
    from studio.ui.view_geometry import centred

    _reset(ui)
    ui.session.load_cells("cube16", centred(service.load_template("cube16")[1], ui.session.bounds))
    page.get_by_text("Recipe: 4").first.wait_for(timeout=30_000)
    page.get_by_role("tab", name="Assemble").click()
    page.get_by_role("button", name="Assemble").click()
    ap = ui.assembly_panel
    assert wait_until(lambda: ap.job_id is not None and ap.view is not None, 30)
    job = ui.jobs.get(ap.job_id)
    page.evaluate("() => { window.__frames = 0; }")
    # while the run is computed: the progress bar shows and streamed poses are drawn
    page.locator(".mantine-Progress-root").first.wait_for(timeout=10_000)
    computing = wait_until(lambda: ap.frames_while_computing > 10 or job.state != "running", 120)
    drawn = page.evaluate("() => window.__frames")
    page.get_by_text("seeds filled;").first.wait_for(timeout=240_000)
    assert job.state == "done"
    assert computing and ap.latest_while_computing > 0
    assert drawn > 0, "the page drew nothing while the run streamed"
    assert ap.streamed == len(job.result["trace"])
    text = page.get_by_text("seeds filled;").first.inner_text()
    assert f"{job.result['moves_total']} moves" in text
    assert ap.timeline.n == len(job.result["starts"])
    page.get_by_role("button", name="Close").click()
    assert wait_until(lambda: ap.view is None)


def test_world_option(ui, page):
    from studio.core.job_kinds import mujoco_world_available

    page.get_by_role("tab", name="Assemble").click()
    page.get_by_role("combobox", name="World").click()
    page.get_by_role("option", name="mujoco").click()
    assert wait_until(lambda: ui.assembly_panel.world.value == "mujoco")
    if mujoco_world_available():
        assert page.get_by_text("not available in this build").count() == 0
    else:  # visible but refused, with a note saying why
        page.get_by_text("not available in this build").first.wait_for(timeout=10_000)
    page.get_by_role("combobox", name="World").click()
    page.get_by_role("option", name="lattice").click()
    assert wait_until(lambda: ui.assembly_panel.world.value == "lattice")


def test_current_design_as_gait_robot(ui, page, tmp_path, monkeypatch):
    monkeypatch.setenv("ROOMBOTS_STUDIO_DATA", str(tmp_path))
    gp = ui.gait_panel
    page.get_by_role("tab", name="Gait").click()
    page.get_by_role("combobox", name="Robot").click()
    page.get_by_role("option", name="current design").click()
    assert wait_until(lambda: gp.robot.value == "current design")
    page.get_by_role("button", name="Start").click()  # the design is empty: refused in words
    page.get_by_text("cannot be a gait robot").first.wait_for(timeout=10_000)
    assert gp.job_id is None
    with ui.session.lock:
        ui.session.editor.add([(4, 4, 0), (5, 4, 0), (6, 4, 0), (7, 4, 0)])
    ui.session.edited()
    assert ui.session.worker.wait_idle(30) and ui.session.recipe_is_current()
    gp.particles.value, gp.iterations.value = 2, 1
    page.get_by_role("button", name="Start").click()
    assert wait_until(lambda: gp.job_id is not None, 10)
    job = ui.jobs.wait(gp.job_id, 240)
    assert job.state == "done", job.error
    page.get_by_text("validated from 10 perturbed starts").first.wait_for(timeout=20_000)
    # the fitness plot is drawn at its panel's width the first time, not squeezed
    page.locator(".uplot").first.wait_for(timeout=10_000)
    widths = page.evaluate(
        "() => [...document.querySelectorAll('.uplot')].filter(u => u.offsetParent)"
        ".map(u => [u.getBoundingClientRect().width, u.parentElement.getBoundingClientRect().width])"
    )
    assert widths and all(w >= 0.9 * pw and w > 200 for w, pw in widths), widths
    page.get_by_role("button", name="Play").click()
    assert wait_until(lambda: gp.view is not None and gp.frames is not None, 60)
    assert len(gp.frames.kinds) == 8  # the design's one metamodule: 2 modules, 8 parts
    page.get_by_role("button", name="Stop", exact=True).click()
    assert wait_until(lambda: gp.view is None)  # the robot leaves the scene, the design shows again
    gp.robot.value = "PER"


def test_malformed_recipe_upload_is_refused(ui, page, tmp_path):
    _reset(ui)
    with ui.session.lock:
        ui.session.editor.add([(2, 2, 0), (3, 2, 0)])
    ui.session.edited()
    before = ui.session.editor.cells
    bad = tmp_path / "bad.recipe.json"
    bad.write_text('{"format": "roombots-recipe", "version": 1, "seeds": [{"cells": "oops"}]}')
    page.get_by_role("tab", name="Files").click()
    upload = page.locator(f"#file_upload_{ui.files_panel.up_recipe._impl.uuid}")
    upload.set_input_files(str(bad))
    page.get_by_text("Recipe refused").first.wait_for(timeout=20_000)
    assert ui.session.editor.cells == before  # nothing changed
    page.get_by_text("2 cells").first.wait_for(timeout=5_000)


def test_screenshot_is_not_blank(ui, page, tmp_path):
    from PIL import Image

    _reset(ui)
    from studio.ui.view_geometry import centred

    cells = (
        service.load_template("chair")[1]
        if "chair" in service.list_templates()
        else [(i, j, k) for i in range(3) for j in range(3) for k in range(2)]
    )
    cells = centred(cells, ui.session.bounds)
    ui.session.load_cells("chair", cells)
    ui.session.worker.wait_idle(30)
    page.get_by_text(f"{len(cells)} cells").first.wait_for(timeout=10_000)
    time.sleep(1.5)  # let the software renderer settle
    png = page.locator(CANVAS).screenshot()
    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(np.int32)
    assert img.std() > 10, "the canvas is blank"
    # the voxels are drawn: pixels of voxel or seed colour cover a visible part of the view
    colours = {tuple(c) for c in img.reshape(-1, 3)[::7]}
    assert len(colours) > 50
    close = page.locator(".mantine-Notification-closeButton")
    for _ in range(close.count()):  # the "software WebGL" notice, the upload's
        close.first.click()
        time.sleep(0.3)
    page.screenshot(path=str(tmp_path / "studio.png"))
    if os.environ.get("ROOMBOTS_UPDATE_SCREENSHOT"):  # refresh the README's picture
        page.set_viewport_size({"width": 1280, "height": 800})
        time.sleep(3)
        page.screenshot(path=str(DOCS / "studio.png"))
        page.set_viewport_size({"width": 960, "height": 640})
