"""The hybrid CPG (eqs. 3-5), with the behaviours of the paper's Fig. 7."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from sim.locomotion.cpg import (
    LOCKED,
    OSCILLATION,
    ROTATION,
    CPGNetwork,
    CPGState,
    coupling_amplitude,
    cpg_program,
    cpg_step,
    initial_state,
    outputs,
    rate_limit,
    run_cpg,
    run_segment,
)
from sim.locomotion.robots import get_robot

# Fig. 7: three coupled oscillators, two oscillating and one rotating, all coupled.
NET = CPGNetwork(3, ((0, 1), (1, 2), (0, 2)))
MODES = np.array([OSCILLATION, OSCILLATION, ROTATION])
PSI = np.array([0.8, -1.3, 0.8 - 1.3])  # consistent around the cycle: psi_02 = psi_01 + psi_12
DT = 0.01


def _wrap(a):
    return np.mod(a + np.pi, 2 * np.pi) - np.pi


def _simulate(phi0, nu_of_t, amp_of_t, seconds):
    p = phi0.shape[0]
    psi = np.broadcast_to(NET.psi_matrix(PSI), (p, 3, 3))
    weights = NET.weights()
    state = CPGState(phi0, np.zeros((p, 3)))
    phis, thetas, rs = [], [], []
    for k in range(int(round(seconds / DT))):
        t = k * DT
        big_r = coupling_amplitude(np.broadcast_to(MODES, (p, 3)), np.full((p, 3), amp_of_t(t)))
        state = cpg_step(NET, state, big_r, psi, weights, DT, nu=nu_of_t(t))
        phis.append(state.phi)
        rs.append(state.r)
        thetas.append(outputs(MODES[None], state, np.zeros((p, 3))))
    return np.array(phis), np.array(thetas), np.array(rs)


def _lock_error(phi):
    return np.max(
        [np.abs(_wrap(phi[..., j] - phi[..., i] - PSI[e])) for e, (i, j) in enumerate(NET.edges)],
        axis=0,
    )


def test_oscillating_and_rotating_oscillators_phase_lock_from_random_phases():
    rng = np.random.default_rng(3)
    phi0 = rng.uniform(-np.pi, np.pi, (40, 3))
    phi, _, _ = _simulate(phi0, lambda t: 0.26, lambda t: 1.0, 6.0)
    err = _lock_error(phi)
    assert (err[0] > 0.3).mean() > 0.8  # random start: mostly far from the locked regime
    assert err[int(4.0 / DT)].max() < 0.05  # locked within seconds, every start
    # then all run at the common frequency
    freq = (phi[-1] - phi[-101]) / (100 * DT) / (2 * np.pi)
    np.testing.assert_allclose(freq, 0.26, atol=2e-3)


def test_frequency_and_amplitude_changes_are_followed_smoothly():
    rng = np.random.default_rng(4)
    phi0 = rng.uniform(-np.pi, np.pi, (5, 3))

    def nu(t):
        return 0.5 if 10 <= t < 20 else 0.26

    def amp(t):
        return 0.4 if 30 <= t < 40 else 1.0

    phi, theta, r = _simulate(phi0, nu, amp, 45.0)
    step = np.abs(np.diff(theta, axis=0))
    assert step.max() < 2 * np.pi * 0.5 * 1.2 * DT * 1.5  # no jumps, only the motion itself
    for t0, t1, f in ((15, 19, 0.5), (25, 29, 0.26)):
        i0, i1 = int(t0 / DT), int(t1 / DT)
        freq = (phi[i1] - phi[i0]) / ((i1 - i0) * DT) / (2 * np.pi)
        np.testing.assert_allclose(freq, f, atol=5e-3)
        assert _lock_error(phi[i0:i1]).max() < 0.05  # still locked
    np.testing.assert_allclose(r[int(38 / DT), :, :2], 0.4, atol=0.01)
    np.testing.assert_allclose(r[int(44 / DT), :, :2], 1.0, atol=0.01)
    # amplitude converges exponentially, never overshooting
    seg = r[int(30 / DT) : int(40 / DT), 0, 0]
    assert (np.diff(seg) <= 1e-12).all() and seg.min() >= 0.4 - 1e-9


@settings(max_examples=30, deadline=None)
@given(st.lists(st.floats(-np.pi, np.pi), min_size=5, max_size=5))
def test_psi_is_antisymmetric(values):
    net = CPGNetwork(6, ((0, 1), (1, 2), (2, 3), (3, 4), (4, 5)))
    m = net.psi_matrix(np.array(values))
    np.testing.assert_array_equal(m, -m.T)
    for e, (i, j) in enumerate(net.edges):
        assert m[i, j] == values[e] and m[j, i] == -values[e]


def test_modes_give_the_three_outputs():
    state = CPGState(np.array([[0.3, 0.3, 0.3]]), np.array([[0.5, 0.5, 0.5]]))
    out = outputs(np.array([[OSCILLATION, ROTATION, LOCKED]]), state, np.array([[0.1, 0.2, 0.7]]))
    np.testing.assert_allclose(out[0], [0.5 * np.sin(0.3) + 0.1, 0.3, 0.7])


def test_rotation_speed_stays_within_servo_limits():
    robot = get_robot("PER")
    net = CPGNetwork(robot.n_joints, robot.edges)
    rng = np.random.default_rng(5)
    p = 30
    modes = rng.integers(0, 3, (p, 6))
    modes[:, 0] = ROTATION
    amp = rng.uniform(0, 2.5, (p, 6))
    raw = run_cpg(
        net, modes, amp, rng.uniform(-3, 3, (p, 6)), rng.uniform(-3, 3, (p, 5)), 0.02, 500
    )
    rot = modes == ROTATION
    speed = np.abs(np.diff(raw, axis=1)) / 0.02
    # once locked, the rotation mode turns at 2 pi nu, below every joint's rated speed
    assert (speed[:, 250:][np.broadcast_to(rot[:, None], speed[:, 250:].shape)]).max() < min(
        robot.joint_speed
    )
    assert 2 * np.pi * net.nu < robot.joint_speed.min()
    # and the servo targets never exceed the limits, transients and big amplitudes included
    lim = rate_limit(raw, np.zeros((p, 6)), robot.joint_speed, 0.02)
    assert (np.abs(np.diff(lim, axis=1)) / 0.02 <= robot.joint_speed + 1e-9).all()


def test_fast_segments_are_the_reference_equations():
    """run_segment (directed couplings, fused speed limit) against cpg_step/outputs/rate_limit,
    on Quad6's tree and a metamodule's chain, every mode."""
    for name in ("quad6", "PER"):
        robot = get_robot(name)
        net = CPGNetwork(robot.n_joints, robot.edges)
        rng = np.random.default_rng(7)
        p, n, e = 25, robot.n_joints, len(robot.edges)
        modes = rng.integers(0, 3, (p, n))
        amp, off = rng.uniform(0, 2.5, (p, n)), rng.uniform(-3, 3, (p, n))
        psi = rng.uniform(-3, 3, (p, e))
        prog = cpg_program(net, modes, amp, off, psi)
        state = initial_state(p, n)
        ref = []
        for _ in range(400):
            ref.append(outputs(modes, state, off))
            state = cpg_step(net, state, prog.big_r, prog.psi, prog.weights, 0.02)
        ref = np.stack(ref, axis=1)
        fast, end = run_segment(prog, initial_state(p, n), 0.02, 400)
        np.testing.assert_allclose(fast, ref, atol=1e-10)
        np.testing.assert_allclose(end.phi, state.phi, atol=1e-10)
        # in two segments, speed limit fused: exactly the whole run, then rate_limit
        start = rng.uniform(-1, 1, (p, n))
        a, mid, cur = run_segment(prog, initial_state(p, n), 0.02, 150, (start, robot.joint_speed))
        b, _, _ = run_segment(prog, mid, 0.02, 250, (cur, robot.joint_speed))
        np.testing.assert_array_equal(
            np.concatenate([a, b], axis=1)[:, :, :],
            rate_limit(fast, start, robot.joint_speed, 0.02),
        )
