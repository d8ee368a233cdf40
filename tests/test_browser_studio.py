"""End-to-end: the real viser studio page in Debian's headless chromium, driven by Playwright."""

from __future__ import annotations

import io
import os
import random
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

from studio import service
from studio.library import Library

pytestmark = pytest.mark.browser

CHROMIUM = "/usr/bin/chromium"
ARGS = [
    "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run",
]
CANVAS = 'canvas[data-engine^="three.js"]'
DOCS = Path(__file__).resolve().parents[1] / "docs"

if shutil.which(CHROMIUM) is None:  # `make test` installs it (scripts/install-system-deps.sh)
    pytest.skip(f"{CHROMIUM} is missing: run scripts/install-system-deps.sh",
                allow_module_level=True)


@pytest.fixture(scope="module")
def ui(tmp_path_factory):
    from studio.job_kinds import register_default_kinds
    from studio.jobs import JobManager
    from studio.ui.app import StudioUI

    lib = Library(tmp_path_factory.mktemp("lib") / "designs.sqlite3")
    jobs = register_default_kinds(JobManager(max_running=1))
    app = StudioUI(port=random.randint(20000, 40000), library=lib, jobs=jobs, environment=False)
    yield app
    app.close()
    jobs.shutdown()


@pytest.fixture(scope="module")
def browser():
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, headless=True, args=ARGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def shared_page(ui, browser):
    pg = browser.new_page(viewport={"width": 960, "height": 640})
    pg.goto(f"http://127.0.0.1:{ui.port}/")
    pg.wait_for_selector(CANVAS, timeout=60_000)
    pg.get_by_text("Connected").wait_for(timeout=60_000)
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
    with ui.lock:
        ui.editor.clear()
    ui.edited()
    ui.worker.wait_idle(30)


def _wait(predicate, timeout=20.0) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return False


def _canvas_click(page, fx: float, fy: float, modifiers=None) -> None:
    canvas = page.locator(CANVAS)
    box = canvas.bounding_box()
    assert box is not None
    canvas.click(position={"x": fx * box["width"], "y": fy * box["height"]},
                 modifiers=modifiers or [])


def test_click_adds_and_shift_click_removes(ui, page):
    _reset(ui)
    page.get_by_text("0 cells").first.wait_for(timeout=10_000)
    _canvas_click(page, 0.4, 0.6)
    assert _wait(lambda: ui.editor.count == 1), "a click on the floor did not add a voxel"
    page.get_by_text("1 cells, 11 x 11 x 11 cm").first.wait_for(timeout=10_000)
    (first,) = ui.editor.cells
    _canvas_click(page, 0.4, 0.6)  # the same ray now hits a face of that voxel
    assert _wait(lambda: ui.editor.count == 2)
    (second,) = ui.editor.cells - {first}
    assert sum(abs(a - b) for a, b in zip(first, second, strict=True)) == 1  # face neighbour
    _canvas_click(page, 0.4, 0.6, modifiers=["Shift"])
    assert _wait(lambda: ui.editor.count == 1)
    page.get_by_role("button", name="Undo").click()
    assert _wait(lambda: ui.editor.count == 2)
    page.get_by_text("2 cells").first.wait_for(timeout=10_000)


def test_chair_template_shows_recipe(ui, page):
    if "chair" not in service.list_templates():
        pytest.skip("the chair template is not in this checkout yet")
    _reset(ui)
    page.get_by_label("Template").click()
    page.get_by_role("option", name="chair").click()
    page.get_by_role("button", name="Load template").click()
    assert _wait(lambda: ui.editor.count > 0)
    n = ui.editor.count
    page.get_by_text(f"{n} cells").first.wait_for(timeout=10_000)
    page.get_by_text("Recipe:").first.wait_for(timeout=30_000)
    text = page.get_by_text("Recipe:").first.inner_text()
    assert f"{n // 4} " in text


def test_assemble_chair_shows_result(ui, page):
    if "chair" not in service.list_templates() or not service.feature_status()["assembly"]:
        pytest.skip("the chair template or planner.assembly is not in this checkout yet")
    from studio.ui.design_panel import centred

    _reset(ui)
    ui.load_cells("chair", centred(service.load_template("chair")[1], ui.bounds))
    page.get_by_text("Recipe: 10").first.wait_for(timeout=30_000)
    page.get_by_role("tab", name="Assemble").click()
    page.get_by_role("button", name="Assemble").click()
    page.get_by_text("seeds filled;").first.wait_for(timeout=60_000)
    job = ui.jobs.get(ui.assembly_panel.job_id)
    assert job.state == "done"
    text = page.get_by_text("seeds filled;").first.inner_text()
    assert f"{job.result['moves_total']} moves" in text
    assert ui.assembly_panel.timeline.n == len(job.result["starts"])
    page.get_by_role("button", name="Close").click()
    assert _wait(lambda: ui.assembly_panel.view is None)


def test_malformed_recipe_upload_is_refused(ui, page, tmp_path):
    _reset(ui)
    with ui.lock:
        ui.editor.add([(2, 2, 0), (3, 2, 0)])
    ui.edited()
    before = ui.editor.cells
    bad = tmp_path / "bad.recipe.json"
    bad.write_text('{"format": "roombots-recipe", "version": 1, "seeds": [{"cells": "oops"}]}')
    page.get_by_role("tab", name="Files").click()
    upload = page.locator(f"#file_upload_{ui.files_panel.up_recipe._impl.uuid}")
    upload.set_input_files(str(bad))
    page.get_by_text("Recipe refused").first.wait_for(timeout=20_000)
    assert ui.editor.cells == before  # nothing changed
    page.get_by_text("2 cells").first.wait_for(timeout=5_000)


def test_screenshot_is_not_blank(ui, page, tmp_path):
    from PIL import Image

    _reset(ui)
    from studio.ui.design_panel import centred

    cells = service.load_template("chair")[1] if "chair" in service.list_templates() else [
        (i, j, k) for i in range(3) for j in range(3) for k in range(2)
    ]
    cells = centred(cells, ui.bounds)
    ui.load_cells("chair", cells)
    ui.worker.wait_idle(30)
    page.get_by_text(f"{len(cells)} cells").first.wait_for(timeout=10_000)
    time.sleep(1.5)  # let the software renderer settle
    png = page.locator(CANVAS).screenshot()
    img = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(np.int32)
    assert img.std() > 10, "the canvas is blank"
    # the voxels are drawn: pixels of voxel or seed colour cover a visible part of the view
    colours = {tuple(c) for c in img.reshape(-1, 3)[::7]}
    assert len(colours) > 50
    close = page.locator(".mantine-Notification-closeButton")
    if close.count():
        close.first.click()  # the "software WebGL" notice
        time.sleep(0.5)
    page.screenshot(path=str(tmp_path / "studio.png"))
    if os.environ.get("ROOMBOTS_UPDATE_SCREENSHOT"):  # refresh the README's picture
        page.set_viewport_size({"width": 1280, "height": 800})
        time.sleep(3)
        page.screenshot(path=str(DOCS / "studio.png"))
        page.set_viewport_size({"width": 960, "height": 640})
