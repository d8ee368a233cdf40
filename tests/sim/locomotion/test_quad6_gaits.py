"""Quad6's named gaits: the hand-designed phase pattern is what the CPG locks to; Fig. 12's
modes."""

from __future__ import annotations

import numpy as np
import pytest

from sim.locomotion.cpg import (
    LOCKED,
    OSCILLATION,
    ROTATION,
    CPGNetwork,
    CPGState,
    cpg_program,
    run_segment,
)
from sim.locomotion.gait import Layout
from sim.locomotion.quad6_gaits import LEG_PHASES, fig12_modes, gait_phases, hand_gait
from sim.locomotion.robots import quad6_robot


@pytest.mark.parametrize("kind", sorted(LEG_PHASES))
def test_cpg_locks_to_the_hand_gaits_phases(kind):
    robot = quad6_robot()
    modes, u = hand_gait(kind, 0.4, 0.9, robot)
    amp, off, psi = Layout(6, len(robot.edges)).decode(u)
    prog = cpg_program(CPGNetwork(6, robot.edges), modes[None], amp, off, psi)
    state = CPGState(phi=np.random.default_rng(0).uniform(-1, 1, (1, 6)), r=np.full((1, 6), 0.5))
    _, state = run_segment(prog, state, 0.02, 1500)  # 30 s: locked to within a few mrad
    got = state.phi[0] - state.phi[0, 2]  # relative to FL
    want = gait_phases(kind) - gait_phases(kind)[2]
    np.testing.assert_allclose(np.mod(got - want + np.pi, 2 * np.pi) - np.pi, 0, atol=1e-2)
    # trot: FL with BR, FR with BL, the two pairs half a cycle apart
    if kind == "trot":
        np.testing.assert_allclose(np.mod(want[[5, 3, 4]], 2 * np.pi), [0, np.pi, np.pi], atol=1e-9)


def test_fig12_modes():
    m = fig12_modes("FL", "BR")
    assert m.tolist() == [OSCILLATION, OSCILLATION, LOCKED, OSCILLATION, OSCILLATION, ROTATION]
    with pytest.raises(ValueError, match="two different legs"):
        fig12_modes("FL", "FL")
    with pytest.raises(ValueError, match="unknown gait 'gallop'"):
        gait_phases("gallop")
