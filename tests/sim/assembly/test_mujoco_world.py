"""The physical assembly world: stepping, docking, collisions, frames, checks, CLI."""

from __future__ import annotations

import json
import subprocess
import sys

import mujoco
import numpy as np
import pytest

from planner.control.messages import Move
from planner.geometry.kinematics import FOOT, HEAD
from planner.geometry.metamodule import TYPE_NAMES
from planner.io.templates import load_template
from planner.navigation.moves import MetamoduleState, generate_moves
from planner.navigation.occupancy import OccupancyGrid
from planner.recipes.solver import solve_recipe
from planner.worlds.starts import default_starts, standing_pose
from sim.assembly.docking import state_body_poses, weld_data
from sim.assembly.frames import load_frames
from sim.assembly.params import AssemblyPhysics
from sim.assembly.stands import furniture_stands, furniture_welds, recipe_states
from sim.assembly.world import MujocoWorld, run_mujoco_assembly

pytestmark = pytest.mark.usefixtures("cloud_tables")


@pytest.fixture(scope="module")
def cube_recipe():
    _, cells = load_template("cube16")
    return solve_recipe(cells, "SRZ", time_limit_s=30.0)


def _standing(cell, type_name="SRZ") -> MetamoduleState:
    cfg, rot = standing_pose(type_name)
    return MetamoduleState(type_name, cfg, FOOT, rot, cell)


def _step(state: MetamoduleState, grid: OccupancyGrid, pick) -> Move:
    moves = generate_moves(state, grid)
    k = int(pick(moves))
    return Move(
        int(moves.target[k]),
        "step",
        moves.cloud(k),
        float(moves.duration_s[k]),
        moves.state(k),
        np.zeros(3),
    )


def _part_error_mm(world: MujocoWorld, i: int, state: MetamoduleState) -> float:
    pos, _ = state_body_poses(state)
    return 1e3 * float(
        np.linalg.norm(world.data.xpos[world.scene.part_body[i]] - pos, axis=1).max()
    )


def _warnings(world: MujocoWorld) -> list[int]:
    return [int(v) for v in world.data.warning.number]


def test_one_caterpillar_step_ends_where_the_lattice_world_says(cube_recipe):
    s0 = _standing((-10, 0, 0))
    world = MujocoWorld(cube_recipe, [s0], "reserve", np.random.default_rng(0))
    move = _step(s0, world.ctl[0].view, lambda m: np.argmax(m.landing_cell[:, 0]))
    t0 = world.data.time
    assert world.execute(0, move) == "done"
    # physical time: the hardware duration plus settling and the latch, never less
    assert world.data.time - t0 >= move.duration_s
    assert world.ctl[0].state == move.after
    assert _part_error_mm(world, 0, move.after) < 3.0
    assert world.data.eq_active[world.scene.weld[0]].tolist() == [0, 1]  # head latched, foot free
    assert [e["kind"] for e in world.events] == ["attach", "detach"]
    assert _warnings(world) == [0] * len(_warnings(world))


def test_latch_and_unlatch_keep_the_simulation_free_of_warnings(cube_recipe):
    s = _standing((-10, 0, 0))
    world = MujocoWorld(cube_recipe, [s], "reserve", np.random.default_rng(1))
    for k in range(4):  # walk +x: the fixed end alternates foot, head, foot, head
        move = _step(
            world.ctl[0].state, world.ctl[0].view, lambda m: np.argmax(m.landing_cell[:, 0])
        )
        assert world.execute(0, move) == "done", k
        end = world.ctl[0].state.fixed_end
        assert end == (HEAD if k % 2 == 0 else FOOT)
        assert world.data.eq_active[world.scene.weld[0]].tolist() == [
            int(end == FOOT),
            int(end == HEAD),
        ]
        assert _part_error_mm(world, 0, world.ctl[0].state) < 3.0
    assert world.ctl[0].state.cell[0] > -10
    assert _warnings(world) == [0] * len(_warnings(world))
    assert 1e3 * world.max_weld_error < 3.0


def test_a_step_into_another_metamodule_is_a_collision_and_is_reversed(cube_recipe):
    a, b = _standing((0, 0, 0)), _standing((3, 0, 0))
    world = MujocoWorld(cube_recipe, [a, b], "reserve", np.random.default_rng(0))
    # the controllers' view does not hold b: the world alone knows it is there
    move = _step(
        a, world.ctl[0].view, lambda m: np.flatnonzero((m.landing_cell == (3, 0, 0)).all(1))[0]
    )
    assert world.execute(0, move) == "collision"
    assert world.collisions == 1
    assert world.ctl[0].state == a  # driven back to where it started
    mujoco.mj_step(world.model, world.data, nstep=250)  # 1 s: the servos settle
    assert _part_error_mm(world, 0, a) < 3.0
    assert any(e["kind"] == "collision" and e["other"] == 1 for e in world.events)


