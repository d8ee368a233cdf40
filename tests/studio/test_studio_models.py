"""The studio's pure pieces: the one-mesh hemisphere turns, frame sources, the design robot."""

from __future__ import annotations

import numpy as np
import pytest

from studio.core import service
from studio.core.editor import Bounds
from studio.playback.pose_stream import LatticeFrames, SampledFrames
from studio.playback.poses import PART_KINDS
from studio.ui.metamodules import KIND_TURN, part_mesh
from studio.ui.view_geometry import centred

pytestmark = pytest.mark.usefixtures("cloud_tables")


@pytest.mark.parametrize("kind", PART_KINDS)
def test_each_hemisphere_is_b_outer_turned(kind):
    base = np.asarray(part_mesh("B_outer", 12).vertices) @ KIND_TURN[kind].T
    mesh = np.asarray(part_mesh(kind, 12).vertices)
    gap = np.linalg.norm(base[:, None] - mesh[None], axis=2)
    assert gap.min(axis=1).max() < 1e-9 and gap.min(axis=0).max() < 1e-9
    assert np.allclose(KIND_TURN[kind] @ KIND_TURN[kind].T, np.eye(3))
    assert np.isclose(np.linalg.det(KIND_TURN[kind]), 1.0)


def test_sampled_frames_interpolate_and_refuse_bad_frames():
    src = SampledFrames(("A_outer", "B_outer"))
    q0 = np.array([[1.0, 0, 0, 0], [1.0, 0, 0, 0]])
    q1 = -np.array([[np.cos(0.5), np.sin(0.5), 0, 0]] * 2)  # the same turn, other sign
    src.add(0.0, np.zeros((2, 3)), q0)
    src.add(1.0, np.full((2, 3), 0.11), q1)
    pos, q = src.frame(0.5)
    assert np.allclose(pos, 0.5)  # metres to cells, halfway
    assert np.allclose(np.linalg.norm(q, axis=1), 1.0)
    assert np.allclose(np.abs(q[:, 1]), np.sin(0.25), atol=0.01)  # the short way round
    with pytest.raises(ValueError, match="2 parts"):
        src.add(2.0, np.zeros((3, 3)), np.zeros((3, 4)))
    with pytest.raises(ValueError, match="before"):
        src.add(0.5, np.zeros((2, 3)), q0)
    assert src.safe_until() == 1.0


def test_lattice_frames_final_only_behind_running_transitions():
    starts = [{"config": 0, "fixed_end": 0, "rot": 6, "cell": [0, 0, 0]}]
    src = LatticeFrames("SRZ", starts)
    assert src.safe_until() == 0.0
    rec = {"t_start": 1.0, "t_end": 3.0, "metamodule": 0, "start": starts[0], "target": 0}
    src.add(rec)
    assert src.safe_until() == 1.0  # a 2 s transition may still be running elsewhere
    src.add({**rec, "t_start": 5.0, "t_end": 5.0, "collided": True})  # a collision moves nothing
    assert src.duration == 3.0
    src.finish()
    assert src.safe_until() == 3.0


def test_design_structure_stands_on_the_recipe_cells():
    pytest.importorskip("mujoco")
    import mujoco

    from sim.locomotion.robots import robot_from_structure, structure_from_json
    from sim.model_builder import PhysicsParams
    from studio.core.design_robot import design_structure

    cells = centred(service.load_template("cube16")[1], Bounds())
    out = service.generate_recipe(cells, "SRZ", time_limit_s=30)
    assert out.ok, out.error
    ds = design_structure(out.recipe, "cube")
    assert ds.modules == 2 * len(out.recipe.seeds) and ds.joints == 3 * ds.modules
    model = robot_from_structure(structure_from_json(ds.structure)).compile(PhysicsParams())
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    names = [
        mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, b) or "" for b in range(model.nbody)
    ]
    outer = [b for b, n in enumerate(names) if n.endswith(("A_outer", "B_outer"))]
    got = np.rint(data.xpos[outer] / 0.11).astype(int)
    want = np.array(out.recipe.cells)
    got, want = got - got.min(axis=0), want - want.min(axis=0)
    assert sorted(map(tuple, got.tolist())) == sorted(map(tuple, want.tolist()))


def test_design_robot_is_built_in_the_recipe_configurations():
    """The chair's 20 modules (3 with turned joints, once only approximated at the home pose):
    at q = 0 every part body of the MuJoCo model has the design's module frame and cube."""
    pytest.importorskip("mujoco")
    import mujoco

    from sim.locomotion.robots import robot_from_structure, structure_from_json
    from sim.model_builder import PhysicsParams, part_name
    from studio.core.design_robot import design_structure
    from studio.playback.poses import display_rotations, seed_pose

    cells = centred(service.load_template("chair")[1], Bounds())
    out = service.generate_recipe(cells, "SRZ", time_limit_s=30)
    assert out.ok, out.error
    ds = design_structure(out.recipe, "chair")
    assert ds.modules == 20 and ds.turned > 0
    turned = [m for m in ds.structure["modules"] if any(m["angles_deg"])]
    assert len(turned) == ds.turned
    model = robot_from_structure(structure_from_json(ds.structure)).compile(PhysicsParams())
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert np.allclose(data.qpos[7:], 0.0)  # the joints count from the design's configuration
    root = None
    for s, seed in enumerate(out.recipe.seeds):
        poses = seed_pose(out.recipe.type_name, seed)
        frames = display_rotations(out.recipe.type_name, poses.rot)
        for k in range(2):
            for p in range(4):
                body = model.body(part_name(f"s{s + 1}.M{k + 1}", p)).id
                got_rot = data.xmat[body].reshape(3, 3)
                got_pos = data.xpos[body] / 0.11
                want_pos = poses.pos[4 * k + p]
                if root is None:  # the model is placed on the floor: compare relative to it
                    root = (got_rot @ frames[4 * k + p].T, got_pos - want_pos)
                np.testing.assert_allclose(got_rot, root[0] @ frames[4 * k + p], atol=1e-6)
                np.testing.assert_allclose(got_pos, root[0] @ want_pos + root[1], atol=1e-6)
    assert np.allclose(root[0], np.eye(3), atol=1e-6)
