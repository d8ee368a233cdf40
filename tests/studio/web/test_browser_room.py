"""End-to-end: the Room tab in Debian's headless chromium, driven by Playwright: a room loaded
from the library, two pieces placed by clicks on the real canvas, the room assembled and its
run streamed and finished."""

from __future__ import annotations

import math
import time

import pytest

from studio.core import service
from studio.core.rooms import RoomStore
from studio.ui.room_geometry import top_view
from studio.ui.view_geometry import FOV_DEG
from tests.studio.web.browser_studio import (
    CANVAS,
    open_page,
    skip_without_chromium,
    studio_ui,
    wait_until,
)

pytestmark = [pytest.mark.browser, pytest.mark.usefixtures("cloud_tables")]

EMPTY = {
    "format": "roombots-room",
    "version": 1,
    "name": "two cubes",
    "type": "SRZ",
    "floor": {"min": [0, 0], "max": [16, 18]},
    "walls": [{"min": [-1, 18, 0], "max": [16, 18, 5]}],
    "obstacles": [],
    "storage": {"min": [0, 0], "max": [16, 9]},
    "pieces": [],
}
FLOOR = (0, 0, 16, 18)
PLACES = [(2, 12), (9, 12)]
"""Where the test clicks (floor cells): two cube stools, 3 free cells apart."""

skip_without_chromium()


@pytest.fixture(scope="module")
def ui(tmp_path_factory):
    with studio_ui(
        tmp_path_factory.mktemp("lib"), max_running=1, before=lambda lib: RoomStore(lib).save(EMPTY)
    ) as app:
        yield app


@pytest.fixture(scope="module")
def page(ui, browser):
    pg = open_page(browser, ui.port, (960, 640))
    yield pg
    pg.close()


def _choose(page, label: str, option: str) -> None:
    page.get_by_role("combobox", name=label).click()
    page.get_by_role("option", name=option, exact=True).click()


def _cell_on_canvas(page, i: int, j: int) -> dict[str, float]:
    """Where the middle of floor cell (i, j) is on the canvas, seen from above (room_geometry
    .top_view: the camera over the floor's centre looking down, +y up on screen)."""
    box = page.locator(CANVAS).bounding_box()
    assert box is not None
    pose = top_view(FLOOR, 1.0)
    h = pose.position[2]
    t = math.tan(math.radians(FOV_DEG) / 2)
    x = (i + 0.5 - pose.look_at[0]) / (h * t * box["width"] / box["height"])
    y = (j + 0.5 - pose.look_at[1]) / (h * t)
    return {"x": (0.5 + x / 2) * box["width"], "y": (0.5 - y / 2) * box["height"]}


def test_lay_out_two_pieces_by_clicks_and_assemble_the_room(ui, page):
    if "cube16" not in service.list_templates() or not service.feature_status()["assembly"]:
        pytest.skip("the cube16 template or the assembly is not in this checkout")
    rp = ui.room_panel
    ui.session.load_cells("probe", [(1, 1, 0), (2, 1, 0), (3, 1, 0), (4, 1, 0)])
    design = set(ui.session.editor.cells)
    page.get_by_role("tab", name="Room").click()
    page.get_by_text("Room file").click()
    _choose(page, "Rooms", "1: two cubes")
    page.get_by_role("button", name="Load room").click()
    page.get_by_text("Loaded room").first.wait_for(timeout=20_000)
    page.get_by_role("button", name="From above").click()
    _choose(page, "Design", "template: cube16")
    assert wait_until(lambda: rp.design.value == "template: cube16")
    time.sleep(1.0)  # the camera reaches the browser
    for n, (i, j) in enumerate(PLACES):
        page.locator(CANVAS).click(position=_cell_on_canvas(page, i, j))
        assert wait_until(lambda n=n: len(rp.doc["pieces"]) == n + 1), rp.message.content
    assert [p["at"] for p in rp.doc["pieces"]] == [list(c) for c in PLACES]
    assert ui.session.editor.cells == design  # clicks on the room did not edit the design
    page.get_by_role("button", name="Assemble room").click()
    assert wait_until(lambda: rp.build.job_id is not None, 10)
    job = ui.jobs.get(rp.build.job_id)
    page.locator(".mantine-Progress-root").first.wait_for(timeout=30_000)
    assert page.get_by_role("button", name="Assemble room").is_disabled()
    page.get_by_text("Built.").first.wait_for(timeout=600_000)
    assert job.state == "done", job.error
    assert rp.build.run.streamed == len(job.result["trace"])
    assert rp.build.run.frames_while_computing > 0, "nothing was drawn while the run streamed"
    page.get_by_role("cell", name="cube16 2", exact=True).wait_for(timeout=10_000)  # per piece
    assert wait_until(lambda: not page.get_by_role("button", name="Assemble room").is_disabled())
