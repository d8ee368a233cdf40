"""Library thumbnails: a small PNG of the design, its seeds in their studio colours."""

from __future__ import annotations

import io

import numpy as np
from fastapi.testclient import TestClient
from PIL import Image

from studio.core.jobs import JobManager
from studio.core.library import Library
from studio.core.palette import seed_colour
from studio.core.thumbnails import PLAIN, THUMB_PX, thumbnail_png
from studio.web.api import create_app

LINE = [[0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]


def _colours(png: bytes) -> set[tuple[int, ...]]:
    img = Image.open(io.BytesIO(png)).convert("RGBA")
    assert img.size == (THUMB_PX, THUMB_PX)
    px = np.asarray(img).reshape(-1, 4)
    return {tuple(int(v) for v in p[:3]) for p in px[px[:, 3] == 255]}


def test_a_seeded_design_shows_its_seed_colour_and_a_plain_one_grey():
    seeded = _colours(thumbnail_png(LINE, [{"order": 2, "cells": LINE}]))
    top = seed_colour(2)  # the top faces are drawn unshaded
    assert top in seeded and PLAIN not in seeded
    assert PLAIN in _colours(thumbnail_png(LINE))


def test_an_empty_design_is_an_empty_picture_and_the_same_design_the_same_bytes():
    assert _colours(thumbnail_png([])) == set()
    assert thumbnail_png(LINE) == thumbnail_png(list(reversed(LINE)))


def test_the_api_serves_a_designs_thumbnail(tmp_path):
    lib = Library(tmp_path / "l.sqlite3")
    d = lib.save("line", LINE)
    jobs = JobManager(max_running=1)
    try:
        client = TestClient(create_app(lib, jobs), base_url="http://127.0.0.1")
        r = client.get(f"/api/designs/{d.id}/thumbnail.png")
        assert r.status_code == 200 and r.headers["content-type"] == "image/png"
        assert r.content == thumbnail_png(LINE)
        assert client.get(f"/api/designs/{d.id + 1}/thumbnail.png").status_code == 404
    finally:
        jobs.shutdown()
