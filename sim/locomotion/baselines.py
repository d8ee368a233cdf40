"""Baselines at the same evaluation budget as the PSO: CMA-ES (``cma``) and random search.

Joint modes are searched by both through J extra unit-cube dimensions when a setting allows more
than one mode: value v in [0, 1] picks allowed mode floor(v * n_modes) (a standard relaxation).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from sim.locomotion.pso import Evaluate, OptResult


def decode_modes(z: np.ndarray, allowed: tuple[int, ...]) -> np.ndarray:
    """(P, J) modes from relaxed mode coordinates z (P, J) in [0, 1]."""
    allowed_arr = np.array(sorted(allowed))
    idx = np.clip((np.asarray(z) * len(allowed_arr)).astype(int), 0, len(allowed_arr) - 1)
    return allowed_arr[idx]


def _split(z: np.ndarray, n_joints: int, dim: int, allowed: tuple[int, ...]):
    u = z[:, :dim]
    if len(allowed) == 1:
        modes = np.full((z.shape[0], n_joints), allowed[0])
    else:
        modes = decode_modes(z[:, dim:], allowed)
    return modes, u


def cmaes(
    evaluate: Evaluate,
    n_joints: int,
    periodic: np.ndarray,
    allowed: tuple[int, ...],
    particles: int,
    iterations: int,
    rng: np.random.Generator,
    sigma0: float = 0.25,
    progress: Callable[[int, float], None] | None = None,
) -> OptResult:
    """CMA-ES with population ``particles`` for ``iterations`` generations, maximising."""
    import cma  # here, not at the top: importing it loads matplotlib (1.3 s on two cores)

    dim = len(periodic)
    n = dim + (n_joints if len(allowed) > 1 else 0)
    opts = {
        "popsize": particles,
        "bounds": [0.0, 1.0],
        "seed": int(rng.integers(1, 2**31 - 1)),
        "verbose": -9,
        "maxiter": iterations,
        "tolfun": 0,
        "tolx": 0,
        "tolstagnation": 10**9,
        "tolflatfitness": 10**9,
    }
    es = cma.CMAEvolutionStrategy(rng.random(n), sigma0, opts)
    best = OptResult(modes=np.zeros(n_joints, int), u=np.zeros(dim), fitness=-np.inf)
    for it in range(iterations):
        z = np.clip(np.array(es.ask()), 0.0, 1.0)
        modes, u = _split(z, n_joints, dim, allowed)
        f = np.asarray(evaluate(modes, u), dtype=np.float64)
        best.evaluations += len(f)
        es.tell(list(z), list(-f))
        i = int(np.argmax(f))
        if f[i] > best.fitness:
            best.fitness, best.modes, best.u = float(f[i]), modes[i].copy(), u[i].copy()
        best.history.append(best.fitness)
        if progress is not None:
            progress(it, best.fitness)
    return best


def random_search(
    evaluate: Evaluate,
    n_joints: int,
    periodic: np.ndarray,
    allowed: tuple[int, ...],
    particles: int,
    iterations: int,
    rng: np.random.Generator,
    progress: Callable[[int, float], None] | None = None,
) -> OptResult:
    """Uniform random gaits, ``particles`` per iteration."""
    dim = len(periodic)
    best = OptResult(modes=np.zeros(n_joints, int), u=np.zeros(dim), fitness=-np.inf)
    for it in range(iterations):
        u = rng.random((particles, dim))
        modes = np.array(allowed)[rng.integers(0, len(allowed), (particles, n_joints))]
        f = np.asarray(evaluate(modes, u), dtype=np.float64)
        best.evaluations += len(f)
        i = int(np.argmax(f))
        if f[i] > best.fitness:
            best.fitness, best.modes, best.u = float(f[i]), modes[i].copy(), u[i].copy()
        best.history.append(best.fitness)
        if progress is not None:
            progress(it, best.fitness)
    return best
