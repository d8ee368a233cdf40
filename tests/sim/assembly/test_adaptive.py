"""Adaptive furniture in the MuJoCo world: furniture standing from the start, leavers, rooms."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from planner.adaptive.pieces import translated
from planner.control.roles import Plan, Role
from planner.io.templates import load_template
from planner.navigation.moves import MetamoduleState
from planner.navigation.way_off import way_off
from planner.recipes.for_assembly import assembly_recipe
from planner.worlds.grid import world_grid
from planner.worlds.starts import standing_pose
from sim.assembly.adaptive import run_mujoco_room
from sim.assembly.stands import recipe_states
from sim.assembly.world import MujocoWorld, run_mujoco_assembly

pytestmark = pytest.mark.usefixtures("cloud_tables")

TOP = 3
"""The cube's last seed: it rests on the others, so it can leave first."""
NEWS = ("leaving", "left", "parked", "seed_taken", "seed_filled")
"""The events of seed and structure news."""


@pytest.fixture(scope="module")
def cube():
    return assembly_recipe(load_template("cube16").cells, "SRZ")


def _spare(cell) -> MetamoduleState:
    cfg, rot = standing_pose("SRZ")
    return MetamoduleState("SRZ", cfg, 0, rot, cell)


def _leave_top(cube) -> tuple[list[MetamoduleState], Plan]:
    """The cube standing folded: seeds 0-2 kept, the top one leaving to park at (-6, 4, 0), a
    spare on the floor that builds the top seed again once it has gone."""
    folded = recipe_states(cube)
    grid = world_grid(cube, folded)
    for i, s in enumerate(folded):
        if i != TOP:
            grid.add(s.cells(), dockable=True)
    path = way_off(folded[TOP], grid, [((0, 0), (3, 1))])
    assert path is not None
    roles = [Role(built=i) for i in range(TOP)]
    roles += [Role(leave=path, turn=0, park=(-6, 4, 0)), Role()]
    return folded + [_spare((7, 0, 0))], Plan(roles=tuple(roles), leavers=1)


def _warnings(world: MujocoWorld) -> list[int]:
    return [int(v) for v in world.data.warning.number]


def test_furniture_and_a_leaver_stand_welded_from_the_start(cube):
    starts, plan = _leave_top(cube)
    world = MujocoWorld(cube, starts, "reserve", np.random.default_rng(0), plan=plan)
    assert world.filled == [0, 1, 2]
    weld = world.data.eq_active[world.scene.weld]
    for i, s in enumerate(starts):  # the fixed end of each, the other end free
        assert weld[i].tolist() == [int(s.fixed_end == 0), int(s.fixed_end == 1)], i
    for _ in range(250):  # 1 s of gravity on the standing furniture
        mujoco.mj_step(world.model, world.data)
    assert _warnings(world) == [0] * len(_warnings(world))
    for i, s in enumerate(starts):
        assert world.hw.pose_error_m(i, s) < 3e-3, i
    assert world.hw.contacts() == []


def test_a_plan_must_give_every_start_a_role(cube):
    starts, plan = _leave_top(cube)
    short = Plan(roles=plan.roles[:-1], leavers=1)
    with pytest.raises(ValueError, match="4 roles for 5 starts"):
        MujocoWorld(cube, starts, "reserve", np.random.default_rng(0), plan=short)


def test_furniture_kept_whole_is_finished_at_the_start(cube):
    folded = recipe_states(cube)
    plan = Plan(roles=tuple(Role(built=i) for i in range(len(folded))))
    r = run_mujoco_assembly(cube, starts=folded, plan=plan)
    assert r.success and r.seeds_filled == 4 and r.moves_total == 0
    assert r.sim_time_s == 0.0 and r.collisions == 0
    assert r.placement_error_mm is not None and r.placement_error_mm < 1.0


@pytest.mark.slow
def test_a_leaver_lets_go_walks_off_and_parks_while_a_spare_rebuilds_its_seed(cube):
    starts, plan = _leave_top(cube)
    world = MujocoWorld(cube, starts, "reserve", np.random.default_rng(0), plan=plan)
    for _ in world.stream():
        pass
    r = world.result
    assert r is not None
    assert r.success and r.collisions == 0 and r.failure is None, r.deadlock
    assert r.max_weld_error_mm < 2.0
    news = [(e["kind"], e["metamodule"]) for e in r.events if e["kind"] in NEWS]
    # it lets go and leaves; the new seed activates once it has gone; it parks last
    assert news == [
        ("leaving", TOP),
        ("left", TOP),
        ("seed_taken", 4),
        ("seed_filled", 4),
        ("parked", TOP),
    ]
    assert r.final_states[TOP]["cell"] == [-6, 4, 0]
    # the kept furniture never moved: no transitions, parts still on their lattice pose
    assert r.moves_per_metamodule[:TOP] == [0] * TOP
    for i in range(TOP):
        assert world.hw.pose_error_m(i, starts[i]) < 3e-3, i


@pytest.mark.slow
def test_a_room_of_two_cubes_goes_up_in_physics(cube):
    second = translated(cube, (10, 0, 0))
    r = run_mujoco_room([cube, second])
    assert r.success and r.seeds_filled == 8, r.deadlock
    assert r.collisions == 0 and r.failure is None
    assert r.max_weld_error_mm < 2.0
    assert r.placement_error_mm is not None and r.placement_error_mm < 2.0
    filled = sorted(tuple(c) for c in r.final_cells)
    want = sorted(tuple(c) for c in list(cube.cells) + list(second.cells))
    assert filled == want
