"""The two-layer PSO, its mutation schedule, the baselines, and seeded reproducibility."""

from __future__ import annotations

import numpy as np
import pytest

from sim.locomotion.baselines import cmaes, decode_modes, random_search
from sim.locomotion.cpg import LOCKED, OSCILLATION, ROTATION
from sim.locomotion.gait import SETTINGS, Layout
from sim.locomotion.optimize import replay, run_gait
from sim.locomotion.pso import (
    MutationSchedule,
    PSOParams,
    initial_modes,
    mutate_modes,
    pso_step,
    two_layer_pso,
    wrapped_diff,
)

HYBRID = SETTINGS["hybrid"]
PAPER_SCHEDULE = MutationSchedule(pe_max=0.25, pl_max=0.15, pg_mid=0.7)


def _toy(target_modes, target_u, periodic):
    """Fitness peaked at one mode combination and one point; other combos are worse."""

    def f(modes, u):
        d = wrapped_diff(u, target_u, periodic)
        match = (modes == target_modes).mean(axis=1)
        return match * np.exp(-4.0 * (d**2).sum(axis=1))

    return f


def test_schedule_explores_early_and_converges_late():
    s = MutationSchedule()
    pe = [s.probabilities(x)[0] for x in (0.0, 0.5, 1.0)]
    pl = [s.probabilities(x)[1] for x in (0.0, 0.5, 1.0)]
    pg = [s.probabilities(x)[2] for x in (0.0, 0.5, 1.0)]
    assert pe[0] > pe[1] > pe[2] and pg[0] < pg[1] < pg[2]
    assert pl[1] > pl[0] and pl[1] > pl[2]
    assert all(sum(s.probabilities(x)) <= 1 for x in np.linspace(0, 1, 21))


def test_mutation_targets():
    rng = np.random.default_rng(0)
    modes = np.full((2000, 6), OSCILLATION)
    local = np.full((2000, 6), ROTATION)
    best = np.full(6, LOCKED)
    out = mutate_modes(modes, HYBRID, local, best, (0.2, 0.3, 0.1), rng)
    frac = [(out == m).mean() for m in (OSCILLATION, ROTATION, LOCKED)]
    # kept 40 %; explore 20 % split over the two others; local 30 %; global 10 %
    np.testing.assert_allclose(frac, [0.4, 0.1 + 0.3, 0.1 + 0.1], atol=0.02)
    assert (mutate_modes(modes, (OSCILLATION,), local, best, (1, 0, 0), rng) == modes).all()


def test_per_particle_mutation_moves_one_joint_or_whole_combinations():
    rng = np.random.default_rng(0)
    modes = np.full((3000, 6), OSCILLATION)
    local = np.full((3000, 6), ROTATION)
    best = np.full(6, LOCKED)
    out = mutate_modes(modes, HYBRID, local, best, (0.2, 0.3, 0.1), rng, per_particle=True)
    changed = (out != modes).sum(axis=1)
    np.testing.assert_allclose((changed == 1).mean(), 0.2, atol=0.025)  # explore: one joint
    np.testing.assert_allclose((out == ROTATION).all(axis=1).mean(), 0.3, atol=0.025)
    np.testing.assert_allclose((out == LOCKED).all(axis=1).mean(), 0.1, atol=0.02)
    np.testing.assert_allclose((changed == 0).mean(), 0.4, atol=0.025)


def test_initial_modes_seed_the_pure_settings():
    rng = np.random.default_rng(0)
    m = initial_modes(HYBRID, 40, 6, 0.5, rng, osc_weight=3.0)
    osc = (m == OSCILLATION).all(axis=1)
    rot = (m == ROTATION).all(axis=1)
    assert osc[:15].all() and rot[15:20].all()
    assert len({tuple(r) for r in m[20:]}) > 15  # the rest uniform over the 729 combinations
    hr = initial_modes(SETTINGS["hybrid-rotation"], 10, 6, 0.5, rng)
    assert (hr[:5] == ROTATION).all() and set(hr.ravel()) <= {ROTATION, LOCKED}
    assert (initial_modes(SETTINGS["oscillation"], 10, 6, 0.5, rng) == OSCILLATION).all()


def test_elitism_keeps_the_best_combination_searched():
    layout = Layout(4, 3)
    periodic = layout.periodic()
    target_modes = np.array([OSCILLATION, LOCKED, ROTATION, OSCILLATION])
    f0 = _toy(target_modes, np.full(layout.dim, 0.5), periodic)

    def kept(elitism: bool, seed: int = 0, **kw) -> bool:
        calls = []

        def f(modes, u):
            fit = f0(modes, u)
            calls.append((modes.copy(), fit))
            return fit

        two_layer_pso(
            f, 4, periodic, HYBRID, 20, 30, np.random.default_rng(seed), elitism=elitism, **kw
        )
        best_f, best_m, ok = -1.0, None, True
        for modes, fit in calls:
            if best_m is not None:
                ok &= bool((modes == best_m).all(axis=1).any())
            i = int(np.argmax(fit))
            if fit[i] > best_f:
                best_f, best_m = fit[i], modes[i]
        return ok

    assert all(kept(True, seed) for seed in range(3))
    assert all(kept(True, seed, pure_share=0.0, trial=False) for seed in range(3))
    # without it the best combination is sometimes left empty (here with the paper's uniform
    # start and no trial explorations, which also keep particles in good combinations)
    assert not all(kept(False, seed, pure_share=0.0, trial=False) for seed in range(3))


