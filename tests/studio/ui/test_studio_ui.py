"""The studio's UI session without a browser: a real viser server driven through its panels."""

from __future__ import annotations

import json
import random
import time

import numpy as np
import pytest

from studio.core import service
from studio.core.editor import Symmetry
from studio.core.library import Library
from studio.ui.design_panel import centred

pytestmark = pytest.mark.usefixtures("cloud_tables")


@pytest.fixture(scope="module")
def ui(tmp_path_factory):
    from studio.core.job_kinds import register_default_kinds
    from studio.core.jobs import JobManager
    from studio.ui.app import StudioUI

    jobs = register_default_kinds(JobManager(max_running=1))
    lib = Library(tmp_path_factory.mktemp("lib") / "designs.sqlite3")
    app = StudioUI(port=random.randint(40001, 60000), library=lib, jobs=jobs, environment=False)
    yield app
    app.close()
    jobs.shutdown()


def _settle(ui) -> None:
    assert ui.worker.wait_idle(60)
    time.sleep(0.05)


def test_clicks_box_and_symmetry(ui):
    ui.design_panel._history("Clear")
    dp = ui.design_panel
    dp.tool.value = "Voxel"
    hit = dp.click((5.5, 5.5, 10.0), (0, 0, -1), remove=False)
    assert hit is not None and ui.editor.cells == {(5, 5, 0)}
    dp.click((5.5, 5.5, 10.0), (0, 0, -1), remove=False)  # on top of it
    assert ui.editor.cells == {(5, 5, 0), (5, 5, 1)}
    dp.click((5.5, 5.5, 10.0), (0, 0, -1), remove=True)
    assert ui.editor.cells == {(5, 5, 0)}
    dp.tool.value = "Box"
    dp.click((2.5, 2.5, 10.0), (0, 0, -1), remove=False)  # first corner: floor (2, 2)
    assert dp.anchor == (2, 2, 0)
    dp.click((3.5, 4.5, 10.0), (0, 0, -1), remove=False)
    assert {(2, 2, 0), (3, 4, 0), (2, 3, 0)} <= ui.editor.cells and ui.editor.count == 7
    dp.tool.value = "Voxel"
    dp.symmetry.value = "Mirror x (even)"
    dp.plane.value = 10
    dp.click((8.5, 1.5, 10.0), (0, 0, -1), remove=False)
    assert (8, 1, 0) in ui.editor.cells and (11, 1, 0) in ui.editor.cells
    dp.symmetry.value = "Off"
    assert ui.editor.symmetry is None
    ui.editor.set_symmetry(Symmetry(0, 10))
    ui.editor.set_symmetry(None)


@pytest.mark.slow
def test_live_recipe_and_problems(ui):
    ui.load_cells("chair", centred(service.load_template("chair")[1], ui.bounds))
    _settle(ui)
    assert ui.recipe_is_current() and ui.outcome.ok
    assert "Recipe: 10" in ui.status.content
    assert "| 1 |" in ui.recipe_panel.seeds.content
    # one cell too many: a count problem, in words, with cells to highlight
    x = ui.bounds.nx // 2
    with ui.lock:
        ui.editor.add([(x, 1, 0)])
    ui.edited()
    _settle(ui)
    assert not ui.outcome.ok and ui.outcome.error["code"] == "count"
    assert "Cell count" in ui.status.content and "highlighted" in ui.status.content
    assert ui.outcome.error["cells"]
    ui.design_panel._history("Undo")
    _settle(ui)
    assert ui.outcome.ok
    ui.recipe_panel.type.value = "PER"  # PER cannot build the chair
    _settle(ui)
    assert ui.type_name == "PER" and ui.outcome.error["code"] == "type"
    assert "Types that can build it" in ui.status.content
    ui.recipe_panel.type.value = "SRZ"
    _settle(ui)
    assert ui.outcome.ok


def test_recipe_upload_roundtrip_and_refusal(ui):
    ui.load_cells("chair", centred(service.load_template("chair")[1], ui.bounds))
    _settle(ui)
    doc = ui.outcome.recipe_json
    cells = ui.editor.cells
    fp = ui.files_panel
    assert not fp.upload_recipe(b'{"format": "roombots-recipe", "version": 1}')
    assert "refused" in fp.message.content and ui.editor.cells == cells
    bad = json.loads(json.dumps(doc))
    bad["seeds"][3]["cells"][0] = [99, 99, 99]
    assert not fp.upload_recipe(json.dumps(bad).encode())
    assert "seeds[3]" in fp.message.content and ui.editor.cells == cells
    ui.design_panel._history("Clear")
    assert fp.upload_recipe(json.dumps(doc).encode())
    assert ui.editor.cells == cells and ui.imported_recipe
    assert "from file" in ui.status.content
    assert not fp.upload_shape(b"not json")
    assert fp.upload_shape(json.dumps(service.shape_to_json("tiny", [(1, 1, 0)])).encode())
    assert ui.editor.cells == {(1, 1, 0)}


