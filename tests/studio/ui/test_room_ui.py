"""The Room tab without a browser: a real viser server, a real SQLite library, driven through the
panel as its widgets and clicks drive it."""

from __future__ import annotations

import copy
import random
import time

import numpy as np
import pytest

from studio.core import room_layout as layout
from studio.core.library import Library
from studio.ui.room_geometry import box_edges, floor_cell, ray_hits, top_view

pytestmark = pytest.mark.usefixtures("cloud_tables")

ROOM = {
    "format": "roombots-room",
    "version": 1,
    "name": "two cubes",
    "type": "SRZ",
    "floor": {"min": [0, 0], "max": [16, 18]},
    "walls": [{"min": [-1, 18, 0], "max": [16, 18, 5]}],
    "obstacles": [{"min": [15, 16, 0], "max": [15, 17, 3]}],
    "storage": {"min": [0, 0], "max": [16, 9]},
    "pieces": [],
}
DOWN = (0.0, 0.0, -1.0)


def above(i: int, j: int) -> tuple[float, float, float]:
    """A ray origin over the middle of floor cell (i, j)."""
    return (i + 0.5, j + 0.5, 20.0)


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


@pytest.fixture()
def panel(ui):
    rp = ui.room_panel
    rp.look("Close")
    assert rp.apply(copy.deepcopy(ROOM))
    rp.look("3D")
    return rp


def test_geometry_of_clicks_and_cameras():
    assert floor_cell(above(3, 4), DOWN) == (3, 4)
    assert floor_cell((0.0, 0.0, 5.0), (1.0, 1.0, 0.0)) is None  # along the floor
    assert floor_cell((0.0, 0.0, 5.0), (0.0, 0.0, 1.0)) is None  # up
    cells = [(3, 4, 0), (3, 4, 1), (9, 9, 0)]
    assert (ray_hits(above(3, 4), DOWN, cells) or (None,))[0] == 1  # the top one first
    side = ray_hits((0.5, 4.5, 0.5), (1.0, 0.0, 0.0), cells)  # from the side
    assert side is not None and side == (0, 2.5)
    assert ray_hits(above(5, 5), DOWN, cells) is None
    edges = box_edges([(2, 3, 0), (5, 4, 1)], pad=0.0)
    assert edges.shape == (12, 2, 3)
    assert edges.min(axis=(0, 1)).tolist() == [2, 3, 0] and edges.max(axis=(0, 1)).tolist() == [
        6,
        5,
        2,
    ]
    assert all(np.count_nonzero(e[0] != e[1]) == 1 for e in edges)  # each along one axis
    pose = top_view((0, 0, 16, 18))
    assert pose.look_at == (8.0, 9.0, 0.0) and pose.position[2] > 10
    assert abs(pose.position[0] - 8.0) < 1e-9 and abs(pose.position[1] - 9.0) < 0.1


def test_place_select_rotate_move_delete_by_clicks(ui, panel):
    ui.session.load_cells("probe", [(1, 1, 0), (2, 1, 0), (3, 1, 0), (4, 1, 0)])
    design_before = set(ui.session.editor.cells)
    panel.design.value = "template: cube16"
    panel.click_mode.value = "Place"
    panel.click(above(2, 12), DOWN)
    panel.click(above(9, 12), DOWN)
    assert layout.piece_names(panel.doc) == ["cube16", "cube16 2"]
    assert [p["at"] for p in panel.doc["pieces"]] == [[2, 12], [9, 12]]
    assert {(2, 12, 0), (5, 13, 1)} <= set(panel.room.pieces[0].cells)
    assert ui.session.editor.cells == design_before  # the design is not edited by room clicks
    assert not ui.scene.editing and panel.view.is_open
    panel.click_mode.value = "Select"
    panel.click(above(3, 13), DOWN)
    assert panel.selected == "cube16" and panel.piece.value == "cube16"
    panel.act("Rotate 90°")
    assert panel.doc["pieces"][0]["yaw"] == 90
    assert (2, 12, 0) in panel.room.pieces[0].cells and (3, 15, 1) in panel.room.pieces[0].cells
    panel.click_mode.value = "Move"
    panel.click(above(1, 11), DOWN)
    assert panel.doc["pieces"][0]["at"] == [1, 11]
    panel.act("Delete")
    assert layout.piece_names(panel.doc) == ["cube16 2"] and panel.selected is None
    panel.look("Close")
    assert ui.scene.editing and not panel.view.is_open


