"""Locomotion benchmark: our evaluation path against raw batched MuJoCo, CPG share, optimisations.

Prints, for a metamodule (PER) and Quad6:
- evaluations/s of the whole path (CPG targets, speed limit, rollout, fitness) and of raw
  ``mujoco.rollout`` on the same model, the same episodes and the same controls; the ratio;
- the CPG's share of the path's time;
- the wall time of one 50 x 100 two-layer PSO optimisation (hybrid setting), validation included.

``--quick`` shrinks the optimisations to 10 x 5 (for a smoke run).
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from sim.evaluate import Evaluator
from sim.optimize import run_gait
from sim.robots import get_robot


def throughput(robot_name: str, batch: int = 50, repeats: int = 3, nthread: int = 2) -> dict:
    robot = get_robot(robot_name)
    rng = np.random.default_rng(0)
    with Evaluator(robot, nthread=nthread) as ev:
        gaits = [
            (rng.integers(0, 3, (batch, robot.n_joints)), rng.random((batch, ev.layout.dim)))
            for _ in range(repeats)
        ]
        states = ev.initial_states(batch)
        ctrls = [ev.targets(m, u, states) for m, u in gaits]
        ev.evaluate(*gaits[0])  # warm up the pool
        t_ours = t_cpg = t_raw = 0.0
        for (m, u), ctrl in zip(gaits, ctrls, strict=True):
            t0 = time.perf_counter()
            ev.evaluate(m, u)
            t_ours += time.perf_counter() - t0
            t0 = time.perf_counter()
            ev.targets(m, u, states)
            t_cpg += time.perf_counter() - t0
            t0 = time.perf_counter()
            ev.physics(states, ctrl)  # raw batched MuJoCo: rollout only, same episodes
            t_raw += time.perf_counter() - t0
        n = batch * repeats
        return {
            "robot": robot_name,
            "episode_s": ev.episode.duration,
            "steps": ev.nstep,
            "ours_eval_s": n / t_ours,
            "raw_eval_s": n / t_raw,
            "ratio": t_raw / t_ours,
            "cpg_share": t_cpg / t_ours,
        }


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="10 x 5 optimisations")
    ap.add_argument("--no-throughput", action="store_true")
    ap.add_argument("--no-optimisation", action="store_true")
    ap.add_argument("--robots", nargs="+", default=["PER", "quad6"])
    args = ap.parse_args()
    particles, iterations = (10, 5) if args.quick else (50, 100)
    if not args.no_throughput:
        print("evaluation throughput, 2 threads, batches of 50 random hybrid gaits")
        print(f"{'robot':7s} {'ours ev/s':>10s} {'raw ev/s':>10s} {'ratio':>7s} {'CPG share':>10s}")
    for name in [] if args.no_throughput else args.robots:
        r = throughput(name)
        print(
            f"{name:7s} {r['ours_eval_s']:10.1f} {r['raw_eval_s']:10.1f} {r['ratio']:7.1%} "
            f"{r['cpg_share']:10.1%}   ({r['episode_s']} s episodes, {r['steps']} steps)",
            flush=True,
        )
    if not args.no_optimisation:
        print(f"\none {particles} x {iterations} optimisation (two-layer PSO, hybrid), wall time:")
    for name in [] if args.no_optimisation else args.robots:
        t0 = time.perf_counter()

        def progress(it: int, best: float, t0: float = t0, name: str = name) -> None:
            if (it + 1) % 10 == 0:
                el = time.perf_counter() - t0
                print(
                    f"  {name} iteration {it + 1}: {el:6.1f} s, best {best * 100:.2f} cm/s",
                    flush=True,
                )

        rec = run_gait(name, "hybrid", "pso", particles, iterations, seed=0, progress=progress)
        wall = time.perf_counter() - t0
        v = rec["validated"]
        print(
            f"{name:7s} {wall:7.1f} s  validated {v['mean_cm_s']:.2f} +- {v['spread_cm_s']:.2f} "
            f"cm/s, {rec['diverged_episodes']} diverged episodes",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