def test_a_latch_off_its_connector_fails_and_is_reversed(cube_recipe):
    s0 = _standing((-10, 0, 0))
    world = MujocoWorld(cube_recipe, [s0], "reserve", np.random.default_rng(0))
    good = _step(s0, world.ctl[0].view, lambda m: np.argmax(m.landing_cell[:, 0]))
    # the world is told the free end lands one cell further than the joints take it
    after = good.after
    wrong = MetamoduleState(
        after.type_name,
        after.config,
        after.fixed_end,
        after.rot,
        (after.cell[0] + 1, after.cell[1], after.cell[2]),
    )
    move = Move(good.target, "step", good.cloud, good.duration_s, wrong, np.zeros(3))
    assert world.execute(0, move) == "latch_failed"
    assert world.failed_latches == 1 and world.ctl[0].state == s0
    ev = [e for e in world.events if e["kind"] == "latch_failed"]
    assert len(ev) == 1 and ev[0]["error_mm"] > 100
    assert world.data.eq_active[world.scene.weld[0]].tolist() == [1, 0]  # never latched


def test_a_servo_too_weak_for_the_load_is_reported(cube_recipe):
    s0 = _standing((-10, 0, 0))
    world = MujocoWorld(cube_recipe, [s0], "reserve", np.random.default_rng(0))
    world.model.actuator_forcerange[world.scene.act[0]] = [-0.2, 0.2]  # 0.2 N m servos
    move = _step(s0, world.ctl[0].view, lambda m: np.argmax(m.landing_cell[:, 0]))
    assert world.execute(0, move) == "servo_failed"
    assert world.servo_failures == 1
    assert any(e["kind"] == "servo_failed" for e in world.events)


def test_a_toppled_metamodule_stops_the_run(cube_recipe):
    s0 = _standing((-10, 0, 0))
    world = MujocoWorld(cube_recipe, [s0], "reserve", np.random.default_rng(0))
    world._check_pose(0)
    assert world.failure is None
    world.data.eq_active[world.scene.weld[0, 0]] = 0  # the foot lets go
    world.data.qvel[0] = 0.5  # a push along x (the only free joint's dofs come first)
    mujoco.mj_step(world.model, world.data, nstep=500)
    world._check_pose(0)
    assert world.failure is not None and "toppled" in world.failure
    assert world.events[-1]["kind"] == "toppled"


@pytest.mark.parametrize("type_name", TYPE_NAMES)
def test_every_assembly_model_compiles_and_steps_without_warnings(type_name):
    _, cells = load_template("cube16")
    recipe = solve_recipe(cells, type_name, time_limit_s=30.0)
    starts = [_standing((-12 + 3 * k, 0, 0), type_name) for k in range(3)]
    world = MujocoWorld(recipe, starts, "reserve", np.random.default_rng(0), obstacles=[(0, 6, 0)])
    assert world.model.ngeom > 3 * 4  # balls, floor, connector plates, the obstacle
    for _ in range(250):
        mujoco.mj_step(world.model, world.data)
    assert _warnings(world) == [0] * len(_warnings(world))
    for i, s in enumerate(starts):
        assert _part_error_mm(world, i, s) < 3.0


@pytest.mark.parametrize("sleep", [True, False])
def test_a_world_of_64_metamodules_compiles_and_stands_without_warnings(cube_recipe, sleep):
    starts = default_starts(cube_recipe, n=64)
    physics = AssemblyPhysics(sleep=sleep)
    world = MujocoWorld(cube_recipe, starts, "reserve", np.random.default_rng(0), physics)
    assert world.scene.n == 64 and world.model.nu == 64 * 6
    mujoco.mj_step(world.model, world.data, nstep=250)  # 1 s standing on their welds
    assert _warnings(world) == [0] * len(_warnings(world))
    assert max(_part_error_mm(world, i, s) for i, s in enumerate(starts)) < 3.0
    asleep = world.data.tree_asleep[world.scene.tree] >= 0
    assert asleep.all() if sleep else not asleep.any()


def test_a_sleeping_metamodule_wakes_for_its_move_and_the_others_sleep_on(cube_recipe):
    s0, s1 = _standing((-10, 0, 0)), _standing((-10, 6, 0))
    world = MujocoWorld(cube_recipe, [s0, s1], "reserve", np.random.default_rng(0))
    mujoco.mj_step(world.model, world.data, nstep=250)
    trees = world.scene.tree
    assert (world.data.tree_asleep[trees] >= 0).all()  # both at rest, both asleep
    move = _step(s0, world.ctl[0].view, lambda m: np.argmax(m.landing_cell[:, 0]))
    assert world.execute(0, move) == "done"
    assert _part_error_mm(world, 0, move.after) < 3.0
    assert world.data.tree_asleep[trees[1]] >= 0  # nothing touched it
    assert _part_error_mm(world, 1, s1) < 3.0
    mujoco.mj_step(world.model, world.data, nstep=250)
    assert world.data.tree_asleep[trees[0]] >= 0  # at rest again: asleep again
    assert _part_error_mm(world, 0, move.after) < 3.0
    assert _warnings(world) == [0] * len(_warnings(world))


