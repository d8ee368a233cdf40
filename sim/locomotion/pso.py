"""The paper's two-layer particle swarm (section V.C; docs/locomotion.md, "Optimiser").

Inner layer: a constriction PSO (eq. 6) on the continuous parameters, one swarm per combination
of joint modes: a particle is pulled toward its own best since it joined its combination and
toward that combination's best. Outer layer: after each iteration every joint of every particle
may mutate its mode, with exploration probability Pe (to another allowed mode, sigmoid falling),
local Pl (to the mode in the particle's best-ever combination, Gaussian bump) and global Pg (to the
mode in the swarm's best combination, sigmoid rising) over the run (Fig. 9). The paper gives the
curves' shapes, not their numbers; ours are in ``MutationSchedule``. A particle that changes
combination keeps its position and velocity; its own best restarts there, and while its new
combination has no best yet its social pull is toward the swarm's best parameters.

The search space is the unit cube of sim.locomotion.gait.Layout; angle dimensions wrap (shortest difference).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from sim.locomotion.cpg import LOCKED as LOCKED_MODE
from sim.locomotion.cpg import OSCILLATION as OSC_MODE


def _sigmoid(z: np.ndarray | float) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-np.asarray(z, dtype=np.float64)))


@dataclass(frozen=True)
class MutationSchedule:
    """Per-joint mutation probabilities over run progress s in [0, 1] (Fig. 9)."""

    pe_max: float = 0.1
    """Exploration probability at the start."""
    pe_mid: float = 0.35
    """Progress at which Pe has fallen to half."""
    pl_max: float = 0.1
    """Peak of the local probability."""
    pl_mid: float = 0.5
    """Progress of the local peak."""
    pl_width: float = 0.15
    """Standard deviation of the local bump (progress units)."""
    pg_max: float = 0.3
    """Global probability at the end."""
    pg_mid: float = 0.6
    """Progress at which Pg has risen to half."""
    steepness: float = 0.08
    """Sigmoid scale (progress units)."""

    def probabilities(self, s: float) -> tuple[float, float, float]:
        """(Pe, Pl, Pg) at progress ``s``."""
        pe = self.pe_max * float(_sigmoid(-(s - self.pe_mid) / self.steepness))
        pl = self.pl_max * float(np.exp(-0.5 * ((s - self.pl_mid) / self.pl_width) ** 2))
        pg = self.pg_max * float(_sigmoid((s - self.pg_mid) / self.steepness))
        return pe, pl, pg


@dataclass(frozen=True)
class PSOParams:
    """Constants of eq. 6 (Clerc's constriction)."""

    k: float = 0.729
    """Constriction factor K."""
    c1: float = 2.05
    """Pull toward the particle's best."""
    c2: float = 2.05
    """Pull toward the combination's best."""
    vmax: float = 0.3
    """Velocity clamp per dimension (unit-cube units per iteration)."""


def wrapped_diff(a: np.ndarray, b: np.ndarray, periodic: np.ndarray) -> np.ndarray:
    """a - b, taking the shortest way round (period 1) in the periodic dimensions."""
    d = a - b
    return np.where(periodic, np.mod(d + 0.5, 1.0) - 0.5, d)


def pso_step(
    x: np.ndarray,
    v: np.ndarray,
    p_own: np.ndarray,
    p_best: np.ndarray,
    r1: np.ndarray,
    r2: np.ndarray,
    periodic: np.ndarray,
    prm: PSOParams,
) -> tuple[np.ndarray, np.ndarray]:
    """Eq. 6 for a batch (P, D): new (x, v). Non-periodic dims are clipped to [0, 1] (and their
    velocity zeroed there); periodic ones wrap into [0, 1)."""
    v = prm.k * (
        v
        + prm.c1 * r1 * wrapped_diff(p_own, x, periodic)
        + prm.c2 * r2 * wrapped_diff(p_best, x, periodic)
    )
    v = np.clip(v, -prm.vmax, prm.vmax)
    x = x + v
    out = (x < 0) | (x > 1)
    x = np.where(periodic, np.mod(x, 1.0), np.clip(x, 0.0, 1.0))
    v = np.where(out & ~periodic, 0.0, v)
    return x, v


def initial_modes(
    allowed: tuple[int, ...],
    particles: int,
    n_joints: int,
    pure_share: float,
    rng: np.random.Generator,
    osc_weight: float = 1.0,
) -> np.ndarray:
    """(P, J) starting modes: ``pure_share`` of the particles start in the uniform combinations
    (every joint oscillating, or every joint rotating: the pure settings the hybrid one
    contains), oscillation weighted ``osc_weight`` : 1 against rotation; the rest uniform over
    all combinations (the paper's initialisation)."""
    allowed_arr = np.array(sorted(allowed))
    modes = allowed_arr[rng.integers(0, len(allowed_arr), (particles, n_joints))]
    pure = [int(m) for m in allowed_arr if m != LOCKED_MODE]  # all-locked cannot move
    if len(allowed_arr) > 1 and pure:
        n_pure = int(round(pure_share * particles))
        w = np.array([osc_weight if m == OSC_MODE else 1.0 for m in pure])
        counts = np.floor(w / w.sum() * n_pure + 0.5).astype(int)
        start = 0
        for m, c in zip(pure, counts, strict=True):
            modes[start : start + c] = m
            start += c
    return modes


def mutate_modes(
    modes: np.ndarray,
    allowed: tuple[int, ...],
    local: np.ndarray,
    best: np.ndarray,
    probs: tuple[float, float, float],
    rng: np.random.Generator,
    per_particle: bool = False,
) -> np.ndarray:
    """Outer layer: mutate the modes (P, J) of the particles by (Pe, Pl, Pg).

    Per joint (``per_particle`` False): each joint independently takes another allowed mode
    (Pe), its mode in ``local`` (P, J) (Pl) or in ``best`` (J,) (Pg). Per particle: each particle
    with Pe changes one random joint to another allowed mode, with Pl moves to its ``local``
    combination, with Pg to the ``best`` one."""
    if len(allowed) == 1:
        return modes.copy()
    pe, pl, pg = probs
    allowed_arr = np.array(allowed)
    if per_particle:
        p, j = modes.shape
        u = rng.random(p)
        joint = rng.integers(0, j, p)
        pick = rng.integers(0, len(allowed) - 1, p)
        cur_idx = np.searchsorted(allowed_arr, modes[np.arange(p), joint])
        other = allowed_arr[np.where(pick >= cur_idx, pick + 1, pick)]
        out = modes.copy()
        ex = u < pe
        out[np.nonzero(ex)[0], joint[ex]] = other[ex]
        lo = (u >= pe) & (u < pe + pl)
        out[lo] = local[lo]
        gl = (u >= pe + pl) & (u < pe + pl + pg)
        out[gl] = best[None, :]
        return out
    u = rng.random(modes.shape)
    # exploration: a uniformly chosen allowed mode other than the current one
    pick = rng.integers(0, len(allowed) - 1, modes.shape)
    cur_idx = np.searchsorted(allowed_arr, modes)
    other = allowed_arr[np.where(pick >= cur_idx, pick + 1, pick)]
    out = np.where(u < pe, other, modes)
    out = np.where((u >= pe) & (u < pe + pl), local, out)
    out = np.where((u >= pe + pl) & (u < pe + pl + pg), best[None, :], out)
    return out


Evaluate = Callable[[np.ndarray, np.ndarray], np.ndarray]
"""evaluate(modes (P, J), u (P, D)) -> fitness (P,), larger is better."""


@dataclass
class OptResult:
    """Best gait found by a run and its trace."""

    modes: np.ndarray
    u: np.ndarray
    fitness: float
    history: list[float] = field(default_factory=list)
    """Best fitness so far after each iteration."""
    evaluations: int = 0
    combinations: int = 0
    """Distinct mode combinations visited."""


Combination = tuple[int, ...]
"""One mode per joint."""


def _combination(modes: np.ndarray) -> Combination:
    return tuple(int(m) for m in modes)


class _Swarm:
    """two_layer_pso's particles and what they know: positions and velocities, modes, own bests
    (per combination too, with ``memory``), the combinations' bests and the run's best."""

    def __init__(
        self,
        n_joints: int,
        dim: int,
        allowed: tuple[int, ...],
        particles: int,
        rng: np.random.Generator,
        pure_share: float,
        osc_weight: float,
    ) -> None:
        self.particles = particles
        self.x = rng.random((particles, dim))
        self.v = rng.uniform(-0.1, 0.1, (particles, dim))
        self.modes = initial_modes(allowed, particles, n_joints, pure_share, rng, osc_weight)
        self.own_x = self.x.copy()
        self.own_f = np.full(particles, -np.inf)
        self.mem: list[dict[Combination, tuple[float, np.ndarray]]] = [{} for _ in range(particles)]
        self.on_trial = np.zeros(particles, dtype=bool)
        self.prev_modes = self.modes.copy()
        self.prev_f = np.full(particles, -np.inf)
        self.hist_modes = self.modes.copy()
        self.hist_f = np.full(particles, -np.inf)
        self.combo_best: dict[Combination, tuple[float, np.ndarray]] = {}
        self.best = OptResult(modes=self.modes[0].copy(), u=self.x[0].copy(), fitness=-np.inf)

    def record(self, f: np.ndarray, memory: bool) -> None:
        """Take in the fitness ``f`` (P,) of the particles where they stand."""
        x, modes, best = self.x, self.modes, self.best
        best.evaluations += self.particles
        better = f > self.own_f
        self.own_x[better], self.own_f[better] = x[better], f[better]
        if memory:
            for i in np.nonzero(better)[0]:
                self.mem[i][_combination(modes[i])] = (float(f[i]), x[i].copy())
        hbetter = f > self.hist_f
        self.hist_modes[hbetter], self.hist_f[hbetter] = modes[hbetter], f[hbetter]
        for i in range(self.particles):
            key = _combination(modes[i])
            if key not in self.combo_best or f[i] > self.combo_best[key][0]:
                self.combo_best[key] = (float(f[i]), x[i].copy())
            if f[i] > best.fitness:
                best.fitness, best.modes, best.u = float(f[i]), modes[i].copy(), x[i].copy()
        best.history.append(best.fitness)

    def change_modes(
        self,
        f: np.ndarray,
        allowed: tuple[int, ...],
        probs: tuple[float, float, float],
        rng: np.random.Generator,
        per_particle: bool,
        elitism: bool,
        trial: bool,
        memory: bool,
    ) -> None:
        """The outer layer: move particles between combinations."""
        modes = self.modes
        new_modes = mutate_modes(
            modes, allowed, self.hist_modes, self.best.modes, probs, rng, per_particle
        )
        back = self.on_trial & (
            f <= self.prev_f
        )  # failed explorations go back where they came from
        new_modes[back] = self.prev_modes[back]
        if elitism:
            new_modes[int(np.argmax(self.own_f))] = modes[int(np.argmax(self.own_f))]
        moved = (new_modes != modes).any(axis=1)
        explored = (
            moved
            & ~back
            & (new_modes != self.hist_modes).any(axis=1)
            & (new_modes != self.best.modes[None, :]).any(axis=1)
        )
        on_trial = explored & trial
        self.on_trial = on_trial
        self.prev_modes[on_trial], self.prev_f[on_trial] = modes[on_trial], self.own_f[on_trial]
        self.modes = modes = new_modes
        self.own_x[moved], self.own_f[moved] = self.x[moved], -np.inf
        if memory:
            for i in np.nonzero(moved)[0]:
                known = self.mem[i].get(_combination(modes[i]))
                if known is not None:
                    self.own_f[i], self.own_x[i] = known[0], known[1]

    def pso_step(
        self, periodic: np.ndarray, prm: PSOParams, rng: np.random.Generator, lone_pull: bool
    ) -> None:
        """The inner layer: one constriction PSO per combination. A particle alone in its
        combination would be pulled only toward itself (its own best is the combination's), so
        its velocity would just decay: it and a combination with no best yet follow the swarm's
        best."""
        keys = [_combination(self.modes[i]) for i in range(self.particles)]
        members: dict[Combination, int] = {}
        for k in keys:
            members[k] = members.get(k, 0) + 1
        combo_best = self.combo_best
        p_best = np.array(
            [
                combo_best[k][1]
                if k in combo_best and (members[k] > 1 or not lone_pull)
                else self.best.u
                for k in keys
            ]
        )
        r1, r2 = rng.random((2, self.particles, len(periodic)))
        self.x, self.v = pso_step(self.x, self.v, self.own_x, p_best, r1, r2, periodic, prm)


def two_layer_pso(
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
    pure_share: float = 1.0,
    elitism: bool = True,
    per_particle: bool = True,
    osc_weight: float = 3.0,
    lone_pull: bool = True,
    memory: bool = True,
    trial: bool = True,
) -> OptResult:
    """Run the two-layer PSO for ``iterations`` x ``particles`` evaluations.

    ``pure_share``: share of the particles started in the uniform mode combinations,
    oscillation weighted ``osc_weight`` : 1 against rotation (``initial_modes``; the paper starts
    all uniformly: ``pure_share=0``); with ``elitism`` the particle that holds the swarm's best is
    not mutated, so the best combination always keeps a particle searching it;
    ``per_particle``: mutation probabilities per particle, exploration changing one joint (the
    paper's per-joint probabilities: False). The defaults are what found the faster gaits for
    PER and SRZ in our physics (docs/locomotion.md); with ``memory`` a particle that returns to
    a combination it has searched before gets back its own best there (it rejoins that
    combination's PSO with what it knew), instead of restarting from where it stands; with
    ``trial`` an exploration move (Pe) is a trial: a particle whose first score in the new
    combination is not above its own best in the old one goes back there (the local mutation Pl
    toward its best combination, taken at once after a failed exploration)."""
    prm = prm or PSOParams()
    schedule = schedule or MutationSchedule()
    allowed = tuple(sorted(allowed))
    swarm = _Swarm(n_joints, len(periodic), allowed, particles, rng, pure_share, osc_weight)
    for it in range(iterations):
        f = np.asarray(evaluate(swarm.modes, swarm.x), dtype=np.float64)
        swarm.record(f, memory)
        if progress is not None:
            progress(it, swarm.best.fitness)
        if it == iterations - 1:
            break
        s = it / max(iterations - 1, 1)
        probs = schedule.probabilities(s)
        swarm.change_modes(f, allowed, probs, rng, per_particle, elitism, trial, memory)
        swarm.pso_step(periodic, prm, rng, lone_pull)
    swarm.best.combinations = len(swarm.combo_best)
    return swarm.best
