"""Part poses for the viewers: quaternions as viser computes them, mesh kinds, seed poses."""

from __future__ import annotations

import numpy as np
import viser.transforms as vtf

from planner.geometry.lattice import ROTATIONS
from studio.playback.poses import (
    PART_KINDS,
    display_rotations,
    matrix_wxyz,
    metamodule_kinds,
    metamodule_wxyz,
)


def test_matrix_wxyz_is_viser_s_from_matrix_bit_for_bit():
    rng = np.random.default_rng(7)
    q = rng.normal(size=(4000, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    rot = np.concatenate([vtf.SO3(q).as_matrix(), np.asarray(ROTATIONS, dtype=np.float64)])
    assert np.array_equal(matrix_wxyz(rot), vtf.SO3.from_matrix(rot).wxyz)
    back = vtf.SO3(matrix_wxyz(rot)).as_matrix()
    np.testing.assert_allclose(back, rot, atol=1e-12)


def test_metamodule_wxyz_turns_m2_into_its_module_frame():
    rot = np.broadcast_to(np.eye(3), (2, 8, 3, 3))
    q = metamodule_wxyz("SRZ", rot)
    assert q.shape == (2, 8, 4)
    want = matrix_wxyz(display_rotations("SRZ", rot))
    np.testing.assert_array_equal(q, want)
    np.testing.assert_allclose(q[:, :4].reshape(-1, 4), [[1.0, 0.0, 0.0, 0.0]] * 8)  # M1 unturned
    assert not np.allclose(q[:, 4:], q[:, :4])  # M2 turned by the type's m2_rotation


def test_metamodule_kinds_repeat_the_module_parts():
    kinds = metamodule_kinds(3)
    assert len(kinds) == 24 and kinds[:8] == PART_KINDS + PART_KINDS and kinds[8:16] == kinds[:8]