def test_refused_edits_change_nothing_and_mark_the_cells(panel):
    panel.design.value = "template: cube16"
    panel.click_mode.value = "Place"
    panel.click(above(2, 12), DOWN)
    before = copy.deepcopy(panel.doc)
    panel.click(above(4, 12), DOWN)  # on the first cube
    assert panel.doc == before
    assert "Refused" in panel.message.content and "overlaps 'cube16'" in panel.message.content
    assert panel.view._marks, "the overlapping cells are not marked"
    panel.click(above(3, 3), DOWN)  # in the storage area
    assert panel.doc == before and "storage" in panel.message.content
    panel.click(above(40, 40), DOWN)  # off the floor
    assert panel.doc == before and "off the floor" in panel.message.content


def test_current_design_as_a_piece(ui, panel):
    ui.session.load_cells("bar", [(i, j, k) for i in range(4) for j in range(2) for k in range(2)])
    assert ui.session.worker.wait_idle(60)
    design_before = set(ui.session.editor.cells)
    panel.design.value = layout.CURRENT
    panel.click_mode.value = "Place"
    panel.click(above(9, 12), DOWN)
    assert layout.piece_names(panel.doc) == ["bar"], panel.message.content
    assert len(panel.room.pieces[0].cells) == 16
    assert ui.session.editor.cells == design_before


def test_save_and_load_rooms_in_the_library(ui, panel):
    panel.design.value = "template: cube16"
    panel.place("template: cube16", (2, 12))
    assert panel.save_room("my den")
    saved = panel.store.find("my den")
    assert saved is not None and layout.piece_names(saved.room) == ["cube16"]
    panel.apply(copy.deepcopy(ROOM))
    assert layout.piece_names(panel.doc) == []
    assert panel.load_room(f"{saved.id}: my den")
    assert layout.piece_names(panel.doc) == ["cube16"] and panel.doc["name"] == "my den"
    assert f"{saved.id}: my den" in panel.rooms.options
    ui.library.save("bench bar", [[i, 0, 0] for i in range(4)])
    panel.reload()
    assert "library: bench bar" in panel.design.options
    assert "library: bench bar" in panel.build.into.options


def _wait(predicate, timeout: float) -> bool:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.1)
    return False


@pytest.mark.slow
def test_assemble_reshape_and_move_through_the_panel(ui, panel):
    build = panel.build
    assert panel.place("template: cube16", (2, 12)) and panel.place("template: cube16", (9, 12))
    assert panel.assemble()
    assert panel.hidden == {"cube16", "cube16 2"}  # the metamodules show the pieces
    assert build.assemble.disabled and not build.cancel.disabled
    assert _wait(lambda: build.result is not None, 600), build.message.content
    res = build.result
    assert res["success"] and build.run.streamed == len(res["trace"])
    assert build.run.frames_while_computing > 0
    assert "**Built.**" in build.results.content
    assert "| cube16 |" in build.results.content and "| cube16 2 |" in build.results.content
    assert _wait(lambda: not build.assemble.disabled, 10)
    assert not build.run.time.disabled  # the replay slider
    panel.selected = "cube16 2"
    assert panel.reshape("template: stool")
    assert panel.hidden == {"cube16 2"}  # the other piece stands as it is
    stool = {"template": "stool"}
    assert _wait(lambda: panel.doc["pieces"][1]["design"] == stool, 600), build.message.content
    assert build.result["from_storage"] == 3 and len(panel.room.pieces[1].cells) == 28
    panel.selected = "cube16"
    panel.arm_move()
    panel.click(above(2, 15), DOWN)  # too close to the wall: refused before any job
    assert "Refused" in panel.message.content and build.job_id is None
    panel.arm_move()
    panel.click(above(1, 12), DOWN)
    assert _wait(lambda: panel.doc["pieces"][0]["at"] == [1, 12], 600), build.message.content
    assert build.result["success"] and build.result["room_after"] == panel.doc


def test_cancel_a_room_job(ui, panel):
    build = panel.build
    assert panel.load_room("example: living_room")
    assert layout.piece_names(panel.doc) == ["shelf", "table", "bench", "chair"]
    assert panel.assemble()
    assert build.cancel.disabled is False
    build.cancel_job()
    assert _wait(lambda: build.job_id is None, 60)
    assert "cancelled" in build.message.content and build.result is None
    assert _wait(lambda: not build.assemble.disabled and build.cancel.disabled, 10)
    if not build.run.showing:  # cancelled before it streamed: the pieces stand again
        assert panel.hidden == frozenset()
