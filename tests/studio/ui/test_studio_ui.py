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
from studio.ui.view_geometry import centred

pytestmark = pytest.mark.usefixtures("cloud_tables")


@pytest.fixture(scope="module")
def ui(tmp_path_factory):
    from studio.core.job_kinds import register_default_kinds
    from studio.core.jobs import JobManager
    from studio.ui.app import StudioUI

    jobs = register_default_kinds(JobManager(max_running=1))
    lib = Library(tmp_path_factory.mktemp("lib") / "designs.sqlite3")
    # a solve limit above the studio's 5 s: on a loaded test machine the chair's solve can
    # take longer, and a timeout is not what these tests are about
    app = StudioUI(
        port=random.randint(40001, 60000),
        library=lib,
        jobs=jobs,
        environment=False,
        recipe_time_limit_s=30.0,
    )
    yield app
    app.close()
    jobs.shutdown()


def _settle(ui) -> None:
    assert ui.session.worker.wait_idle(60)
    time.sleep(0.05)


def test_clicks_box_and_symmetry(ui):
    ui.design_panel.history("Clear")
    dp = ui.design_panel
    dp.tool.value = "Voxel"
    hit = dp.click((5.5, 5.5, 10.0), (0, 0, -1), remove=False)
    assert hit is not None and ui.session.editor.cells == {(5, 5, 0)}
    dp.click((5.5, 5.5, 10.0), (0, 0, -1), remove=False)  # on top of it
    assert ui.session.editor.cells == {(5, 5, 0), (5, 5, 1)}
    dp.click((5.5, 5.5, 10.0), (0, 0, -1), remove=True)
    assert ui.session.editor.cells == {(5, 5, 0)}
    dp.tool.value = "Box"
    dp.click((2.5, 2.5, 10.0), (0, 0, -1), remove=False)  # first corner: floor (2, 2)
    assert dp.anchor == (2, 2, 0)
    dp.click((3.5, 4.5, 10.0), (0, 0, -1), remove=False)
    assert {
        (2, 2, 0),
        (3, 4, 0),
        (2, 3, 0),
    } <= ui.session.editor.cells and ui.session.editor.count == 7
    dp.tool.value = "Voxel"
    dp.symmetry.value = "Mirror x (even)"
    dp.plane.value = 10
    dp.click((8.5, 1.5, 10.0), (0, 0, -1), remove=False)
    assert (8, 1, 0) in ui.session.editor.cells and (11, 1, 0) in ui.session.editor.cells
    dp.symmetry.value = "Off"
    assert ui.session.editor.symmetry is None
    ui.session.editor.set_symmetry(Symmetry(0, 10))
    ui.session.editor.set_symmetry(None)


@pytest.mark.slow
def test_live_recipe_and_problems(ui):
    ui.session.load_cells("chair", centred(service.load_template("chair")[1], ui.session.bounds))
    _settle(ui)
    assert ui.session.recipe_is_current() and ui.session.outcome.ok
    assert "Recipe: 10" in ui.status.content
    assert "| 1 |" in ui.recipe_panel.seeds.content
    # one cell too many: a count problem, in words, with cells to highlight
    x = ui.session.bounds.nx // 2
    with ui.session.lock:
        ui.session.editor.add([(x, 1, 0)])
    ui.session.edited()
    _settle(ui)
    assert not ui.session.outcome.ok and ui.session.outcome.error["code"] == "count"
    assert "Cell count" in ui.status.content and "highlighted" in ui.status.content
    assert ui.session.outcome.error["cells"]
    ui.design_panel.history("Undo")
    _settle(ui)
    assert ui.session.outcome.ok
    ui.recipe_panel.type.value = "PER"  # PER cannot build the chair
    _settle(ui)
    assert ui.session.type_name == "PER" and ui.session.outcome.error["code"] == "type"
    assert "Types that can build it" in ui.status.content
    ui.recipe_panel.type.value = "SRZ"
    _settle(ui)
    assert ui.session.outcome.ok


