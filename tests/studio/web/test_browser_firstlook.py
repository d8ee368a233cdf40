"""End-to-end: a newcomer opening the studio finds the chair designed, its recipe solved, and one
line saying what to click (issue 18, "First look"), in Debian's headless chromium."""

from __future__ import annotations

import argparse

import pytest

from studio.commands import studio as studio_command
from studio.core import service
from tests.studio.web.browser_studio import CANVAS, skip_without_chromium, studio_ui

pytestmark = [pytest.mark.browser, pytest.mark.usefixtures("cloud_tables")]


skip_without_chromium()


def _studio_args(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    studio_command.register(parser.add_subparsers())
    return parser.parse_args(["studio", *argv])


def test_the_studio_command_opens_on_the_chair_unless_told_empty():
    assert studio_command.FIRST_LOOK == "chair"
    assert not _studio_args().empty
    assert _studio_args("--empty").empty


@pytest.fixture(scope="module")
def ui(tmp_path_factory):
    with studio_ui(tmp_path_factory.mktemp("lib"), first_look=studio_command.FIRST_LOOK) as app:
        yield app


def test_a_fresh_studio_shows_the_chair_with_its_recipe_and_a_hint(ui, browser_page):
    from studio.ui.view_geometry import centred

    chair = centred(service.load_template("chair")[1], ui.session.bounds)
    page = browser_page(ui.port)
    page.get_by_text("New here?").first.wait_for(timeout=20_000)
    hint = page.get_by_text("to watch this design build itself").first
    assert "click a face to add a cell" in hint.inner_text()
    page.get_by_text(f"{len(chair)} cells").first.wait_for(timeout=20_000)
    assert ui.session.editor.cells == set(chair)
    assert ui.session.worker.wait_idle(60)
    outcome = ui.session.current_outcome()
    assert outcome is not None and outcome.ok
    seeds = outcome.recipe.seeds
    labels = sorted(f"{s['order'] + 1} {s['shape']}" for s in service.seed_view(outcome.recipe))
    # the scene: the chair's voxels and each seed's label (build order, shape) at its foot
    voxels = ui.scene._nodes["/design/voxels"]
    assert len(voxels.batched_positions) == len(chair)
    assert sorted(text for (text, _), _h in ui.scene._labels.values()) == labels
    page.get_by_role("tab", name="Recipe").click()
    page.get_by_text(f"Recipe: {len(seeds)} SRZ").first.wait_for(timeout=20_000)


@pytest.fixture(scope="module")
def browser_page(browser):
    pages = []

    def open_page(port: int):
        pg = browser.new_page(viewport={"width": 1280, "height": 800})
        pg.goto(f"http://127.0.0.1:{port}/")
        pg.wait_for_selector(CANVAS, timeout=60_000)
        pg.get_by_text("Connected").wait_for(timeout=60_000)
        pages.append(pg)
        return pg

    yield open_page
    for pg in pages:
        pg.close()