def test_library_panel_save_open_rename_delete(ui):
    lp = ui.library_panel
    ui.load_cells("stool", centred(service.load_template("stool")[1], ui.bounds))
    _settle(ui)
    assert lp.save_current("my stool")
    design = ui.library.find("my stool")
    assert design is not None and design.recipe is not None
    lp.px.value, lp.py.value = 3, 4
    lp._add_place()
    assert ui.library.get(design.id).places == [{"x": 3, "y": 4, "rot_deg": 0}]
    ui.design_panel._history("Clear")
    lp._action("Open")
    assert ui.editor.count == len(design.cells)
    lp.name.value = "stool 2"
    lp._action("Rename")
    assert ui.library.get(design.id).name == "stool 2"
    lp._action("Delete")
    assert ui.library.find("stool 2") is None
    assert not lp.save_current("")  # refused, nothing saved
    assert ui.library.list() == []


@pytest.mark.slow
def test_assembly_replay_matches_trace(ui):
    if not service.feature_status()["assembly"]:
        pytest.skip("planner.worlds.assemble is not in this checkout yet")
    ui.load_cells("cube16", centred(service.load_template("cube16")[1], ui.bounds))
    _settle(ui)
    ap = ui.assembly_panel
    ap.start()
    job = ui.jobs.wait(ap.job_id, 120)
    assert job.state == "done", job.error
    end = time.monotonic() + 30
    while ap.timeline is None and time.monotonic() < end:
        time.sleep(0.05)
    tl = ap.timeline
    assert tl is not None and tl.n == len(job.result["starts"])
    assert f"{job.result['moves_total']} moves" in ap.message.content
    # the replayed cube centres land on the recorded cells at the end of every transition
    moves = [r for r in job.result["trace"] if not r["collided"]]  # a collision moves nothing
    for rec in moves[:: max(1, len(moves) // 20)]:
        _, pos = tl.poses(rec["t_end"])
        got = np.rint(pos[rec["metamodule"], ::2] - 0.5).astype(int).tolist()
        assert got == rec["cells_after"]
    # the poses streamed while the run was computed are the final timeline's
    assert ap.streamed == len(job.result["trace"])
    assert ap.frames_while_computing > 0 and ap.latest_while_computing > 0
    for t in np.linspace(0.0, tl.duration, 7):
        pos, _ = ap.source.frame(t)
        np.testing.assert_allclose(pos.reshape(-1, 8, 3), tl.poses(t)[1], atol=1e-9)
    # a ribbon per moving metamodule, its trace's straight runs merged: fewer quads than steps
    moved = [t for t in tl.foot_traces() if len(t) > 1]
    assert len(ap._trace_nodes) == len(moved) > 0
    quads = sum(len(np.asarray(n.vertices)) // 4 for n in ap._trace_nodes)
    assert 0 < quads <= sum(len(t) - 1 for t in moved)
    ap._replay("Close")
    assert ap.view is None
    assert tuple(ui.server.initial_camera.look_at) == pytest.approx(ui.design_camera[1])


def test_ribbon_follows_the_path():
    from studio.ui.assembly_panel import ribbon

    pts = np.array([[0, 0, 0], [3, 0, 0], [3, 2, 0], [3, 2, 1]], dtype=float)
    verts, faces = ribbon(pts, 0.4)
    assert verts.shape == (12, 3) and faces.shape == (6, 3) and faces.max() == 11
    quads = verts.reshape(3, 4, 3)
    for (a, b), q in zip(zip(pts[:-1], pts[1:], strict=True), quads, strict=True):
        d = (b - a) / np.linalg.norm(b - a)
        # the quad's two ends are centred on the segment's ends pushed out by half the width
        np.testing.assert_allclose((q[0] + q[1]) / 2, a - 0.2 * d, atol=1e-6)
        np.testing.assert_allclose((q[2] + q[3]) / 2, b + 0.2 * d, atol=1e-6)
        assert np.linalg.norm(q[1] - q[0]) == pytest.approx(0.4)
        assert abs(np.dot(q[1] - q[0], d)) < 1e-6
    # floor segments lie flat; the upright one faces x (spans y)
    assert np.ptp(quads[0][:, 2]) < 1e-6 and np.ptp(quads[1][:, 2]) < 1e-6
    assert np.ptp(quads[2][:, 1]) > 0.39 and np.ptp(quads[2][:, 0]) < 1e-6
    # both triangles of a quad cover it: each face's vertices are one quad's
    assert all(len({int(v) // 4 for v in f}) == 1 for f in faces)


def test_merged_path_and_framing():
    from studio.ui.assembly_panel import framing, merged_path

    pts = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0], [2, 2, 0], [1, 2, 0], [2, 2, 0]])
    got = merged_path(pts.astype(float))
    # corners, the step back and both ends stay; the points inside straight runs go
    assert got.tolist() == [[0, 0, 0], [2, 0, 0], [2, 2, 0], [1, 2, 0], [2, 2, 0]]
    # every point of the polyline lies on a merged segment
    for p in pts:
        d = [
            np.linalg.norm(np.cross(b - a, p - a)) + max(0, np.dot(p - a, p - b))
            for a, b in zip(got[:-1], got[1:], strict=True)
        ]
        assert min(d) < 1e-9
    lo, hi = np.array([-3.0, 2.0, 0.0]), np.array([17.0, 12.0, 3.0])
    pos, at = framing(lo, hi)
    assert at[:2] == pytest.approx([7.0, 7.0])
    # through a 75 degree (vertical, viser's default) camera on a canvas 0.9 as wide as high,
    # the floor's corners are all in the picture, and not all of them well inside it (the floor fills the view)
    f = at - pos
    f /= np.linalg.norm(f)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    t = np.tan(np.radians(37.5))
    ndc = []
    for x in (lo[0], hi[0]):
        for y in (lo[1], hi[1]):
            v = np.array([x, y, 0.0]) - pos
            ndc.append((abs(v @ r / (v @ f) / (0.9 * t)), abs(v @ u / (v @ f) / t)))
    assert np.max(ndc) <= 1.0 + 1e-9
    assert np.max(ndc) > 0.95


def test_mujoco_world_streams_frames(ui):
    from studio.core.job_kinds import mujoco_world_available
    from studio.playback.pose_stream import SampledFrames

    if not mujoco_world_available():
        pytest.skip("sim's MuJoCo assembly world is not in this checkout")
    cells = [(8, 8, 0), (9, 8, 0), (10, 8, 0), (11, 8, 0)]
    ui.load_cells("line", cells)
    _settle(ui)
    ap = ui.assembly_panel
    ap.world.value, ap.strategy.value = "mujoco", "reserve"
    try:
        ap.start()
        job = ui.jobs.wait(ap.job_id, 300)
    finally:
        ap.world.value = "lattice"
    assert job.state == "done", job.error
    end = time.monotonic() + 30
    while ap.timeline is None and time.monotonic() < end:
        time.sleep(0.05)
    assert isinstance(ap.source, SampledFrames) and ap.streamed == len(ap.source.times) > 10
    assert "mujoco world" in ap.message.content
    if job.result["success"]:  # the last frame's cubes stand on the recipe's cells
        pos, _ = ap.source.frame(ap.source.duration)
        got = {tuple(c) for c in np.floor(pos[::2]).astype(int).tolist()}
        assert got == set(cells)
    ap._replay("Close")


@pytest.mark.slow
def test_gait_job_and_playback(ui):
    gp = ui.gait_panel
    gp.particles.value, gp.iterations.value = 4, 2
    gp.setting.value = "oscillation"
    gp.start()
    job = ui.jobs.wait(gp.job_id, 180)
    assert job.state == "done", job.error
    end = time.monotonic() + 10
    while gp.record is None and time.monotonic() < end:
        time.sleep(0.05)
    assert gp.record is not None and "validated" in gp.message.content
    assert len(gp._history) == 2
    assert gp._ensure_frames()
    f = gp.frames
    assert f.pos.shape[1] == 8 and np.isfinite(f.pos).all() and len(f.times) > 10
    assert not gp.load_file(b'{"robot": "PER"}')
    assert "refused" in gp.message.content


def test_parts_view_counts_new_poses(ui):
    from studio.ui.metamodules import PartsView, metamodule_kinds

    view = PartsView(ui.server, "/test/parts", metamodule_kinds(2), material="toon3")
    try:
        pos = np.arange(48, dtype=float).reshape(16, 3)
        wxyz = np.tile([1.0, 0.0, 0.0, 0.0], (16, 1))
        view.update(pos, wxyz)
        view.update(pos.copy(), wxyz.copy())  # the same pose again: viser sends nothing
        assert (view.updates, view.changed) == (2, 1)
        moved = pos.copy()
        moved[3, 2] += 0.5
        view.update(moved, wxyz)
        turned = wxyz.copy()
        turned[5] = [0.0, 1.0, 0.0, 0.0]
        view.update(moved, turned)
        assert (view.updates, view.changed) == (4, 3)
        np.testing.assert_allclose(np.asarray(view.handle.batched_positions), moved)
    finally:
        view.remove()
