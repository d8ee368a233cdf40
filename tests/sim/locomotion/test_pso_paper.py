"""The paper's two-layer PSO (sim.locomotion.pso_paper): uniform initial modes, per-joint
mutation, a pure update, seeded reproducibility."""

from __future__ import annotations

import itertools

import numpy as np

from sim.locomotion.cpg import LOCKED, OSCILLATION, ROTATION
from sim.locomotion.gait import SETTINGS, Layout
from sim.locomotion.pso import PSOParams, initial_modes, wrapped_diff
from sim.locomotion.pso_paper import (
    initial_swarm,
    paper_pso,
    paper_record,
    paper_update,
    uniform_modes,
)

HYBRID = SETTINGS["hybrid"]
LAYOUT = Layout(4, 3)


def _toy(periodic: np.ndarray):
    target_modes = np.array([OSCILLATION, ROTATION, OSCILLATION, LOCKED])
    target_u = np.linspace(0.2, 0.8, LAYOUT.dim)

    def f(modes: np.ndarray, u: np.ndarray) -> np.ndarray:
        d = wrapped_diff(u, target_u, periodic)
        return (modes == target_modes).mean(axis=1) * np.exp(-4.0 * (d**2).sum(axis=1))

    return f


def test_initial_modes_uniform_over_all_combinations():
    rng = np.random.default_rng(3)
    modes = uniform_modes(HYBRID, 81_000, 4, rng)
    combos = {c: 0 for c in itertools.product(sorted(HYBRID), repeat=4)}
    for row in modes:
        combos[tuple(int(m) for m in row)] += 1
    counts = np.array(list(combos.values()))
    # 81 combinations, 1000 expected each: a chi-square far below its 0.1 % point (80 dof: 124)
    assert len(counts) == 81 and counts.min() > 850
    assert ((counts - 1000.0) ** 2 / 1000.0).sum() < 124
    # ours starts the swarm in the pure combinations: not this distribution
    ours = initial_modes(HYBRID, 1000, 4, 1.0, np.random.default_rng(3), 3.0)
    assert len({tuple(r) for r in ours.tolist()}) <= 2


def test_initial_swarm_one_mode_setting_and_no_best_yet():
    s = initial_swarm(SETTINGS["oscillation"], 20, 4, LAYOUT.dim, np.random.default_rng(0))
    assert (s.modes == OSCILLATION).all() and s.best_f == -np.inf and s.combo_best == ()


def test_same_seed_same_result_other_seed_other_result():
    periodic = LAYOUT.periodic()
    runs = [
        paper_pso(_toy(periodic), 4, periodic, HYBRID, 12, 15, np.random.default_rng(seed))
        for seed in (5, 5, 6)
    ]
    a, b, c = runs
    assert a.fitness == b.fitness and a.history == b.history
    np.testing.assert_array_equal(a.u, b.u)
    np.testing.assert_array_equal(a.modes, b.modes)
    assert a.history != c.history
    assert a.evaluations == 12 * 15 and a.history == sorted(a.history)
    assert a.combinations > 1


def test_update_is_pure_and_restarts_own_best_of_movers():
    periodic = LAYOUT.periodic()
    rng = np.random.default_rng(1)
    s0 = initial_swarm(HYBRID, 30, 4, LAYOUT.dim, rng)
    s1 = paper_record(s0, _toy(periodic)(s0.modes, s0.x))
    frozen = {k: np.copy(getattr(s1, k)) for k in ("x", "v", "modes", "own_x", "own_f")}
    s2 = paper_update(s1, HYBRID, (0.5, 0.0, 0.0), periodic, PSOParams(), rng)
    for k, v in frozen.items():
        np.testing.assert_array_equal(getattr(s1, k), v)
    moved = (s2.modes != s1.modes).any(axis=1)
    assert moved.any() and (~moved).any()
    assert np.isneginf(s2.own_f[moved]).all() and np.isfinite(s2.own_f[~moved]).all()
    # the same input and generator state give the same swarm
    s3 = paper_update(s1, HYBRID, (0.5, 0.0, 0.0), periodic, PSOParams(), np.random.default_rng(9))
    s4 = paper_update(s1, HYBRID, (0.5, 0.0, 0.0), periodic, PSOParams(), np.random.default_rng(9))
    np.testing.assert_array_equal(s3.x, s4.x)
    np.testing.assert_array_equal(s3.modes, s4.modes)


def test_per_joint_mutation_rate():
    periodic = LAYOUT.periodic()
    rng = np.random.default_rng(2)
    s = paper_record(initial_swarm(HYBRID, 4000, 4, LAYOUT.dim, rng), np.zeros(4000))
    out = paper_update(s, HYBRID, (0.2, 0.0, 0.0), periodic, PSOParams(), rng)
    # each joint independently: 20 % of the joints change, so 1 - 0.8^4 of the particles move
    assert abs((out.modes != s.modes).mean() - 0.2) < 0.01
    assert abs((out.modes != s.modes).any(axis=1).mean() - (1 - 0.8**4)) < 0.02
