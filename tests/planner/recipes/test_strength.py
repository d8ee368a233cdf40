"""The strength model: placement features on shapes worked out by hand, and the cover it picks
scores at least as much as the default cover."""

from __future__ import annotations

import numpy as np
import pytest

from planner.io.templates import load_template
from planner.recipes.solver import CoverSearch
from planner.recipes.strength import StrengthWeights, placement_features, strength_reward

pytestmark = pytest.mark.usefixtures("cloud_tables")


def _features(cells, loaded=()):
    search = CoverSearch(cells, "SRZ", 30.0)
    s = search.search
    return search, s, placement_features(s.v, "SRZ", s.cand, s.index, loaded)


def test_a_column_on_the_floor_is_a_grounded_vertical_foot_down_placement():
    cells = [(0, 0, z) for z in range(4)]
    _, s, f = _features(cells, loaded=[(0, 0, 3)])
    assert len(s.cand.entry) == 1  # one way to cut a column: from the floor up
    assert f.foot_down.tolist() == [True] and f.vertical.tolist() == [3]
    assert f.both_ends.tolist() == [False]  # its head (top) touches nothing
    assert f.grounded.tolist() == [1] and f.hanging.tolist() == [False]
    assert f.loaded.tolist() == [True]
    w = StrengthWeights()
    assert strength_reward(f, w) == {0: w.loaded * (w.foot_down + 3 * w.vertical + w.grounded)}


def test_a_beam_hung_from_a_post_is_hanging_and_one_laid_across_two_posts_is_not():
    posts = [(0, 0, z) for z in range(4)] + [(5, 0, z) for z in range(4)]
    beam = [(x, 0, 3) for x in range(1, 5)]
    _, s, f = _features(posts + beam)
    world = s.v[s.cand.cell_idx]
    on_beam = (world[:, :, 2] == 3).all(axis=1) & (world[:, :, 0] >= 1).all(axis=1)
    on_beam &= (world[:, :, 0] <= 4).all(axis=1)
    assert on_beam.any()
    # a straight beam between the post tops rests on a post at each end: both ends, grounded
    bridge = on_beam & f.both_ends
    assert bridge.any() and (f.grounded[bridge] == 2).all() and not f.hanging[bridge].any()
    cantilever = on_beam & ~f.both_ends
    assert (~cantilever | f.hanging).all()  # a beam held by one end only hangs


def test_the_strong_cover_scores_at_least_the_default_cover():
    _, cells = load_template("stool")
    search, s, f = _features(cells)
    reward = strength_reward(f)
    default = search.next()
    assert default is not None
    strong = CoverSearch(cells, "SRZ", 30.0).next(reward=reward)
    assert strong is not None
    score = [sum(reward.get(p, 0) for p in c.placements) for c in (default, strong)]
    assert score[1] >= score[0]
    assert sorted(strong.recipe.cells) == sorted(map(tuple, np.asarray(cells).tolist()))
