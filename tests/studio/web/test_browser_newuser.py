"""End-to-end: the studio as a new user finds it (issue 18), in Debian's headless chromium.

Each test is one thing a user met: a double click that started two jobs, a run's figures left
over a new design, a type change whose scene and panel disagreed, a green toast for a refused
file, a design reopened as another type, a recipe file named "design", /docs blank offline."""

from __future__ import annotations

import json
import re
import time
from pathlib import Path

import pytest

from studio.core import service
from studio.core.library import Library
from tests.studio.web.browser_studio import open_page, skip_without_chromium, studio_ui, wait_until

pytestmark = [pytest.mark.browser, pytest.mark.usefixtures("cloud_tables")]

SHOTS = Path("/tmp/ux-shots")
LINE = [(8, 8, 0), (9, 8, 0), (10, 8, 0), (11, 8, 0)]
"""One metamodule of any type: a quick recipe and a quick assembly."""

skip_without_chromium()


@pytest.fixture(scope="module")
def ui(tmp_path_factory):
    with studio_ui(tmp_path_factory.mktemp("lib")) as app:
        yield app


@pytest.fixture(scope="module")
def shared_page(ui, browser):
    pg = open_page(browser, ui.port, accept_downloads=True)
    yield pg
    pg.close()


@pytest.fixture()
def page(ui, shared_page):
    """One page for the module; each test starts with the design empty, as SRZ, no run."""
    ui.assembly_panel.replay("Close")
    ui.session.set_type("SRZ")
    ui.session.load_cells("design", [])
    assert ui.session.worker.wait_idle(30)
    shared_page.get_by_role("tab", name="Design").click()
    shared_page.get_by_text("0 cells").first.wait_for(timeout=20_000)
    return shared_page


def _shot(page, name: str) -> None:
    SHOTS.mkdir(parents=True, exist_ok=True)
    page.screenshot(path=str(SHOTS / f"{name}.png"))


def _load(ui, page, name: str, cells) -> None:
    ui.session.load_cells(name, cells)
    assert ui.session.worker.wait_idle(60)
    page.get_by_text(f"{len(cells)} cells").first.wait_for(timeout=20_000)
    page.get_by_text("Recipe:").first.wait_for(timeout=30_000)


def _assembly_jobs(ui) -> int:
    return sum(1 for j in ui.jobs.list() if j.kind == "assembly")


def _assemble_button(page):
    return page.get_by_role("button", name="Assemble", exact=True)


def test_a_double_click_on_assemble_starts_one_job(ui, page):
    from studio.ui.view_geometry import centred

    # cube16's run lasts long enough to see the button disabled (a line's takes 0.3 s)
    _load(ui, page, "cube16", centred(service.load_template("cube16")[1], ui.session.bounds))
    page.get_by_role("tab", name="Assemble").click()
    before = _assembly_jobs(ui)
    _assemble_button(page).dblclick()
    assert wait_until(lambda: ui.assembly_panel.job_id is not None, 10)
    # disabled in the page while its job runs, so a third click cannot start one either
    page.wait_for_function(
        "() => [...document.querySelectorAll('button')]"
        ".some(b => b.textContent.trim() === 'Assemble' && b.disabled)",
        timeout=10_000,
    )
    _shot(page, "assemble-disabled-while-running")
    page.get_by_text("filled;").first.wait_for(timeout=240_000)
    time.sleep(1.0)  # a second job would have been submitted by now
    assert _assembly_jobs(ui) == before + 1
    page.wait_for_function(
        "() => [...document.querySelectorAll('button')]"
        ".some(b => b.textContent.trim() === 'Assemble' && !b.disabled)",
        timeout=10_000,
    )


