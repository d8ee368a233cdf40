"""The hybrid CPG of the paper (eqs. 3-5), vectorised over particles and joints.

dphi_i/dt = 2 pi nu_i + sum_j w_ij r_j sin(phi_j - phi_i - psi_ij)
dr_i/dt   = a_i (R_i - r_i)
theta_i   = r_i sin(phi_i) + X_i  (oscillation) | phi_i (rotation) | X_i (locked)

The amplitude a rotating oscillator shares with its neighbours is 1 (its R is not an output
parameter) and a locked oscillator's is 0, so a locked joint neither drives nor is part of the
rhythm. Integration is explicit Euler at ``dt``. ``rate_limit`` then applies the servo speed limit
to the targets (what the hardware servo does to a target it cannot follow).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import overload

import numpy as np

OSCILLATION, ROTATION, LOCKED = 0, 1, 2
MODE_NAMES: tuple[str, ...] = ("oscillation", "rotation", "locked")


@dataclass(frozen=True)
class CPGNetwork:
    """Topology and fixed constants of an oscillator network."""

    n: int
    """Number of oscillators (actuated joints)."""
    edges: tuple[tuple[int, int], ...]
    """Coupled pairs (i, j); psi of edge e is psi_ij, and psi_ji = -psi_ij."""
    nu: float = 0.26
    """Common frequency (Hz)."""
    w: float = 2.0
    """Coupling weight of every edge (1/s)."""
    a: float = 2.0
    """Amplitude convergence rate (1/s)."""

    def weights(self) -> np.ndarray:
        """(n, n) symmetric coupling weights."""
        w = np.zeros((self.n, self.n))
        for i, j in self.edges:
            w[i, j] = w[j, i] = self.w
        return w

    def psi_matrix(self, psi_edges: np.ndarray) -> np.ndarray:
        """(..., n, n) antisymmetric phase biases from per-edge values (..., E) (rad)."""
        psi_edges = np.asarray(psi_edges, dtype=np.float64)
        out = np.zeros(psi_edges.shape[:-1] + (self.n, self.n))
        for e, (i, j) in enumerate(self.edges):
            out[..., i, j] = psi_edges[..., e]
            out[..., j, i] = -psi_edges[..., e]
        return out


@dataclass(frozen=True)
class CPGState:
    """State of a batch of networks."""

    phi: np.ndarray
    """(P, n) phases (rad), unwrapped."""
    r: np.ndarray
    """(P, n) amplitudes (rad)."""


def coupling_amplitude(modes: np.ndarray, amplitude: np.ndarray) -> np.ndarray:
    """(P, n) target amplitude R used by eq. 4: R for oscillation, 1 for rotation, 0 locked."""
    return np.where(modes == OSCILLATION, amplitude, np.where(modes == ROTATION, 1.0, 0.0))


def cpg_step(
    net: CPGNetwork,
    state: CPGState,
    big_r: np.ndarray,
    psi: np.ndarray,
    weights: np.ndarray,
    dt: float,
    nu: np.ndarray | float | None = None,
) -> CPGState:
    """One Euler step of eqs. 3-4. big_r (P, n) rad, psi (P, n, n) rad, weights (n, n) 1/s."""
    phi, r = state.phi, state.r
    freq = net.nu if nu is None else nu
    diff = phi[:, None, :] - phi[:, :, None] - psi
    dphi = 2.0 * np.pi * freq + np.einsum("ij,pj,pij->pi", weights, r, np.sin(diff))
    dr = net.a * (big_r - r)
    return CPGState(phi=phi + dt * dphi, r=r + dt * dr)


def outputs(modes: np.ndarray, state: CPGState, offset: np.ndarray) -> np.ndarray:
    """(P, n) servo inputs of eq. 5 (rad)."""
    osc = state.r * np.sin(state.phi) + offset
    return np.where(modes == OSCILLATION, osc, np.where(modes == ROTATION, state.phi, offset))


@dataclass(frozen=True)
class CPGProgram:
    """What stays fixed while a batch of networks runs: modes and the per-edge/joint constants,
    and their precomputed forms for the fast loop of ``run_segment``."""

    net: CPGNetwork
    modes: np.ndarray
    """(P, n) int joint modes."""
    big_r: np.ndarray
    """(P, n) target amplitude of eq. 4 (rad), see ``coupling_amplitude``."""
    offset: np.ndarray
    """(P, n) offsets X (rad)."""
    psi: np.ndarray
    """(P, n, n) antisymmetric phase biases (rad)."""
    weights: np.ndarray
    """(n, n) coupling weights (1/s)."""
    src: np.ndarray
    """(2E,) source oscillator j of each directed coupling j -> i (both directions of an edge)."""
    dst: np.ndarray
    """(2E,) its target oscillator i."""
    psi_dir: np.ndarray
    """(P, 2E) psi_ij of each directed coupling (rad)."""
    gather: np.ndarray
    """(2E, n) w_ij where column i is the coupling's target: sums the couplings into each i."""
    osc: np.ndarray
    """(P, n) 1.0 where the joint oscillates, else 0.0."""
    rot: np.ndarray
    """(P, n) 1.0 where the joint rotates, else 0.0."""