def test_constriction_pso_converges_and_wraps_angles():
    rng = np.random.default_rng(1)
    periodic = np.array([False, True])
    x = rng.random((20, 2))
    v = np.zeros_like(x)
    target = np.array([[0.3, 0.98]])
    for _ in range(60):
        x, v = pso_step(
            x, v, x, np.repeat(target, 20, 0), *rng.random((2, 20, 2)), periodic, PSOParams()
        )
        assert (x >= 0).all() and (x <= 1).all()
    assert np.abs(wrapped_diff(x, target, periodic)).max() < 0.05


def test_two_layer_pso_finds_the_best_mode_combination():
    layout = Layout(4, 3)
    periodic = layout.periodic()
    rng = np.random.default_rng(2)
    target_modes = np.array([OSCILLATION, LOCKED, ROTATION, OSCILLATION])
    target_u = rng.random(layout.dim)
    f = _toy(target_modes, target_u, periodic)
    # the paper's variant: uniform start, per-joint mutation probabilities
    paper = dict(pure_share=0.0, per_particle=False, osc_weight=1.0, schedule=PAPER_SCHEDULE)
    runs = [
        two_layer_pso(f, 4, periodic, HYBRID, 30, 60, np.random.default_rng(s), **paper)
        for s in range(5)
    ]
    res = runs[0]
    assert res.evaluations == 1800 and len(res.history) == 60
    assert res.history == sorted(res.history)
    # a stochastic search: the best of 81 combinations is found in most runs, near the optimum
    found = [bool((r.modes == target_modes).all()) and r.fitness > 0.9 for r in runs]
    assert sum(found) >= 4, [(r.modes, r.fitness) for r in runs]
    again = two_layer_pso(f, 4, periodic, HYBRID, 30, 60, np.random.default_rng(0), **paper)
    assert again.fitness == res.fitness and (again.u == res.u).all()
    # the defaults (seeded in the pure settings, one-joint exploration) explore combinations
    # more slowly on this toy, whose optimum is a mixed combination, but still find it
    runs = [
        two_layer_pso(f, 4, periodic, HYBRID, 30, 60, np.random.default_rng(s)) for s in range(5)
    ]
    found = [bool((r.modes == target_modes).all()) and r.fitness > 0.9 for r in runs]
    assert sum(found) >= 1, [(r.modes, r.fitness) for r in runs]


def test_baselines_respect_the_budget_and_improve_on_a_toy():
    layout = Layout(4, 3)
    periodic = layout.periodic()
    target_modes = np.array([OSCILLATION, LOCKED, ROTATION, OSCILLATION])
    f = _toy(target_modes, np.full(layout.dim, 0.5), periodic)
    c = cmaes(f, 4, periodic, HYBRID, 20, 40, np.random.default_rng(4))
    r = random_search(f, 4, periodic, HYBRID, 20, 40, np.random.default_rng(4))
    assert c.evaluations == r.evaluations == 800
    assert c.fitness > 0.5 and r.fitness > 0
    assert set(decode_modes(np.linspace(0, 1, 9)[None], HYBRID).ravel()) == set(HYBRID)


@pytest.mark.slow
def test_a_real_run_is_reproducible_and_replays_to_the_same_number():
    from sim.locomotion.evaluate import EpisodeSpec

    ep = EpisodeSpec(duration=3.0, settle=1.0)
    a = run_gait("PER", "hybrid", "pso", particles=6, iterations=3, seed=5, episode=ep)
    b = run_gait("PER", "hybrid", "pso", particles=6, iterations=3, seed=5, episode=ep)
    for k in ("joints", "couplings", "u", "validated", "history_cm_s"):
        assert a[k] == b[k]
    assert a["evaluations"] == 18 and len(a["validated"]["starts_cm_s"]) == 10
    assert replay(a) == a["validated"]
    assert replay(a, nthread=1) == a["validated"]


def test_failed_explorations_go_back_and_keep_the_swarm_in_the_best_combination():
    """With trial explorations, a particle whose one-joint exploration scores below its own best
    returns at once: on a toy where every mixed combination is worse than all-oscillating, far
    more of the budget stays in the best combination than without."""
    layout = Layout(4, 3)
    periodic = layout.periodic()
    target_u = np.full(layout.dim, 0.5)

    def f_all_osc(modes, u):
        d = wrapped_diff(u, target_u, periodic)
        pure = (modes == OSCILLATION).all(axis=1)
        return np.where(pure, 1.0, 0.3) * np.exp(-4.0 * (d**2).sum(axis=1))

    def share_in_best(trial: bool, seed: int) -> float:
        seen = []

        def f(modes, u):
            seen.append((modes == OSCILLATION).all(axis=1))
            return f_all_osc(modes, u)

        res = two_layer_pso(
            f, 4, periodic, HYBRID, 20, 30, np.random.default_rng(seed), trial=trial
        )
        assert (res.modes == OSCILLATION).all()
        return float(np.concatenate(seen).mean())

    with_trial = [share_in_best(True, s) for s in range(4)]
    without = [share_in_best(False, s) for s in range(4)]
    assert np.mean(with_trial) > np.mean(without) + 0.05, (with_trial, without)
