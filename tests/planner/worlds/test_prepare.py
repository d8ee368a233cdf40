"""The warm-up of a first assembly (planner.worlds.prepare)."""

from __future__ import annotations

import pytest

pytestmark = pytest.mark.usefixtures("cloud_tables")


def test_prepare_fills_each_step_in_order_and_reports_it():
    from planner.worlds.prepare import FIRST_TEMPLATES, prepare, prepare_steps

    assert FIRST_TEMPLATES[0] == "chair" and FIRST_TEMPLATES[-1] == "sofa"
    names = [n for n, _ in prepare_steps("SRZ", ("cube16",))]
    assert names == ["SRZ clouds", "SRZ floor steps", "SRZ cube16"]
    seen = []
    times = prepare(
        "SRZ", ("cube16",), lambda name, done, total, s: seen.append((name, done, total))
    )
    assert seen == [(n, k + 1, 3) for k, n in enumerate(names)]
    assert set(times) == set(names) and all(t >= 0 for t in times.values())


def test_prepare_raises_on_an_unknown_template():
    from planner.worlds.prepare import prepare

    # a template name that does not exist is an error of the caller, not a skipped step
    with pytest.raises(Exception, match="nosuch"):
        prepare("SRZ", ("nosuch",))


def test_prepare_room_prepares_each_distinct_design_once():
    from planner.io.room_format import room_from_json
    from planner.worlds.prepare import prepare_room

    piece = {"design": {"template": "cube16"}, "yaw": 0}
    room = room_from_json(
        {
            "format": "roombots-room",
            "version": 1,
            "name": "two cubes",
            "type": "SRZ",
            "floor": {"min": [0, 0], "max": [24, 20]},
            "storage": {"min": [0, 0], "max": [24, 9]},
            "pieces": [
                {**piece, "name": "a", "at": [2, 12]},
                {**piece, "name": "b", "at": [12, 12]},
            ],
        }
    )
    # the same design at two places: one design, prepared in this process
    assert room.pieces[0].cells != room.pieces[1].cells
    assert prepare_room(room, workers=1) == 1


@pytest.mark.slow
def test_prepare_reshapes_runs_each_pair_and_reports_it():
    from planner.worlds.prepare import RESHAPE_PAIRS, prepare_reshapes

    assert ("bench", "sofa") in RESHAPE_PAIRS and ("chair", "table") in RESHAPE_PAIRS
    seen = []
    times = prepare_reshapes(
        "SRZ", (("chair", "stool"),), lambda name, done, total, s: seen.append((name, done, total))
    )
    assert seen == [("SRZ chair -> stool", 1, 1)]
    assert list(times) == ["chair -> stool"] and times["chair -> stool"] > 0
