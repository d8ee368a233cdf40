"""Quad6's two gaits against the paper's 21 and 33 cm/s, and what in the physics limits them.

    python bench/bench_quad6_gaits.py hand -o hand.json             # hand-designed gaits, a grid
    python bench/bench_quad6_gaits.py optimise -o opt.json [--particles 30 --iterations 50]
    python bench/bench_quad6_gaits.py physics --gaits opt.json -o phys.json

``hand``: the trot and walk of sim.locomotion.quad6_gaits at a few spine and leg amplitudes, each
validated from 10 perturbed starts. ``optimise``: both hand structures (modes and phase lags
fixed) and the three kinds of Fig. 12 assignment (locked and rotating leg at the same end, the
same side, diagonal) optimised within their structure. ``physics``: the best gait of each
structure re-validated with one physics change at a time (friction, masses, torque limits,
foot ball radius, timestep); ``optimise --change NAME --only STRUCTURE`` re-optimises a
structure under one change.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

from sim.locomotion.quad6_gaits import (  # noqa: E402
    LEG_PHASES,
    Structure,
    evaluate_gait,
    fig12_modes,
    hand_gait,
    optimise_within,
)
from sim.model_builder import PhysicsParams  # noqa: E402

FIG12 = {
    "fig12-same-end": ("FL", "FR"),
    "fig12-same-side": ("FL", "BL"),
    "fig12-diagonal": ("FL", "BR"),
}
CHANGES: dict[str, tuple[dict, float]] = {
    "baseline": ({}, 1.0),
    "friction 0.5": ({"friction": 0.5}, 1.0),
    "friction 1.5": ({"friction": 1.5}, 1.0),
    "mass x0.5": ({"part_mass": PhysicsParams().part_mass * 0.5}, 1.0),
    "torque x1.5": ({}, 1.5),
    "torque x2": ({}, 2.0),
    "torque x3": ({}, 3.0),
    "armature 0.005": ({"armature": 0.005}, 1.0),
    "ball radius 0.45": ({"collision_radius": 0.45}, 1.0),
    "timestep 0.004": ({"timestep": 0.004}, 1.0),
    "timestep 0.002": ({"timestep": 0.002}, 1.0),
}
"""One change at a time from the model of docs/locomotion.md (physics fields, torque scale)."""


def hand(args: argparse.Namespace) -> dict:
    rows = []
    for kind in LEG_PHASES:
        for spine in (0.1, 0.4, 0.8):
            for leg in (0.5, 0.9, 1.4):
                modes, u = hand_gait(kind, spine, leg)
                v = evaluate_gait(modes, u, args.seed)
                rows.append(
                    {"kind": kind, "spine_amp": spine, "leg_amp": leg, "u": u.tolist(), **v}
                )
                print(
                    f"{kind} spine {spine} leg {leg}: {v['mean_cm_s']:.2f} +- {v['spread_cm_s']:.2f}",
                    flush=True,
                )
    return {"hand": rows}


def optimise(args: argparse.Namespace) -> dict:
    structures = [
        Structure(f"hand-{kind}", hand_gait(kind, 0.4, 0.9)[0], hand_gait(kind, 0.4, 0.9)[1][12:])
        for kind in LEG_PHASES
    ] + [Structure(name, fig12_modes(*legs)) for name, legs in FIG12.items()]
    out = []
    for s in structures:
        if args.only and s.name not in args.only:
            continue
        fields, torque = CHANGES[args.change]
        params = dataclasses.replace(PhysicsParams(), **fields)
        rec = optimise_within(
            s, args.particles, args.iterations, args.seed, params, torque_scale=torque
        )
        rec["change"] = args.change
        v = rec["validated"]
        print(
            f"{s.name}: {v['mean_cm_s']:.2f} +- {v['spread_cm_s']:.2f} cm/s ({rec['optimisation_s']:.0f} s)",
            flush=True,
        )
        out.append(rec)
    return {"optimised": out}


def physics(args: argparse.Namespace) -> dict:
    gaits = json.loads(pathlib.Path(args.gaits).read_text())["optimised"]
    rows = []
    for rec in gaits:
        modes = np.array(
            [["oscillation", "rotation", "locked"].index(j["mode"]) for j in rec["joints"]]
        )
        u = np.array(rec["u"])
        for name, (fields, torque) in CHANGES.items():
            params = dataclasses.replace(PhysicsParams(), **fields)
            v = evaluate_gait(modes, u, rec["seed"], params, torque_scale=torque)
            rows.append({"structure": rec["structure"], "change": name, **v})
            print(
                f"{rec['structure']} {name}: {v['mean_cm_s']:.2f} +- {v['spread_cm_s']:.2f}",
                flush=True,
            )
    return {"physics": rows}


def main() -> None:
    p = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    p.add_argument("stage", choices=("hand", "optimise", "physics"))
    p.add_argument("-o", "--out", required=True)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--particles", type=int, default=30)
    p.add_argument("--iterations", type=int, default=50)
    p.add_argument("--only", nargs="*", default=None, help="structures to optimise (default all)")
    p.add_argument("--gaits", help="optimise's output (physics stage)")
    p.add_argument(
        "--change",
        default="baseline",
        choices=tuple(CHANGES),
        help="optimise under one physics change",
    )
    args = p.parse_args()
    res = {"hand": hand, "optimise": optimise, "physics": physics}[args.stage](args)
    pathlib.Path(args.out).write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