def test_close_and_another_design_clear_the_last_run(ui, page):
    ap = ui.assembly_panel
    _load(ui, page, "line", LINE)
    page.get_by_role("tab", name="Assemble").click()
    _assemble_button(page).click()
    page.get_by_text("filled;").first.wait_for(timeout=240_000)
    assert wait_until(lambda: ap.timeline is not None)
    # the outline of where the piece stands is drawn with the run
    assert "/assembly/goal" in [n.name for n in ap.assembly_view._floor]
    _shot(page, "assemble-done-with-outline")
    page.get_by_role("button", name="Close").click()
    assert wait_until(lambda: ap.view is None and ap.timeline is None and ap.source is None)
    assert ap.assembly_view._floor == []
    assert wait_until(lambda: page.get_by_text("filled;").count() == 0, 10)
    assert ap.time.disabled
    page.get_by_role("button", name="Play").click()  # nothing to play: said so, nothing drawn
    page.get_by_text("Nothing to replay").first.wait_for(timeout=10_000)
    assert ap.view is None

    _assemble_button(page).click()
    page.get_by_text("filled;").first.wait_for(timeout=240_000)
    assert wait_until(lambda: ap.timeline is not None)
    page.get_by_role("tab", name="Design").click()
    page.get_by_label("Template").click()
    page.get_by_role("option", name="stool").click()
    page.get_by_role("button", name="Load template").click()
    assert wait_until(lambda: ui.session.design_name == "stool")
    assert wait_until(lambda: ap.view is None and ap.timeline is None and ap.result is None)
    page.get_by_role("tab", name="Assemble").click()
    assert wait_until(lambda: page.get_by_text("filled;").count() == 0, 10)
    _shot(page, "assemble-cleared-after-new-design")


def _seed_labels(recipe) -> list[str]:
    return sorted(f"{s['order'] + 1} {s['shape']}" for s in service.seed_view(recipe))


def test_a_type_change_shows_one_type_everywhere(ui, page):
    """At every redraw after PER or SRZ was chosen: the panel's recipe is of the chosen type,
    the scene's labels and colours are of the panel's recipe, and no red cell stays under a
    recipe."""
    from studio.ui.scene import seed_colour

    if "chair" not in service.list_templates():
        pytest.skip("the chair template is not in this checkout")
    from studio.ui.view_geometry import centred

    session, scene = ui.session, ui.scene
    _load(ui, page, "chair", centred(service.load_template("chair")[1], session.bounds))
    seen: list[str] = []

    def check(_scene: bool) -> None:
        with session.lock:
            kind = session.type_name
            outcome = session.current_outcome()
            summary = ui.recipe_panel.summary.content
            labels = sorted(text for (text, _), _h in scene._labels.values())
            voxels = scene._nodes.get("/design/voxels")
            colours = {tuple(c) for c in voxels.batched_colors.tolist()} if voxels else set()
            red = scene._nodes.get("/design/problems")
        shown = re.search(r"Recipe: \d+ (\w+) metamodules", summary)
        if shown and shown.group(1) != kind:
            seen.append(f"type {kind} but the panel shows a {shown.group(1)} recipe")
        if outcome is not None and outcome.ok:
            if red is not None:
                seen.append(f"{kind}: red cells under a recipe")
            if _scene and labels and labels != _seed_labels(outcome.recipe):
                seen.append(f"{kind}: the scene's labels {labels} are another recipe's")
            if _scene and labels:
                wanted = {seed_colour(s.order) for s in outcome.recipe.seeds}
                if not colours <= wanted:
                    seen.append(f"{kind}: the scene's colours are another recipe's")

    session.on_change(check)
    try:
        page.get_by_role("tab", name="Recipe").click()
        for kind, wanted in (("PER", "Type cannot build it"), ("SRZ", "Recipe: 10 SRZ")):
            page.get_by_role("combobox", name="Metamodule type").click()
            page.get_by_role("option", name=kind).click()
            page.get_by_text(wanted).first.wait_for(timeout=60_000)
            assert session.worker.wait_idle(60)
            time.sleep(0.5)
            _shot(page, f"type-change-{kind}")
    finally:
        session.listeners.remove(check)
    assert not seen, seen
    assert (
        page.get_by_text("Recipe: 10 SRZ").count() > 0
        and scene._nodes.get("/design/problems") is None
    )


