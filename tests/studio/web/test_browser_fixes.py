"""End-to-end (issue 18): a design no type builds gets a fix as green and red ghost cells,
applied with one click as one undo step; the library lists each design with its thumbnail; an
assembly's metamodules take their seeds' colours; a studio with a token opens from its link.
In Debian's headless chromium."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from studio.core.palette import seed_colour
from tests.studio.web.browser_studio import (
    CANVAS,
    open_page,
    skip_without_chromium,
    studio_ui,
    wait_until,
)

pytestmark = [pytest.mark.browser, pytest.mark.usefixtures("cloud_tables")]

SHOTS = Path("/tmp/studio2-shots")
BAR5 = [(6 + i, 8, 0) for i in range(5)]
"""No type builds a bar of 5: one cell too many."""
LINE = [(8, 8, 0), (9, 8, 0), (10, 8, 0), (11, 8, 0)]

skip_without_chromium()


def _shot(page, name: str) -> None:
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SHOTS / f"{name}.png"))


@pytest.fixture(scope="module")
def ui(tmp_path_factory):
    with studio_ui(tmp_path_factory.mktemp("lib")) as app:
        yield app


@pytest.fixture(scope="module")
def page(ui, browser):
    pg = open_page(browser, ui.port)
    yield pg
    pg.close()


def _load(ui, page, cells) -> None:
    ui.assembly_panel.replay("Close")
    ui.session.set_type("SRZ")
    ui.session.load_cells("design", cells)
    assert ui.session.worker.wait_idle(60)
    page.get_by_text(f"{len(cells)} cells").first.wait_for(timeout=20_000)


def test_an_unbuildable_design_gets_a_fix_in_ghost_cells_applied_in_one_click(ui, page):
    _load(ui, page, BAR5)
    page.get_by_role("tab", name="Recipe").click()
    suggest = page.get_by_role("button", name="Suggest a fix")
    suggest.wait_for(timeout=10_000)
    assert wait_until(lambda: not ui.fix_panel.suggest_button.disabled, 20)
    suggest.click()
    page.get_by_text("Fix:").first.wait_for(timeout=30_000)
    text = ui.fix_panel.text.content
    assert "remove 1 cell (red)" in text or "add" in text, text
    nodes = ui.scene._nodes
    ghosts = [n for n in ("/design/fix_add", "/design/fix_remove") if n in nodes]
    assert ghosts, "no ghost cells in the scene"
    for name in ghosts:
        colours = np.asarray(nodes[name].batched_colors)
        want = (40, 190, 70) if name.endswith("add") else (235, 40, 40)
        assert (colours == want).all()
    _shot(page, "fix-suggested")
    page.get_by_role("button", name="Apply fix").click()
    assert wait_until(lambda: ui.session.editor.count in (4, 8), 10)
    assert ui.session.worker.wait_idle(60)
    page.get_by_text("Recipe:").first.wait_for(timeout=30_000)
    assert ui.session.current_outcome().ok
    assert "/design/fix_add" not in ui.scene._nodes and "/design/fix_remove" not in ui.scene._nodes
    _shot(page, "fix-applied")
    ui.session.editor.undo()  # one undo step brings the bar of 5 back
    ui.session.edited()
    assert ui.session.editor.cells == set(BAR5)


def test_the_library_lists_each_design_with_its_thumbnail(ui, page):
    _load(ui, page, LINE)
    page.get_by_text("Recipe:").first.wait_for(timeout=30_000)
    page.get_by_role("tab", name="Library").click()
    assert ui.library_panel.save_current("thumb line")
    img = page.get_by_alt_text("thumbnail of", exact=False).first
    img.wait_for(timeout=20_000)
    assert page.evaluate(
        "() => [...document.querySelectorAll('img[alt^=\"thumbnail of\"]')]"
        ".every(i => i.complete && i.naturalWidth === 96)"
    )
    _shot(page, "library-thumbnails")


def test_an_assembly_shows_each_metamodule_in_its_seeds_colour(ui, page):
    from studio.core import service
    from studio.ui.view_geometry import centred

    cube = centred(service.load_template("cube16")[1], ui.session.bounds)
    _load(ui, page, cube)
    page.get_by_text("Recipe:").first.wait_for(timeout=30_000)
    page.get_by_role("tab", name="Assemble").click()
    page.get_by_role("button", name="Assemble", exact=True).click()
    assert wait_until(lambda: ui.assembly_panel.timeline is not None, 240)
    view = ui.assembly_panel.assembly_view
    colours = np.asarray(view.parts.handle.batched_colors)
    seed_of = ui.assembly_panel._seed_of
    assert sorted(seed_of.values()) == [0, 1, 2, 3], seed_of
    for m, seed in seed_of.items():
        outer = [p for p in range(8 * m, 8 * m + 8) if view.parts.kinds[p].endswith("_outer")]
        assert all(tuple(colours[p]) == seed_colour(seed) for p in outer)
    _shot(page, "assembly-seed-colours")


def test_a_studio_with_a_token_opens_from_its_link_and_not_without(browser, tmp_path):
    from studio.ui.app import StudioUI

    token = "a-token-for-this-test-0123"
    app = StudioUI(port=0, environment=False, token=token)
    try:
        pg = browser.new_page(viewport={"width": 1280, "height": 800})
        r = pg.goto(f"http://127.0.0.1:{app.port}/")
        assert r is not None and r.status == 401
        pg.goto(f"http://127.0.0.1:{app.port}/?token={token}")
        pg.wait_for_selector(CANVAS, timeout=60_000)
        pg.get_by_text("Connected").wait_for(timeout=60_000)
        assert "token" not in pg.url
        pg.close()
    finally:
        app.close()