def test_recipe_upload_roundtrip_and_refusal(ui):
    ui.session.load_cells("chair", centred(service.load_template("chair")[1], ui.session.bounds))
    _settle(ui)
    doc = ui.session.outcome.recipe_json
    cells = ui.session.editor.cells
    fp = ui.files_panel
    assert not fp.upload_recipe(b'{"format": "roombots-recipe", "version": 1}')
    assert "refused" in fp.message.content and ui.session.editor.cells == cells
    bad = json.loads(json.dumps(doc))
    bad["seeds"][3]["cells"][0] = [99, 99, 99]
    assert not fp.upload_recipe(json.dumps(bad).encode())
    assert "seeds[3]" in fp.message.content and ui.session.editor.cells == cells
    ui.design_panel.history("Clear")
    assert fp.upload_recipe(json.dumps(doc).encode())
    assert ui.session.editor.cells == cells and ui.session.imported_recipe
    assert "from file" in ui.status.content
    assert not fp.upload_shape(b"not json")
    assert fp.upload_shape(json.dumps(service.shape_to_json("tiny", [(1, 1, 0)])).encode())
    assert ui.session.editor.cells == {(1, 1, 0)}


def test_library_panel_save_open_rename_delete(ui):
    lp = ui.library_panel
    ui.session.load_cells("stool", centred(service.load_template("stool")[1], ui.session.bounds))
    _settle(ui)
    assert lp.save_current("my stool")
    design = ui.library.find("my stool")
    assert design is not None and design.recipe is not None
    lp.px.value, lp.py.value = 3, 4
    lp.add_selected_place()
    assert ui.library.get(design.id).places == [{"x": 3, "y": 4, "rot_deg": 0}]
    ui.design_panel.history("Clear")
    lp.act("Open")
    assert ui.session.editor.count == len(design.cells)
    lp.name.value = "stool 2"
    lp.act("Rename")
    assert ui.library.get(design.id).name == "stool 2"
    lp.act("Delete")
    assert ui.library.find("stool 2") is None
    assert not lp.save_current("")  # refused, nothing saved
    assert ui.library.list() == []


@pytest.mark.slow
def test_assembly_replay_matches_trace(ui):
    if not service.feature_status()["assembly"]:
        pytest.skip("planner.worlds.assemble is not in this checkout yet")
    ui.session.load_cells("cube16", centred(service.load_template("cube16")[1], ui.session.bounds))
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
    assert len(ap.assembly_view.trace_nodes) == len(moved) > 0
    quads = sum(len(np.asarray(n.vertices)) // 4 for n in ap.assembly_view.trace_nodes)
    assert 0 < quads <= sum(len(t) - 1 for t in moved)
    # Play, Pause, Play ... quickly: one loop plays on (a paused loop still asleep exits)
    ap.speed.value = "1x"
    for which in ("Play", "Pause", "Play", "Pause", "Play"):
        ap.replay(which)
    time.sleep(0.2)
    assert ap.player.playing and ap.player.live_loops == 1
    ap.replay("Close")
    assert ap.view is None and ap.player.live_loops == 0
    assert tuple(ui.server.initial_camera.look_at) == pytest.approx(ui.scene.design_view.look_at)


def test_mujoco_world_streams_frames(ui):
    from studio.core.job_kinds import mujoco_world_available
    from studio.playback.pose_stream import SampledFrames

    if not mujoco_world_available():
        pytest.skip("sim's MuJoCo assembly world is not in this checkout")
    cells = [(8, 8, 0), (9, 8, 0), (10, 8, 0), (11, 8, 0)]
    ui.session.load_cells("line", cells)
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
    ap.replay("Close")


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
    assert len(gp.history) == 2
    assert gp.ensure_frames()
    f = gp.frames
    assert f.pos.shape[1] == 8 and np.isfinite(f.pos).all() and len(f.times) > 10
    assert not gp.load_file(b'{"robot": "PER"}')
    assert "refused" in gp.message.content


def _poses_pushed(gp, seconds: float) -> int:
    """Pose updates of the gait panel's robot during the next ``seconds``."""
    view = gp.view
    before = view.updates
    time.sleep(seconds)
    return view.updates - before


def test_gait_stop_play_stop_play_leaves_one_loop(ui):
    gp = ui.gait_panel
    if gp.record is None:
        pytest.skip("needs the gait of test_gait_job_and_playback")
    try:
        gp.start_playback()
        time.sleep(0.2)
        one_loop = _poses_pushed(gp, 1.0)
        for _ in range(2):
            gp.stop_playback()
            gp.start_playback()
        time.sleep(0.2)
        assert gp.player.playing and gp.player.live_loops == 1
        # as many poses a second as one loop pushes (two loops would push twice as many)
        assert 0 < _poses_pushed(gp, 1.0) <= 1.4 * one_loop
    finally:
        gp.stop_playback()
    assert gp.player.live_loops == 0 and gp.view is None and not gp.player.playing


def test_parts_view_counts_new_poses(ui):
    from studio.playback.poses import metamodule_kinds
    from studio.ui.metamodules import PartsView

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