def test_a_refused_file_gets_no_green_toast(ui, page, tmp_path):
    with ui.session.lock:
        ui.session.editor.add([(2, 2, 0), (3, 2, 0)])
    ui.session.edited()
    before = ui.session.editor.cells
    bad = tmp_path / "broken.recipe.json"
    bad.write_text('{"format": "roombots-recipe", "version": 1, "seeds": [{"cells": "oops"}]}')
    page.get_by_role("tab", name="Files").click()
    page.locator(f"#file_upload_{ui.files_panel.up_recipe._impl.uuid}").set_input_files(str(bad))
    page.get_by_text("Recipe refused:").first.wait_for(timeout=20_000)
    time.sleep(1.5)  # the browser ends its own toast within a frame of the last byte
    _shot(page, "refused-upload-toast")
    assert page.get_by_text("File uploaded successfully").count() == 0
    page.get_by_text("Recipe refused: broken.recipe.json").first.wait_for(timeout=10_000)
    assert ui.session.editor.cells == before
    # a good file still gets its green toast
    good = tmp_path / "good.shape.json"
    good.write_text(json.dumps(service.shape_to_json("tiny", [(1, 1, 0)])))
    page.locator(f"#file_upload_{ui.files_panel.up_shape._impl.uuid}").set_input_files(str(good))
    page.get_by_text("File uploaded successfully").first.wait_for(timeout=10_000)
    assert wait_until(lambda: ui.session.editor.cells == {(1, 1, 0)})


def test_a_refused_gait_file_gets_no_green_toast(ui, page, tmp_path):
    bad = tmp_path / "broken.gait.json"
    bad.write_text('{"robot": "PER"}')
    # a good file's green toast of an earlier test closes on its own first
    assert wait_until(lambda: page.get_by_text("File uploaded successfully").count() == 0, 15)
    page.get_by_role("tab", name="Gait").click()
    page.locator(f"#file_upload_{ui.gait_panel.upload._impl.uuid}").set_input_files(str(bad))
    page.get_by_text("Gait file refused:").first.wait_for(timeout=20_000)
    time.sleep(1.5)
    assert page.get_by_text("File uploaded successfully").count() == 0
    page.get_by_text("not a gait file").first.wait_for(timeout=10_000)


def test_the_library_keeps_the_type_and_a_recipe_file_its_name(ui, page):
    session = ui.session
    page.get_by_role("tab", name="Recipe").click()
    page.get_by_role("combobox", name="Metamodule type").click()
    page.get_by_role("option", name="SRS").click()
    assert wait_until(lambda: session.type_name == "SRS")
    _load(ui, page, "bench", LINE)
    assert session.current_outcome().type_name == "SRS"
    page.get_by_role("tab", name="Library").click()
    page.get_by_role("textbox", name="Name", exact=True).fill("my srs bench")  # its label
    page.get_by_role("button", name="Save design").click()
    page.get_by_text("Saved my srs bench").first.wait_for(timeout=10_000)
    session.set_type("SRZ")
    session.load_cells("design", [])
    assert session.worker.wait_idle(30)
    page.get_by_role("button", name="Open").click()
    page.get_by_text("Opened my srs bench").first.wait_for(timeout=10_000)
    assert wait_until(lambda: session.type_name == "SRS" and session.editor.count == 4)
    assert session.worker.wait_idle(30)
    page.get_by_text("Recipe: 1 SRS").first.wait_for(timeout=30_000)
    assert page.get_by_text("Recipe: 1 SRS").first.inner_text() == "Recipe: 1 SRS metamodule"
    page.get_by_role("tab", name="Recipe").click()
    assert page.get_by_role("combobox", name="Metamodule type").input_value() == "SRS"

    page.get_by_role("tab", name="Files").click()
    with page.expect_download(timeout=20_000) as got:  # one click: no toast link to click
        page.get_by_role("button", name="Download recipe").click()
    download = got.value
    assert download.suggested_filename == "my srs bench.recipe.json"
    doc = json.loads(Path(download.path()).read_text())
    assert doc["name"] == "my srs bench" and doc["type"] == "SRS"
    _shot(page, "library-srs-reopened")


