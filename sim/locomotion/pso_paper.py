"""The two-layer PSO as the paper describes it (section V.C), beside ours (``pso.two_layer_pso``).

- Initial modes: every joint of every particle drawn uniformly from the setting's modes, so the
  swarm starts spread uniformly over all mode combinations (ours starts it in the pure ones).
- Outer layer, after each iteration: every joint of every particle independently takes another
  allowed mode with probability Pe, its mode in the particle's best-ever combination with Pl, its
  mode in the swarm's best combination with Pg (Fig. 9's shapes: ``MutationSchedule``).
- Inner layer: one constriction PSO (eq. 6) per mode combination. A particle that changes
  combination keeps its position and velocity; its own best restarts where it stands, and it is
  pulled toward that combination's best (itself while the combination has none).

None of ours: no elitism, no per-particle mutation, no trial explorations, no memory of
combinations left, no social pull toward the swarm's best for a particle alone. The update is
``paper_update``, a pure function of a frozen ``PaperSwarm`` and a seeded numpy Generator.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from sim.locomotion.pso import (
    Evaluate,
    MutationSchedule,
    OptResult,
    PSOParams,
    mutate_modes,
    pso_step,
)


@dataclass(frozen=True)
class PaperSwarm:
    """The swarm between two iterations (arrays are never written in place)."""

    x: np.ndarray
    """(P, D) positions in the unit cube."""
    v: np.ndarray
    """(P, D) velocities."""
    modes: np.ndarray
    """(P, J) each particle's joint modes."""
    own_x: np.ndarray
    """(P, D) each particle's best position since it entered its current combination."""
    own_f: np.ndarray
    """(P,) its fitness (-inf: none yet)."""
    hist_modes: np.ndarray
    """(P, J) the combination of each particle's best-ever result (the Pl target)."""
    hist_f: np.ndarray
    """(P,) that result's fitness."""
    combo_best: tuple[tuple[tuple[int, ...], float, np.ndarray], ...]
    """(combination, fitness, position) of every combination evaluated so far."""
    best_modes: np.ndarray
    """(J,) the swarm's best combination (the Pg target)."""
    best_u: np.ndarray
    """(D,) the swarm's best position."""
    best_f: float
    """The swarm's best fitness."""


def uniform_modes(
    allowed: tuple[int, ...], particles: int, n_joints: int, rng: np.random.Generator
) -> np.ndarray:
    """(P, J) modes, each joint uniform over ``allowed``: uniform over all combinations."""
    allowed_arr = np.array(sorted(allowed))
    return allowed_arr[rng.integers(0, len(allowed_arr), (particles, n_joints))]


def initial_swarm(
    allowed: tuple[int, ...], particles: int, n_joints: int, dim: int, rng: np.random.Generator
) -> PaperSwarm:
    """Uniform positions, small random velocities, uniform modes; nothing evaluated yet."""
    x = rng.random((particles, dim))
    v = rng.uniform(-0.1, 0.1, (particles, dim))
    modes = uniform_modes(allowed, particles, n_joints, rng)
    return PaperSwarm(
        x=x,
        v=v,
        modes=modes,
        own_x=x.copy(),
        own_f=np.full(particles, -np.inf),
        hist_modes=modes.copy(),
        hist_f=np.full(particles, -np.inf),
        combo_best=(),
        best_modes=modes[0].copy(),
        best_u=x[0].copy(),
        best_f=-np.inf,
    )


def paper_record(swarm: PaperSwarm, f: np.ndarray) -> PaperSwarm:
    """The swarm after taking in the fitness ``f`` (P,) of its particles where they stand."""
    f = np.asarray(f, dtype=np.float64)
    better = f > swarm.own_f
    own_x = np.where(better[:, None], swarm.x, swarm.own_x)
    own_f = np.where(better, f, swarm.own_f)
    hbetter = f > swarm.hist_f
    hist_modes = np.where(hbetter[:, None], swarm.modes, swarm.hist_modes)
    hist_f = np.where(hbetter, f, swarm.hist_f)
    combos = {c: (fc, xc) for c, fc, xc in swarm.combo_best}
    for i in range(len(f)):
        key = tuple(int(m) for m in swarm.modes[i])
        if key not in combos or f[i] > combos[key][0]:
            combos[key] = (float(f[i]), swarm.x[i].copy())
    i = int(np.argmax(f))
    best = (swarm.best_modes, swarm.best_u, swarm.best_f)
    if f[i] > swarm.best_f:
        best = (swarm.modes[i].copy(), swarm.x[i].copy(), float(f[i]))
    return replace(
        swarm,
        own_x=own_x,
        own_f=own_f,
        hist_modes=hist_modes,
        hist_f=hist_f,
        combo_best=tuple((c, fc, xc) for c, (fc, xc) in combos.items()),
        best_modes=best[0],
        best_u=best[1],
        best_f=best[2],
    )


def paper_update(
    swarm: PaperSwarm,
    allowed: tuple[int, ...],
    probs: tuple[float, float, float],
    periodic: np.ndarray,
    prm: PSOParams,
    rng: np.random.Generator,
) -> PaperSwarm:
    """The outer layer (per-joint mutation by (Pe, Pl, Pg)) then the inner layer (one PSO step
    per combination) of an evaluated swarm: the swarm to evaluate next."""
    modes = mutate_modes(
        swarm.modes, allowed, swarm.hist_modes, swarm.best_modes, probs, rng, per_particle=False
    )
    moved = (modes != swarm.modes).any(axis=1)
    own_x = np.where(moved[:, None], swarm.x, swarm.own_x)
    own_f = np.where(moved, -np.inf, swarm.own_f)
    combos = {c: xc for c, _, xc in swarm.combo_best}
    # a combination nobody has evaluated yet has no best: the particle's pull is toward itself
    p_best = np.array(
        [combos.get(tuple(int(m) for m in modes[i]), own_x[i]) for i in range(len(modes))]
    )
    r1, r2 = rng.random((2, *swarm.x.shape))
    x, v = pso_step(swarm.x, swarm.v, own_x, p_best, r1, r2, periodic, prm)
    return replace(swarm, x=x, v=v, modes=modes, own_x=own_x, own_f=own_f)


def paper_pso(
    evaluate: Evaluate,
    n_joints: int,
    periodic: np.ndarray,
    allowed: tuple[int, ...],
    particles: int,
    iterations: int,
    rng: np.random.Generator,
    prm: PSOParams | None = None,
    schedule: MutationSchedule | None = None,
    progress: Callable[[int, float], None] | None = None,
) -> OptResult:
    """The paper's two-layer PSO for ``iterations`` x ``particles`` evaluations (the same
    signature and result as the other optimisers)."""
    prm = prm or PSOParams()
    schedule = schedule or MutationSchedule()
    allowed = tuple(sorted(allowed))
    swarm = initial_swarm(allowed, particles, n_joints, len(periodic), rng)
    history: list[float] = []
    for it in range(iterations):
        f = np.asarray(evaluate(swarm.modes, swarm.x), dtype=np.float64)
        swarm = paper_record(swarm, f)
        history.append(swarm.best_f)
        if progress is not None:
            progress(it, swarm.best_f)
        if it == iterations - 1:
            break
        probs = schedule.probabilities(it / max(iterations - 1, 1))
        swarm = paper_update(swarm, allowed, probs, periodic, prm, rng)
    return OptResult(
        modes=swarm.best_modes.copy(),
        u=swarm.best_u.copy(),
        fitness=swarm.best_f,
        history=history,
        evaluations=particles * iterations,
        combinations=len(swarm.combo_best),
    )
