"""Locomotion benchmark: our evaluation path against raw batched MuJoCo, CPG share, optimisations.

Prints, for a metamodule (PER) and Quad6:
- evaluations/s of the whole path (CPG targets, speed limit, segmented rollout, fitness) with
  early stopping off, and of raw ``mujoco.rollout`` on the same model, the same episodes and the
  same controls (one uninterrupted call, or the same segments: the faster); the ratio (median of 7 interleaved repeats, min-max) by wall time and by CPU time, side by side;
- the CPG's share of the path's time (the fused CPG segments exactly as ``evaluate`` runs them);
- the path with early stopping of collided episodes on (what the optimiser uses), and the share
  of physics steps it saved on these random gaits;
- the wall time of one 50 x 100 two-layer PSO optimisation (hybrid setting), validation included.

- the physics step check: the same random gaits at steps 0.002 ... 0.01 s, speeds correlated
  against 0.004 s.

``--quick`` shrinks the optimisations to 10 x 5 and the step check to 20 gaits (a smoke run).
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from sim.locomotion.cpg import cpg_program, initial_state, run_segment
from sim.locomotion.evaluate import Evaluator
from sim.locomotion.optimize import run_gait
from sim.locomotion.robots import get_robot
from sim.model_builder import PhysicsParams


def raw_segments(ev: Evaluator, states: np.ndarray, ctrl: np.ndarray) -> None:
    """Raw rollout of the episodes in the evaluator's time segments, states chained."""
    seg = ev.seg_control * ev.sub
    for a in range(0, ev.nstep, seg):
        _, states = ev.physics(states, ctrl[:, a : a + seg])


def cpg_segments(ev: Evaluator, modes: np.ndarray, u: np.ndarray, states: np.ndarray) -> None:
    """What the path computes besides the physics, segment by segment as ``evaluate`` does: CPG
    targets with the speed limit fused, expanded to the physics steps."""
    amp, off, psi = ev.layout.decode(u)
    prog = cpg_program(ev.net, modes, amp, off, psi)
    cpg = initial_state(len(modes), ev.net.n)
    cur = states[:, 1 + ev.hinge_qpos]
    cdt = ev.sub * ev.model.opt.timestep
    for k0 in range(0, ev.ncontrol, ev.seg_control):
        kn = min(ev.seg_control, ev.ncontrol - k0)
        lim, cpg, cur = run_segment(prog, cpg, cdt, kn, (cur, ev.robot.joint_speed))
        np.repeat(lim, ev.sub, axis=1)


def throughput(robot_name: str, batch: int = 50, repeats: int = 7, nthread: int = 2) -> dict:
    """Side by side, interleaved, ``repeats`` times: our path without and with early stopping,
    and raw rollout of the same episodes with the targets precomputed, both as one uninterrupted
    call and in the path's segments (the faster of the two is the baseline)."""
    robot = get_robot(robot_name)
    rng = np.random.default_rng(0)
    with (
        Evaluator(robot, nthread=nthread, early_stop=False) as ev,
        Evaluator(robot, nthread=nthread) as ev_stop,
    ):
        gaits = [
            (rng.integers(0, 3, (batch, robot.n_joints)), rng.random((batch, ev.layout.dim)))
            for _ in range(repeats)
        ]
        states = ev.initial_states(batch)
        ctrls = [ev.targets(m, u, states) for m, u in gaits]
        ev.evaluate(*gaits[0])  # warm up the pools
        ev_stop.evaluate(*gaits[0])
        ratio, ratio_stop, share, ours, raw, stop, saved = [], [], [], [], [], [], []
        best_ours = best_raw = np.inf
        cpu_ratio = []
        for (m, u), ctrl in zip(gaits, ctrls, strict=True):
            t0, c0 = time.perf_counter(), time.process_time()
            ev.evaluate(m, u)
            t_ours, c_ours = time.perf_counter() - t0, time.process_time() - c0
            t0, c0 = time.perf_counter(), time.process_time()
            ev.physics(states, ctrl)  # raw batched MuJoCo: rollout only, same episodes
            t_raw, c_raw = time.perf_counter() - t0, time.process_time() - c0
            t0, c0 = time.perf_counter(), time.process_time()
            raw_segments(ev, states, ctrl)  # raw, in the path's segments: no CPG, no fitness
            t_seg, c_seg = time.perf_counter() - t0, time.process_time() - c0
            cpu_ratio.append(min(c_raw, c_seg) / c_ours)
            t0 = time.perf_counter()
            res = ev_stop.evaluate(m, u)
            t_stop = time.perf_counter() - t0
            t0 = time.perf_counter()
            cpg_segments(ev, m, u, states)
            t_cpg = time.perf_counter() - t0
            t_raw = min(t_raw, t_seg)  # the faster way to run the raw physics is the baseline
            best_ours, best_raw = min(best_ours, t_ours), min(best_raw, t_raw)
            ratio.append(t_raw / t_ours)
            ratio_stop.append(t_raw / t_stop)
            share.append(t_cpg / t_ours)
            ours.append(batch / t_ours)
            raw.append(batch / t_raw)
            stop.append(batch / t_stop)
            saved.append(1.0 - res.steps.sum() / (batch * ev.nstep))
        med = np.median
        return {
            "robot": robot_name,
            "episode_s": ev.episode.duration,
            "steps": ev.nstep,
            "ours_eval_s": med(ours),
            "raw_eval_s": med(raw),
            "stop_eval_s": med(stop),
            "ratio": med(ratio),
            "ratio_min": min(ratio),
            "ratio_max": max(ratio),
            "ratio_best": best_raw / best_ours,
            "ratio_cpu": med(cpu_ratio),
            "ratio_stop": med(ratio_stop),
            "steps_saved": med(saved),
            "cpg_share": med(share),
        }