def test_api_docs_work_offline(browser, tmp_path):
    """/docs draws the API with every request outside this machine refused."""
    from studio.core.job_kinds import register_default_kinds
    from studio.core.jobs import JobManager
    from studio.web.server import start_api

    jobs = register_default_kinds(JobManager(max_running=1))
    api = start_api(Library(tmp_path / "api.sqlite3"), jobs, port=0)
    pg = browser.new_page(viewport={"width": 1280, "height": 800})
    outside: list[str] = []

    def only_local(route) -> None:
        url = route.request.url
        if url.startswith(f"http://127.0.0.1:{api.port}/"):
            route.continue_()
        else:
            outside.append(url)
            route.abort()

    try:
        pg.route("**/*", only_local)
        pg.goto(f"http://127.0.0.1:{api.port}/docs")
        pg.locator(".swagger-ui .info .title").get_by_text("Roombots Studio API").wait_for(
            timeout=30_000
        )
        pg.locator(".opblock").first.wait_for(timeout=10_000)
        _shot(pg, "api-docs-offline")
        assert not outside, outside
    finally:
        pg.close()
        api.stop()
        jobs.shutdown()


def test_a_mujoco_assembly_moves_on_the_floor_while_it_computes(ui, page):
    """cube16 with the default strategy: the parts stand on the floor from the header on
    (before the physics samples), move while the run is computed (two reads of the scene
    graph, two screenshots) and build it."""
    import numpy as np

    from studio.core.job_kinds import mujoco_world_available

    if not mujoco_world_available():
        pytest.skip("sim's MuJoCo assembly world is not in this checkout")
    from studio.ui.view_geometry import centred

    ap = ui.assembly_panel
    _load(ui, page, "cube16", centred(service.load_template("cube16")[1], ui.session.bounds))
    page.get_by_role("tab", name="Assemble").click()
    page.get_by_role("combobox", name="World").click()
    page.get_by_role("option", name="mujoco").click()
    assert wait_until(lambda: ap.world.value == "mujoco")
    try:
        pressed = time.monotonic()
        _assemble_button(page).click()
        assert wait_until(lambda: ap.job_id is not None and ap.view is not None, 30)
        job = ui.jobs.get(ap.job_id)
        first = np.array(ap.view.handle.batched_positions, dtype=float)
        # the parts of each metamodule on its start cells: on the floor, not one blob
        assert first[:, 2].min() > 0.3 and np.ptp(first, axis=0).max() > 1.5, first
        assert wait_until(lambda: ap.streamed > 10 or job.state != "running", 120)
        a = np.array(ap.view.handle.batched_positions, dtype=float)
        first_frame_s = time.monotonic() - pressed
        page.screenshot(path=str(SHOTS / "mujoco-while-computing-1.png"))
        later: list[np.ndarray] = []

        counting = re.search(r"Assembling: .* \(\d+ s", ap.message.content)

        def moved() -> bool:
            pos = np.array(ap.view.handle.batched_positions, dtype=float)
            if job.state == "running" and np.abs(pos - a).max() > 0.05:
                later.append(pos)
            return bool(later) or job.state != "running"

        assert wait_until(moved, 30)
        page.screenshot(path=str(SHOTS / "mujoco-while-computing-2.png"))
        page.get_by_text("filled;").first.wait_for(timeout=300_000)
    finally:
        ap.world.value = "lattice"
    assert counting, "the message did not count the seconds since Assemble"
    assert "s from Assemble to this result." in ap.message.content
    assert later, f"the parts did not move while the run was computed ({ap.streamed} frames)"
    assert ap.frames_while_computing > 0 and ap.latest_while_computing > 0
    assert later[0][:, 2].min() > 0.2, "a part sank below the floor"
    assert "mujoco world" in page.get_by_text("filled;").first.inner_text()
    # the default strategy (the project's best) builds cube16 in MuJoCo; greedy dead-locked
    assert job.result["strategy"] == "reserve" and job.result["success"], job.result.get("deadlock")
    print(f"10 frames streamed {first_frame_s:.1f} s after Assemble was pressed")