def cpg_program(
    net: CPGNetwork,
    modes: np.ndarray,
    amplitude: np.ndarray,
    offset: np.ndarray,
    psi_edges: np.ndarray,
) -> CPGProgram:
    """modes (P, n) int, amplitude R (P, n) rad, offset X (P, n) rad, psi_edges (P, E) rad."""
    modes = np.asarray(modes)
    psi_edges = np.atleast_2d(np.asarray(psi_edges, dtype=np.float64))
    ei = np.array([i for i, _ in net.edges], dtype=np.intp)
    ej = np.array([j for _, j in net.edges], dtype=np.intp)
    # edge (i, j) with psi_ij drives i from j with psi_ij and j from i with psi_ji = -psi_ij
    dst = np.concatenate([ei, ej])
    src = np.concatenate([ej, ei])
    gather = np.zeros((len(dst), net.n))
    gather[np.arange(len(dst)), dst] = net.w
    return CPGProgram(
        net,
        modes,
        coupling_amplitude(modes, np.asarray(amplitude, dtype=np.float64)),
        np.asarray(offset, dtype=np.float64),
        net.psi_matrix(psi_edges),
        net.weights(),
        src,
        dst,
        np.concatenate([psi_edges, -psi_edges], axis=1),
        gather,
        (modes == OSCILLATION).astype(np.float64),
        (modes == ROTATION).astype(np.float64),
    )


def initial_state(p: int, n: int) -> CPGState:
    """Phase 0, amplitude 0 (amplitudes ramp up at rate a)."""
    return CPGState(phi=np.zeros((p, n)), r=np.zeros((p, n)))


@overload
def run_segment(
    prog: CPGProgram, state: CPGState, dt: float, nstep: int, limit: None = None
) -> tuple[np.ndarray, CPGState]: ...


@overload
def run_segment(
    prog: CPGProgram, state: CPGState, dt: float, nstep: int, limit: tuple[np.ndarray, np.ndarray]
) -> tuple[np.ndarray, CPGState, np.ndarray]: ...


def run_segment(
    prog: CPGProgram,
    state: CPGState,
    dt: float,
    nstep: int,
    limit: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, CPGState] | tuple[np.ndarray, CPGState, np.ndarray]:
    """Targets (P, nstep, n) (rad) for ``nstep`` steps of ``dt`` (s) from ``state``, and the state
    after them; running two segments back to back gives exactly one segment of the sum.

    The same equations as ``cpg_step`` and ``outputs`` (the tests check it), computed over the
    2E directed couplings instead of all n x n pairs, with the constants precomputed: the
    evaluator's overhead on the physics. With ``limit = (current (P, n) rad, max_speed (n,)
    rad/s)`` the targets are also slew-limited as ``rate_limit`` does, and the limited
    current targets are returned third."""
    p, n = prog.modes.shape
    out = np.empty((p, nstep, n))
    phi = np.array(state.phi, dtype=np.float64)
    r = np.array(state.r, dtype=np.float64)
    omega = 2.0 * np.pi * prog.net.nu
    decay = 1.0 - dt * prog.net.a
    push = dt * prog.net.a * prog.big_r
    base = prog.offset * (1.0 - prog.rot)
    src, dst, psi_dir, gather = prog.src, prog.dst, prog.psi_dir, prog.gather
    osc, rot = prog.osc, prog.rot
    cur = lim = np.empty(0)  # used only with a limit
    if limit is not None:
        cur = np.array(limit[0], dtype=np.float64)
        lim = np.asarray(limit[1], dtype=np.float64) * dt
    for t in range(nstep):
        theta = base + osc * (r * np.sin(phi)) + rot * phi
        if limit is not None:
            cur += np.clip(theta - cur, -lim, lim)
            out[:, t] = cur
        else:
            out[:, t] = theta
        if len(src):
            coup = (r[:, src] * np.sin(phi[:, src] - phi[:, dst] - psi_dir)) @ gather
            phi = phi + dt * (omega + coup)
        else:
            phi = phi + dt * omega
        r = r * decay + push
    if limit is not None:
        return out, CPGState(phi=phi, r=r), cur
    return out, CPGState(phi=phi, r=r)


def run_cpg(
    net: CPGNetwork,
    modes: np.ndarray,
    amplitude: np.ndarray,
    offset: np.ndarray,
    psi_edges: np.ndarray,
    dt: float,
    nstep: int,
    phi0: np.ndarray | None = None,
    r0: np.ndarray | None = None,
) -> np.ndarray:
    """Joint targets (P, nstep, n) (rad) of P networks for ``nstep`` steps of ``dt`` (s).

    modes (P, n) int, amplitude R (P, n) rad, offset X (P, n) rad, psi_edges (P, E) rad.
    Starts from phase ``phi0`` and amplitude ``r0`` (default 0). Row t is the output at t * dt.
    """
    prog = cpg_program(net, modes, amplitude, offset, psi_edges)
    p = prog.modes.shape[0]
    state = CPGState(
        phi=np.zeros((p, net.n)) if phi0 is None else np.array(phi0, dtype=np.float64),
        r=np.zeros((p, net.n)) if r0 is None else np.array(r0, dtype=np.float64),
    )
    return run_segment(prog, state, dt, nstep)[0]


def rate_limit(
    targets: np.ndarray, start: np.ndarray, max_speed: np.ndarray, dt: float
) -> np.ndarray:
    """Targets (P, T, n) slew-limited to ``max_speed`` (n,) rad/s from ``start`` (P, n) rad."""
    out = np.empty_like(targets)
    cur = np.array(start, dtype=np.float64)
    lim = np.asarray(max_speed, dtype=np.float64) * dt
    for t in range(targets.shape[1]):
        cur = cur + np.clip(targets[:, t] - cur, -lim, lim)
        out[:, t] = cur
    return out
