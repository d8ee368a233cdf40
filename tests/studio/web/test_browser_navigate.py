"""End-to-end: the Gait tab's Navigate folder in Debian's headless chromium, driven by
Playwright: a target clicked on the real canvas behind a wall, the planned path drawn round
it, the robot's poses streamed while the physics runs, and Stop brings the design back."""

from __future__ import annotations

import math
import time

import pytest

from planner.geometry.lattice import PITCH_M
from studio.ui.navigate_panel import GAITS, WALL_FLOOR
from studio.ui.room_geometry import top_view
from studio.ui.view_geometry import FOV_DEG
from tests.studio.web.browser_studio import (
    CANVAS,
    open_page,
    skip_without_chromium,
    studio_ui,
    wait_until,
)

pytestmark = [pytest.mark.browser]

TARGET_M = (1.0, 0.1)
"""Behind the demo floor's wall (x 0.45..0.55 m, y -0.55..0.55 m)."""

skip_without_chromium()
if not (GAITS / "PER.json").is_file():
    pytest.skip("web_assets/gaits/PER.json is not in this checkout", allow_module_level=True)


@pytest.fixture(scope="module")
def ui():
    with studio_ui(None) as app:
        yield app


@pytest.fixture(scope="module")
def page(ui, browser):
    pg = open_page(browser, ui.port, (960, 640))
    yield pg
    pg.close()


def _point_on_canvas(page, rect, x: float, y: float) -> dict[str, float]:
    """Where floor point (x, y) (cells) is on the canvas under top_view(rect)."""
    box = page.locator(CANVAS).bounding_box()
    assert box is not None
    pose = top_view(rect, 1.0)
    h = pose.position[2]
    t = math.tan(math.radians(FOV_DEG) / 2)
    u = (x - pose.look_at[0]) / (h * t * box["width"] / box["height"])
    v = (y - pose.look_at[1]) / (h * t)
    return {"x": (0.5 + u / 2) * box["width"], "y": (0.5 - v / 2) * box["height"]}


def test_click_a_target_behind_a_wall_and_watch_the_walk(ui, page):
    nav = ui.navigate_panel
    ui.session.load_cells("probe", [(1, 1, 0), (2, 1, 0)])
    design = set(ui.session.editor.cells)
    page.get_by_role("tab", name="Gait").click()
    page.get_by_role("button", name="Pick target").click()
    assert wait_until(lambda: nav.armed)
    time.sleep(1.0)  # the camera reaches the browser
    sx, sy = nav.start
    x0, y0, x1, y1 = (v / PITCH_M for v in WALL_FLOOR["bounds_m"])
    rect = (sx + x0, sy + y0, sx + x1, sy + y1)
    at = _point_on_canvas(page, rect, sx + TARGET_M[0] / PITCH_M, sy + TARGET_M[1] / PITCH_M)
    page.locator(CANVAS).click(position=at)
    assert wait_until(lambda: nav.paths_drawn >= 1), nav.message.content
    goal = nav.path[-1]
    assert abs(goal[0] - TARGET_M[0]) < 0.1 and abs(goal[1] - TARGET_M[1]) < 0.1
    assert max(abs(p[1]) for p in nav.path) > 0.55, "the path does not go round the wall"
    page.get_by_text("Walking to").first.wait_for(timeout=10_000)
    assert wait_until(lambda: nav.frames is not None and len(nav.frames.times) > 25, 120)
    shown = nav.frames_shown
    assert wait_until(lambda: nav.frames_shown > shown + 10, 20), "the view does not play the walk"
    page.get_by_role("button", name="Stop walking").click()
    assert wait_until(lambda: nav.view is None and ui.scene.editing)
    assert ui.session.editor.cells == design  # the click on the floor did not edit the design


def test_a_target_inside_the_wall_is_refused(ui):
    nav = ui.navigate_panel
    nav.arm()
    assert not nav.go((0.5, 0.0))
    assert "inside obstacle" in nav.message.content and nav.armed
    nav.stop()


def test_bumps_are_drawn_walked_on_and_cleared(ui, page):
    """Picked in the Bumps dropdown as a user: the bumps are drawn on the map; the walk runs
    on them (its world has the heightfield); Stop takes them away."""
    nav = ui.navigate_panel
    page.get_by_role("tab", name="Gait").click()
    page.get_by_label("Bumps").click()
    page.get_by_role("option", name="1 cm bumps").click()
    assert wait_until(lambda: nav.bumps.value == "1 cm bumps")
    page.get_by_role("button", name="Pick target").click()
    assert wait_until(lambda: nav.armed and "bumps" in nav._nodes)
    assert nav.drawn_floor is not None and nav.drawn_floor.height_m == 0.01
    nav.bumps.value = "2 cm bumps"  # changed after the pick: the walk's floor is drawn
    floor = nav.rough()
    assert floor is not None and floor.height_m == 0.02
    before = nav.frames
    assert nav.go((-0.6, 0.0))

    def streaming() -> bool:
        f = nav.frames
        return f is not None and f is not before and len(f.times) > 5

    assert wait_until(streaming, 60)
    assert nav.walk_floor == floor and nav.drawn_floor == floor
    nav.stop()
    assert "bumps" not in nav._nodes
    nav.bumps.value = "flat"
    assert nav.rough() is None


def test_the_bump_mesh_is_the_floors_heights():
    from sim.locomotion.steering.rough_floor import RoughFloor
    from studio.ui.navigate_panel import bump_mesh

    floor = RoughFloor(height_m=0.02, half_m=1.0)
    verts, faces = bump_mesh(floor, 0.04)
    n = int(round(math.sqrt(len(verts))))
    assert n * n == len(verts) and len(faces) == 2 * (n - 1) ** 2
    assert faces.max() == len(verts) - 1
    assert verts[:, 2].min() == 0.0 and verts[:, 2].max() <= 0.02 + 1e-12
    assert verts[:, 0].min() == -1.0 and verts[:, 0].max() == 1.0
