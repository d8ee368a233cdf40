"""End-to-end: a user presses Load test on the Recipe tab, sees in colour where a person would
overload the piece, takes the strong recipe and its load test passes (issue 20, item 5), in
Debian's headless chromium. Screenshots in /tmp/strength-shots."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from studio.core import service
from studio.core.load_view import OVER
from tests.studio.web.browser_studio import open_page, skip_without_chromium, studio_ui, wait_until

pytestmark = [pytest.mark.browser, pytest.mark.usefixtures("cloud_tables")]

SHOTS = Path("/tmp/strength-shots")

skip_without_chromium()


@pytest.fixture(scope="module")
def ui(tmp_path_factory):
    with studio_ui(tmp_path_factory.mktemp("lib")) as app:
        yield app


@pytest.fixture(scope="module")
def page(browser, ui):
    pg = open_page(browser, ui.port)
    yield pg
    pg.close()


def _shot(page, name: str) -> None:
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SHOTS / f"{name}.png"))


def _design(ui, page, name: str) -> None:
    page.get_by_role("tab", name="Design").click()
    page.get_by_label("Template").click()
    page.get_by_role("option", name=name).click()
    page.get_by_role("button", name="Load template").click()
    assert wait_until(lambda: ui.session.design_name == name)
    assert ui.session.worker.wait_idle(60)
    page.get_by_role("tab", name="Recipe").click()
    page.get_by_text("Recipe:").first.wait_for(timeout=30_000)


def _red_rows(ui) -> int:
    colours = np.asarray(ui.scene._nodes["/design/voxels"].batched_colors)
    return int((colours == np.array(OVER)).all(axis=1).sum())


def test_load_test_colours_the_chair_and_the_strong_recipe_holds(ui, page):
    lp = ui.load_panel
    _design(ui, page, "chair")
    page.get_by_role("button", name="Load test").click()
    page.get_by_text("Overloaded").first.wait_for(timeout=60_000)
    page.get_by_text("above 1 (overloaded)").first.wait_for(timeout=5_000)
    n_chair = len(service.load_template("chair")[1])
    assert _red_rows(ui) >= 4  # at least one metamodule in red
    assert len(ui.scene._nodes["/design/deflected"].batched_positions) == n_chair
    assert page.get_by_role("button", name="Find a strong recipe").is_visible()
    _shot(page, "chair-load-test")

    # the stool: the strong search finds a cover that holds; take it, test it again
    _design(ui, page, "stool")
    assert lp.legend.content == "" and "/design/deflected" not in ui.scene._nodes
    assert wait_until(lambda: lp.message.content == "" and lp.result is None)  # no stale verdict
    page.get_by_text("Overloaded").first.wait_for(state="hidden", timeout=10_000)
    page.get_by_role("button", name="Load test").click()
    page.get_by_text("Overloaded").first.wait_for(timeout=60_000)
    assert _red_rows(ui) >= 4
    _shot(page, "stool-load-test")
    page.get_by_role("button", name="Find a strong recipe").click()
    assert wait_until(lambda: lp.button.disabled)  # gated while the search runs
    page.get_by_text("A strong recipe holds").first.wait_for(timeout=150_000)
    assert not lp.button.disabled
    page.get_by_role("button", name="Use the strong recipe").click()
    page.get_by_text("Holds").first.wait_for(timeout=20_000)
    assert ui.session.current_outcome().recipe is lp.strong.recipe
    page.get_by_role("button", name="Load test").click()  # a fresh run on the taken recipe
    assert wait_until(lambda: lp.button.disabled, 5)
    assert wait_until(lambda: not lp.button.disabled, 60)
    page.get_by_text("Holds").first.wait_for(timeout=5_000)
    assert lp.result is not None and lp.result.verdict == "holds"
    assert _red_rows(ui) == 0
    _shot(page, "stool-strong-holds")
