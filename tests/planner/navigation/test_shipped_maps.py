"""The templates' approach maps shipped in web_assets/maps/: what the project's code searches,
taken instead of a search on a fresh install, and ignored when they do not check."""

from __future__ import annotations

import json

import pytest

from planner.navigation import seeds, shipped_maps

pytestmark = pytest.mark.usefixtures("cloud_tables")


@pytest.fixture
def empty_cache(tmp_path, monkeypatch):
    """A fresh install's cache, and none of this process's maps in memory."""
    monkeypatch.setenv("ROOMBOTS_CACHE", str(tmp_path / "cache"))
    seeds.forget_maps()
    yield tmp_path / "cache"
    seeds.forget_maps()
    shipped_maps.forget_shipped()


def _chair_recipe_searches() -> list[float]:
    from planner.io.templates import load_template
    from planner.recipes.for_assembly import buildable_recipe
    from planner.recipes.solver import solve_recipe

    searched: list[float] = []
    with seeds.watch_map_searches(searched.append):
        buildable_recipe(solve_recipe(load_template("chair")[1], "SRZ", time_limit_s=60.0))
    return searched


def test_a_fresh_install_searches_no_map_for_the_chair(empty_cache):
    assert _chair_recipe_searches() == []
    assert len(list((empty_cache / "approach").glob("*.pkl"))) >= 10  # and caches them


@pytest.mark.slow
def test_the_shipped_maps_are_those_the_code_searches(empty_cache):
    """Oracle: every map the chair's assembly needs, searched anew, equals the shipped one (so
    the shipped file is also current for this code)."""
    with shipped_maps.searching_anew():
        assert len(_chair_recipe_searches()) >= 10
    import pickle

    for pkl in sorted((empty_cache / "approach").glob("*.pkl")):
        with open(pkl, "rb") as f:
            searched = pickle.load(f)
        assert shipped_maps.shipped_map("SRZ", pkl.stem) == tuple(searched), pkl.stem


def test_a_shipped_file_that_does_not_check_is_ignored(tmp_path, monkeypatch):
    name = "0781f1c986c6a7ce34559a08"  # one of the shipped maps
    assert shipped_maps.shipped_map("SRZ", name) is not None
    src = shipped_maps.shipped_file("SRZ")
    bad = tmp_path / "maps"
    bad.mkdir()
    (bad / src.name).write_bytes(src.read_bytes())
    manifest = {src.name: "0" * 64}
    (bad / "manifest.json").write_text(json.dumps(manifest))
    monkeypatch.setattr(shipped_maps, "SHIPPED_DIR", bad)
    monkeypatch.setattr(shipped_maps, "MANIFEST", bad / "manifest.json")
    shipped_maps.forget_shipped()
    try:
        assert shipped_maps.shipped_map("SRZ", name) is None
    finally:
        shipped_maps.forget_shipped()


@pytest.mark.slow
def test_a_fresh_install_searches_no_map_for_a_template_reshape(empty_cache):
    """`roombots reshape chair table`'s plan and runs (the baseline too) take shipped maps only."""
    from planner.worlds.prepare import reshape_step

    searched: list[float] = []
    with seeds.watch_map_searches(searched.append):
        reshape_step("SRZ", "chair", "table")()
    assert searched == []