def timestep_check(robot_name: str, n: int, steps=(0.002, 0.004, 0.005, 0.02 / 3, 0.01)) -> None:
    """The same ``n`` random gaits at several physics steps: collisions and speeds against 0.004 s
    (the step used before): does the step change the physics beyond its own chaos?"""
    robot = get_robot(robot_name)
    rng = np.random.default_rng(5)
    modes = rng.integers(0, 3, (n, robot.n_joints))
    u = rng.random((n, 2 * robot.n_joints + len(robot.edges)))
    res = {}
    for dt in steps:
        with Evaluator(robot, PhysicsParams(timestep=dt)) as ev:
            res[dt] = ev.evaluate(modes, u)
    ref = res[0.004]
    for dt, r in res.items():
        ok = ~ref.collided & ~r.collided
        corr = float(np.corrcoef(r.speed[ok], ref.speed[ok])[0, 1])
        print(
            f"{robot_name:7s} step {dt:.5f} s: collided {r.collided.mean():4.0%} "
            f"(same as 0.004 s: {np.mean(r.collided == ref.collided):4.0%}), mean speed "
            f"{r.speed[ok].mean() * 100:5.2f} cm/s, correlation with 0.004 s {corr:.3f}",
            flush=True,
        )


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="10 x 5 optimisations")
    ap.add_argument("--no-throughput", action="store_true")
    ap.add_argument("--no-optimisation", action="store_true")
    ap.add_argument("--no-timestep", action="store_true", help="skip the physics step check")
    ap.add_argument("--robots", nargs="+", default=["PER", "quad6"])
    args = ap.parse_args()
    particles, iterations = (10, 5) if args.quick else (50, 100)
    if not args.no_throughput:
        print("evaluation throughput, 2 threads, batches of 50 random hybrid gaits, 7 repeats")
        print(
            "(ratio: median of the paired wall-time ratios; best: ratio of the fastest times; "
            "CPU: median ratio of the process CPU times, which the machine's load hardly changes)"
        )
        print(
            f"{'robot':7s} {'raw ev/s':>9s} {'ours ev/s':>10s} {'ratio':>7s} {'(min-max)':>13s}"
            f" {'best':>6s} {'CPU':>6s}"
            f" {'CPG share':>9s} {'+early stop ev/s':>17s} {'ratio':>7s} {'steps saved':>11s}"
        )
    for name in [] if args.no_throughput else args.robots:
        r = throughput(name)
        print(
            f"{name:7s} {r['raw_eval_s']:9.1f} {r['ours_eval_s']:10.1f} {r['ratio']:7.1%} "
            f"({r['ratio_min']:5.1%}-{r['ratio_max']:5.1%}) {r['ratio_best']:6.1%} "
            f"{r['ratio_cpu']:6.1%} "
            f"{r['cpg_share']:9.1%} "
            f"{r['stop_eval_s']:17.1f} {r['ratio_stop']:7.1%} {r['steps_saved']:11.1%}"
            f"   ({r['episode_s']} s episodes, {r['steps']} steps)",
            flush=True,
        )
    if not args.no_timestep:
        print("\nphysics step: the same random gaits (100 PER, 60 Quad6) at several steps")
        timestep_check("PER", 20 if args.quick else 100)
        timestep_check("quad6", 20 if args.quick else 60)
    if not args.no_optimisation:
        print(f"\none {particles} x {iterations} optimisation (two-layer PSO, hybrid), wall time:")
    for name in [] if args.no_optimisation else args.robots:
        t0 = time.perf_counter()
        c0 = time.process_time()

        def progress(it: int, best: float, t0: float = t0, name: str = name) -> None:
            if (it + 1) % 10 == 0:
                el = time.perf_counter() - t0
                print(
                    f"  {name} iteration {it + 1}: {el:6.1f} s, best {best * 100:.2f} cm/s",
                    flush=True,
                )

        rec = run_gait(name, "hybrid", "pso", particles, iterations, seed=0, progress=progress)
        wall = time.perf_counter() - t0
        cpu = time.process_time() - c0
        v = rec["validated"]
        print(
            f"{name:7s} {wall:7.1f} s wall, {cpu:7.1f} s CPU (/2 = {cpu / 2:.0f} s on two free "
            f"cores)  validated {v['mean_cm_s']:.2f} +- {v['spread_cm_s']:.2f} "
            f"cm/s, {rec['diverged_episodes']} diverged episodes",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