def test_the_tab_bar_is_one_row(ui, page):
    tops = page.get_by_role("tab").evaluate_all("tabs => tabs.map(t => t.offsetTop)")
    names = page.get_by_role("tab").all_inner_texts()
    assert "Library" in names and len(set(tops)) == 1, dict(zip(names, tops, strict=True))
    # and the last tab is whole inside the bar, not cut off
    inside = page.get_by_role("tablist").evaluate(
        "l => { const r = l.getBoundingClientRect(), t = [...l.querySelectorAll('[role=tab]')]"
        ".at(-1).getBoundingClientRect(); return t.right <= r.right + 0.5 && t.left >= r.left; }"
    )
    assert inside, "the last tab is cut off"
    _shot(page, "tab-bar")


def test_the_files_tab_downloads_the_mesh_and_the_build_plan(ui, page):
    import io

    import jsonschema
    import numpy as np
    import trimesh

    from planner.io.plan_format import replay_plan
    from planner.io.templates import load_template
    from studio.core.palette import seed_colour

    _load(ui, page, "cube16", load_template("cube16")[1])
    recipe = ui.session.recipe_document()
    assert recipe is not None
    page.get_by_role("tab", name="Files").click()
    with page.expect_download(timeout=30_000) as got:
        page.get_by_role("button", name="Download mesh (GLB)").click()
    assert got.value.suggested_filename == "cube16.glb"
    scene = trimesh.load_scene(io.BytesIO(Path(got.value.path()).read_bytes()), file_type="glb")
    (geo,) = scene.geometry.values()
    colours = {tuple(int(v) for v in c[:3]) for c in np.asarray(geo.visual.vertex_colors)}
    assert {seed_colour(s["order"]) for s in recipe["seeds"]} <= colours
    assert trimesh.Trimesh(geo.vertices, geo.faces).is_watertight
    page.get_by_text("Exported cube16.glb").first.wait_for(timeout=10_000)
    with page.expect_download(timeout=60_000) as got:
        page.get_by_role("button", name="Download build plan (JSON)").click()
    plan = json.loads(Path(got.value.path()).read_text())
    schema = Path(__file__).resolve().parents[3] / "planner" / "io" / "schemas"
    jsonschema.validate(plan, json.loads((schema / "plan.schema.json").read_text()))
    assert replay_plan(plan) == sorted(c for s in recipe["seeds"] for c in s["cells"])
    _shot(page, "files-export")


SEEN_TEXT = """
window.__seen = [];
new MutationObserver(() => {
  const t = document.body.innerText;
  for (const line of t.split("\\n")) {
    if (line.includes("approach maps searched") && !window.__seen.includes(line)) {
      window.__seen.push(line);
    }
  }
}).observe(document.body, { childList: true, subtree: true, characterData: true });
"""


def test_a_cold_first_assembly_shows_its_progress_and_the_time_left(
    ui, page, tmp_path, monkeypatch
):
    """With no approach map on disk the build order's search is most of the wait: the page says
    how many maps are searched and about how long is left while it runs, and the result counts
    the seconds from Assemble, the search included."""
    monkeypatch.setenv("ROOMBOTS_CACHE", str(tmp_path / "cold-cache"))  # the job's child reads it
    # cells no other test assembles, so no map of them is in this process's memory either
    cells = [(i, 3, 0) for i in range(3, 11)] + [(3, 3, 1), (3, 3, 2), (3, 3, 3), (3, 3, 4)]
    _load(ui, page, "cold", cells)
    page.get_by_text("Recipe: 3").first.wait_for(timeout=30_000)
    page.evaluate(SEEN_TEXT)
    page.get_by_role("tab", name="Assemble").click()
    pressed = time.monotonic()
    _assemble_button(page).click()
    page.get_by_text("filled;").first.wait_for(timeout=300_000)
    waited = time.monotonic() - pressed
    seen = page.evaluate("() => window.__seen")
    assert any(re.search(r"approach maps searched in \d+ s, about \d+ s left", s) for s in seen)
    text = page.get_by_text("filled;").first.inner_text()
    shown = float(re.search(r"; ([\d.]+) s from Assemble to this result", text).group(1))
    assert 0.5 * waited <= shown <= waited + 1.0, (shown, waited)
    _shot(page, "cold-assembly-result")