def test_a_sleeping_metamodule_is_hit_all_the_same(cube_recipe):
    a, b = _standing((0, 0, 0)), _standing((3, 0, 0))
    world = MujocoWorld(cube_recipe, [a, b], "reserve", np.random.default_rng(0))
    mujoco.mj_step(world.model, world.data, nstep=250)
    assert world.data.tree_asleep[world.scene.tree[1]] >= 0
    move = _step(
        a, world.ctl[0].view, lambda m: np.flatnonzero((m.landing_cell == (3, 0, 0)).all(1))[0]
    )
    assert world.execute(0, move) == "collision"  # the contact wakes b and is seen
    assert world.collisions == 1 and world.ctl[0].state == a


def test_weld_data_holds_the_pose_it_is_given():
    spec = mujoco.MjSpec()
    body = spec.worldbody.add_body(name="b")
    body.add_freejoint()
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.05, 0, 0])
    spec.add_equality(type=mujoco.mjtEq.mjEQ_WELD, name1="b", objtype=mujoco.mjtObj.mjOBJ_BODY)
    model = spec.compile()
    data = mujoco.MjData(model)
    pos, rot = np.array([1.0, 2.0, 0.3]), np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]])
    model.eq_data[0, :11] = weld_data(pos, rot)
    data.qpos[:3] = pos
    mujoco.mju_mat2Quat(data.qpos[3:7], rot.ravel())
    mujoco.mj_forward(model, data)
    np.testing.assert_allclose(data.efc_pos[:6], 0.0, atol=1e-9)
    data.qpos[0] += 0.01  # displaced: the weld sees it
    mujoco.mj_forward(model, data)
    assert abs(data.efc_pos[0]) == pytest.approx(0.01)


def test_the_finished_cube_stands_and_an_unsupported_structure_is_caught(cube_recipe):
    states = recipe_states(cube_recipe)
    welds = furniture_welds(states)
    assert sum(1 for w in welds if w[2] is None) >= 1  # something stands on the floor
    ok = furniture_stands(states, duration_s=5.0)
    assert ok.stands, ok
    assert ok.max_motion_mm < 3.0 and ok.sag_mm < 10.0
    # the seeds that rest on others, without the ones on the floor: nothing holds them up
    lifted = [s for s, seed in zip(states, cube_recipe.seeds, strict=True) if seed.support != -1]
    assert lifted
    bad = furniture_stands(lifted, duration_s=1.0)
    assert not bad.stands
    assert bad.sag_mm > 50.0
    # the same structure one cell up in the air: also caught
    up = [
        MetamoduleState(
            s.type_name, s.config, s.fixed_end, s.rot, (s.cell[0], s.cell[1], s.cell[2] + 1)
        )
        for s in states
    ]
    assert not furniture_stands(up, duration_s=1.0).stands


def test_frames_stream_and_file(cube_recipe, tmp_path):
    seen = []
    path = tmp_path / "frames.npz"
    r = run_mujoco_assembly(
        cube_recipe,
        "reserve",
        0,
        physics=AssemblyPhysics(max_time_s=4.0),
        frame_rate_hz=20,
        on_frame=seen.append,
        frames_path=path,
    )
    assert r.deadlock == "time limit of 4 s reached" and not r.success
    assert r.physics_time_s == pytest.approx(4.0, abs=0.01) and r.real_time_factor > 0
    f = load_frames(path)
    assert len(f) == len(seen) >= 4.0 * 20
    assert f.pos.shape == (len(f), 4 * 8, 3) and f.quat.shape == (len(f), 32, 4)
    assert f.part_names[:2] == ["mm0.M1.A_outer", "mm0.M1.A_inner"]
    assert (np.diff(f.time) > 0).all()
    np.testing.assert_allclose(np.linalg.norm(f.quat, axis=2), 1.0, atol=1e-5)
    assert f.meta["strategy"] == "reserve" and f.meta["frame_rate_hz"] == 20
    kinds = {e["kind"] for e in f.events}
    assert "attach" in kinds and "detach" in kinds  # metamodules walked in 4 s
    assert sum(len(fr.events) for fr in seen) == len(f.events)
    # the first frame is the start: part 0 of metamodule 0 on its start cell
    start = r.starts[0]["cell"]
    np.testing.assert_allclose(f.pos[0, 0], (np.array(start) + 0.5) * 0.110, atol=2e-3)


@pytest.mark.slow
def test_cli_assemble_mujoco(tmp_path, cube_recipe):
    from planner.io.formats import recipe_to_json

    rec = tmp_path / "cube.json"
    rec.write_text(json.dumps(recipe_to_json(cube_recipe)))
    frames = tmp_path / "f.npz"
    cmd = [
        sys.executable,
        "-m",
        "studio.cli",
        "assemble",
        str(rec),
        "--world",
        "mujoco",
        "--max-time",
        "2",
        "--json",
        "--frames",
        str(frames),
    ]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    for key in (
        "success",
        "moves_total",
        "collisions",
        "deadlock",
        "seeds_filled",
        "physics_time_s",
        "real_time_factor",
        "max_weld_error_mm",
    ):
        assert key in out
    assert load_frames(frames).pos.shape[1] == 32
    bad = subprocess.run(
        cmd[:-2] + ["--seeds", "2", "--frames", str(frames)], capture_output=True, text=True
    )
    assert bad.returncode == 2 and "--frames" in bad.stderr
