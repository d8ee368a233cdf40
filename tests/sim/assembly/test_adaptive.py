"""Adaptive furniture in the MuJoCo world: furniture standing from the start, leavers, rooms."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from planner.adaptive import place_cells, run_pieces, run_reshape, translated
from planner.control.roles import Plan, Role
from planner.io.templates import load_template
from planner.navigation.moves import MetamoduleState
from planner.navigation.way_off import way_off
from planner.recipes.for_assembly import assembly_recipe
from planner.worlds.grid import world_grid
from planner.worlds.starts import rows_beside, standing_pose
from sim.assembly.adaptive import mujoco_engine
from sim.assembly.params import AssemblyPhysics
from sim.assembly.results import MujocoAssemblyResult
from sim.assembly.stands import recipe_states
from sim.assembly.world import MujocoWorld, run_mujoco_assembly

pytestmark = pytest.mark.usefixtures("cloud_tables")

TOP = 3
"""The cube's last seed: it rests on the others, so it can leave first."""
SLOT = (-6, 4, 0)
"""The spare's storage slot."""


@pytest.fixture(scope="module")
def cube():
    return assembly_recipe(load_template("cube16").cells, "SRZ")


def _spare(cell) -> MetamoduleState:
    cfg, rot = standing_pose("SRZ")
    return MetamoduleState("SRZ", cfg, 0, rot, cell)


def _leave_top(cube) -> tuple[list[MetamoduleState], Plan]:
    """The cube standing folded: seeds 0-2 kept, the top one leaving to the floor and, once it
    is off, folding back into its seed (its claim); a spare on the floor parks at SLOT."""
    folded = recipe_states(cube)
    grid = world_grid(cube, folded)
    for i, s in enumerate(folded):
        if i != TOP:
            grid.add(s.cells(), dockable=True)
    path = way_off(folded[TOP], grid, [((0, 0), (3, 1))])
    assert path is not None
    roles = [Role(built=i) for i in range(TOP)]
    roles += [Role(leave=path, turn=0, claim=TOP), Role(park=SLOT)]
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
def test_a_leaver_lets_go_walks_off_and_comes_back_while_a_spare_parks(cube):
    starts, plan = _leave_top(cube)
    world = MujocoWorld(cube, starts, "reserve", np.random.default_rng(0), plan=plan)
    for _ in world.stream():
        pass
    r = world.result
    assert r is not None
    assert r.success and r.collisions == 0 and r.failure is None, r.deadlock
    assert r.max_weld_error_mm < 2.0
    news = [(e["kind"], e["metamodule"]) for e in r.events if e["kind"] != "attach"]
    news = [n for n in news if n[0] != "detach"]
    top = [k for k, who in news if who == TOP]
    # it lets go, leaves, and takes its seed again only once it is off (the plan's gate)
    assert top == ["leaving", "left", "seed_taken", "seed_filled"]
    assert ("parked", TOP + 1) in news
    assert r.final_states[TOP + 1]["cell"] == list(SLOT)
    assert world.placement_errors()[TOP] < 2e-3
    # the kept furniture never moved: no transitions, parts still on their lattice pose
    assert r.moves_per_metamodule[:TOP] == [0] * TOP
    for i in range(TOP):
        assert world.hw.pose_error_m(i, starts[i]) < 3e-3, i


def test_a_stopped_metamodule_never_moves_again(cube):
    starts = [_spare((-10 + 3 * k, 0, 0)) for k in range(4)]
    world = MujocoWorld(
        cube, starts, "reserve", np.random.default_rng(0), AssemblyPhysics(max_time_s=6.0)
    )
    world.set_faults({0: 0.0})
    for _ in world.stream():
        pass
    assert world.dead == {0: pytest.approx(0.0, abs=1.0)}
    assert world.moves[0] == 0 and sum(world.moves) > 0
    assert world.hw.pose_error_m(0, starts[0]) < 3e-3


def _reshape(template_from: str, template_to: str, seed: int):
    """run_reshape of ``template_from``'s recipe into ``template_to``'s shape in place, in
    MuJoCo (storage as `roombots reshape` makes it)."""
    old = assembly_recipe(load_template(template_from).cells, "SRZ")
    lo = np.array(old.cells).min(axis=0)
    placed = list(place_cells(load_template(template_to).cells, (int(lo[0]), int(lo[1])), 0))
    every = np.array(list(old.cells) + placed)
    pool = rows_beside(every, "SRZ", 2 * (len(old.seeds) + len(placed) // 4) + 8)
    return run_reshape(old, placed, pool, seed=seed, engine=mujoco_engine, baseline=False)


def test_a_cube_reshaped_into_itself_keeps_everything_and_nothing_moves():
    r = _reshape("cube16", "cube16", 0)
    assert r.success and r.result.moves_total == 0 and r.result.collisions == 0
    assert r.fields["kept_metamodules"] == 4 and r.fields["leaving_metamodules"] == 0


@pytest.mark.slow
def test_a_chair_reshaped_into_a_stool_in_physics():
    r = _reshape("chair", "stool", 0)
    res = r.result
    assert isinstance(res, MujocoAssemblyResult)
    assert r.success and res.collisions == 0 and res.failure is None, res.deadlock
    assert res.max_weld_error_mm < 2.0
    # the back's three leave and park; every seed of the stool is a kept one
    assert r.fields["kept_metamodules"] == 7 and r.fields["leaving_metamodules"] == 3
    assert r.fields["parked"] == r.fields["to_storage"] == 3
    assert res.moves_per_metamodule.count(0) == len(res.moves_per_metamodule) - 3


@pytest.mark.slow
def test_a_room_of_two_cubes_goes_up_in_physics(cube):
    second = translated(cube, (10, 0, 0))
    pool = rows_beside(np.array(list(cube.cells) + list(second.cells)), "SRZ", 8)
    r = run_pieces([cube, second], ["left", "right"], pool, engine=mujoco_engine)
    res = r.result
    assert isinstance(res, MujocoAssemblyResult)
    assert r.success and res.seeds_filled == 8, res.deadlock
    assert r.fields["pieces"]["left"]["success"] and r.fields["pieces"]["right"]["success"]
    assert res.collisions == 0 and res.failure is None
    assert res.max_weld_error_mm < 2.0
    assert res.placement_error_mm is not None and res.placement_error_mm < 2.0
    filled = sorted(tuple(c) for c in res.final_cells)
    want = sorted(tuple(c) for c in list(cube.cells) + list(second.cells))
    assert filled == want
