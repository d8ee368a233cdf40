"""The tables shipped in web_assets/tables/ (planner.geometry.shipped)."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest


def test_every_shipped_table_checks_against_the_manifest_and_is_named_by_its_key():
    from planner.geometry import shipped
    from planner.geometry.clouds import table_path
    from planner.geometry.metamodule import TYPE_NAMES

    names = set(json.loads(shipped.MANIFEST.read_text()))
    # the current kinematics' tables: a change to the clouds' constants must rebuild them
    assert {table_path(t).name for t in TYPE_NAMES} <= names
    parts = shipped.cloud_parts(table_path("SRZ").name)
    assert parts is not None and set(parts) == {0, 1}
    indptr, cells, hit = parts[0]
    assert indptr[0] == 0 and indptr[-1] == len(cells) and len(hit) == len(indptr) - 1
    size = sum(p.stat().st_size for p in shipped.SHIPPED_DIR.iterdir())
    assert size < 6_000_000


def test_a_shipped_table_that_does_not_hash_is_ignored(tmp_path, monkeypatch):
    from planner.geometry import shipped
    from planner.geometry.clouds import table_path

    name = table_path("SRZ").name
    shutil.copy(shipped.SHIPPED_DIR / f"{name}.npz.gz", tmp_path / f"{name}.npz.gz")
    (tmp_path / "manifest.json").write_text(json.dumps({name: "0" * 64}))
    monkeypatch.setattr(shipped, "SHIPPED_DIR", tmp_path)
    monkeypatch.setattr(shipped, "MANIFEST", tmp_path / "manifest.json")
    assert shipped.load(name) is None
    (tmp_path / "manifest.json").write_text("{}")
    assert shipped.load(name) is None


@pytest.mark.slow
def test_the_shipped_srz_tables_are_what_the_code_builds():
    from planner.geometry import shipped
    from planner.geometry.clouds import build_end, table_path
    from planner.navigation.floor_steps import floor_base, floor_path

    parts = shipped.cloud_parts(table_path("SRZ").name)
    assert parts is not None
    for end in (0, 1):
        for a, b in zip(parts[end], build_end("SRZ", end), strict=True):
            assert a.dtype == b.dtype and np.array_equal(a, b)
    import pathlib

    floor = shipped.load(pathlib.Path(floor_path("SRZ")).stem)
    assert floor is not None and np.array_equal(floor["steps"], floor_base("SRZ"))
