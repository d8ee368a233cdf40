"""The unstructured floor: seeded bumps, flat round the start, that the robots walk over and
that the predictive navigator's model does not know."""

from __future__ import annotations

import json
from pathlib import Path

import mujoco
import numpy as np
import pytest

from planner.floor_nav import open_floor
from sim.locomotion.robots import get_robot
from sim.locomotion.steering.navigate import NavParams, navigate
from sim.locomotion.steering.optimize import law_from_record
from sim.locomotion.steering.rough_floor import HFIELD, RoughFloor
from sim.locomotion.steering.world import STATE_SPEC, WalkWorld
from sim.model_builder import PhysicsParams

ROOT = Path(__file__).resolve().parents[3]
QUAD6 = json.loads((ROOT / "web_assets" / "gaits" / "Quad6.json").read_text())
ROBOT = get_robot(QUAD6["robot"])
PHYSICS = PhysicsParams(**QUAD6.get("physics", {}))


def test_the_bumps_are_the_seeds_and_flat_round_the_start():
    floor = RoughFloor(height_m=0.01, half_m=1.0, seed=3)
    h = floor.heights()
    assert h.min() == 0.0 and h.max() == pytest.approx(1.0)
    assert np.array_equal(h, RoughFloor(height_m=0.01, half_m=1.0, seed=3).heights())
    assert not np.array_equal(h, RoughFloor(height_m=0.01, half_m=1.0, seed=4).heights())
    c = np.linspace(-1.0, 1.0, h.shape[0])
    r = np.hypot(*np.meshgrid(c, c, indexing="xy"))
    assert np.all(h[r < floor.flat_m] == 0.0)
    assert h[r > floor.flat_m + floor.smooth_m].std() > 0.1


@pytest.mark.parametrize(
    ("kw", "words"), [({"height_m": 0.0}, "height_m"), ({"height_m": 0.5}, "height_m")]
)
def test_bad_bumps_are_refused_by_name(kw, words):
    with pytest.raises(ValueError, match=words):
        RoughFloor(**kw)


def test_the_world_has_the_bumps_and_steps_without_warnings_its_twin_is_flat():
    with WalkWorld(ROBOT, PHYSICS, nthread=1, floor=RoughFloor(height_m=0.01)) as world:
        assert world.model.nhfield == 1
        assert world.model.geom(HFIELD).type[0] == mujoco.mjtGeom.mjGEOM_HFIELD
        with world.twin() as model:
            assert model.model.nhfield == 0
        d = mujoco.MjData(world.model)
        mujoco.mj_setState(world.model, d, world.state0, STATE_SPEC)
        for _ in range(300):
            mujoco.mj_step(world.model, d)
        assert all(w.number == 0 for w in d.warning)


def test_quad6_reaches_a_target_over_the_bumps():
    floor = open_floor([(1.2, 0.4)])
    with WalkWorld(ROBOT, PHYSICS, floor, nthread=2, floor=RoughFloor(height_m=0.01)) as world:
        res = navigate(
            world,
            law_from_record(QUAD6, ROBOT),
            QUAD6["steering"],
            floor,
            np.array([[1.2, 0.4]]),
            np.random.default_rng(0),
            NavParams(max_time_s=60.0),
        )[0]
    assert res.reached and not res.diverged, res
