"""Steering directions found by walking to targets: the closed-loop search (issue 21).

The directions of ``optimize`` are scored by the turn rate that constant inputs reach from
warmed-up states; navigation then needs that rate in every state the gait passes through,
which a chaotic gait does not give. Here every candidate instead *navigates*: from rest, to
TARGETS points DIST_M away in every direction, under the law the navigator then uses,

    turn = clip(gain x heading error, -1, 1),
    heading = the body axis's yaw averaged over the last second + heading_offset,

and is scored by the targets it reaches at rest within TOLERANCE_M before the issue's speed
limit (the distance at half the straight speed), sooner scoring higher, and by how much closer
it came otherwise (``target_score``). CMA-ES searches the directions, the gain and the offset
together; every generation walks from new starts (the same for every candidate of the
generation), and the answer is the search's mean, not its luckiest candidate. The gait file
gets ``steering.law`` (docs/formats.md, "Steerable gait") and a steering map re-measured for
the new directions.

    python -m sim.locomotion.steering.closed_loop web_assets/gaits/PER.json -o PER.json
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import cma
import numpy as np

from sim.locomotion.gait import R_MAX, Layout, gait_to_json
from sim.locomotion.robots import get_robot
from sim.locomotion.steering.inputs import SteeringLaw
from sim.locomotion.steering.mirror import AXIS_PARTS
from sim.locomotion.steering.optimize import (
    ASYM_MAX,
    BIAS_MAX,
    law_from_record,
    steering_map,
    steering_rng,
)
from sim.locomotion.steering.record import check_steering, read_steerable, straight_speed
from sim.locomotion.steering.to_targets import (
    DIST_M,
    TOLERANCE_M,
    WINDOW_S,
    ToTargets,
    target_score,
    training_targets,
)
from sim.locomotion.steering.world import WalkWorld
from sim.model_builder import PhysicsParams

SOURCES = ("body", "course")
GAIN_DECADES = 0.7
"""The search's gain is 10 ** (x x GAIN_DECADES), x in [-1, 1]: 0.2 to 5 per radian."""
PHASE_MAX = math.pi
"""With phase lags steered too: the largest phase-lag change at turn = +1 (rad)."""
AMP_STEP = 0.6
"""With the base gait searched too: its amplitudes move by up to this much (rad) ..."""
OFF_STEP = 0.6
"""... its offsets by up to this much (rad) ..."""
PSI_STEP = math.pi / 2
"""... and its phase lags by up to this much (rad), about the gait file's."""

Base = tuple[np.ndarray, np.ndarray, np.ndarray]
"""A base gait: amplitudes (J,) rad, offsets (J,) rad, phase lags (E,) rad."""


@dataclass(frozen=True)
class Candidate:
    """One point of the search: directions, heading law and (optionally) a base gait."""

    bias: np.ndarray
    """(J,) offset change at turn = +1 (rad)."""
    asym: np.ndarray
    """(J,) relative amplitude change at turn = +1."""
    heading: HeadingLaw
    phase: np.ndarray | None = None
    """(E,) phase-lag change at turn = +1 (rad); None: the law's."""
    base: Base | None = None
    """The base gait walked instead of the law's; None: the law's."""


@dataclass(frozen=True)
class HeadingLaw:
    """The navigator's proportional law (the one the search tunes)."""

    gain: float
    """Turn input per radian of heading error (1/rad)."""
    heading_offset_rad: float
    """Direction of travel minus the heading signal (rad)."""
    source: str = "body"
    """The heading signal: "body", the body axis's yaw averaged over WINDOW_S (a robot that
    walks at a fixed offset from its body), or "course", the direction of the centre of
    mass's displacement over COURSE_S (one whose turning inputs change where it walks
    relative to its body: Quad6)."""

    axis_parts: tuple[str, str] | None = None
    """The heading axis's parts (mirror.AXIS_PARTS) for "body"; None: the body axis."""
    window_s: float = WINDOW_S
    """(s) the axis's yaw is averaged over this long."""

    def as_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "kind": "proportional",
            "gain": self.gain,
            "heading_offset_rad": self.heading_offset_rad,
            "source": self.source,
        }
        if self.axis_parts is not None:
            out["axis_parts"] = list(self.axis_parts)
            out["window_s"] = self.window_s
        return out


def decode(
    x: np.ndarray,
    j: int,
    offset0: float,
    source: str = "body",
    base0: Base | None = None,
    n_phase: int = 0,
) -> Candidate:
    """A search vector as a Candidate: 2J + 2 values in [-1, 1] (offset bias, amplitude
    asymmetry, gain, heading offset; ``offset0``: the heading offset the search starts from,
    rad), then ``n_phase`` phase-lag changes (x PHASE_MAX), then, with ``base0`` (the base gait
    the search starts from), 2J + E more that move its amplitudes, offsets and phase lags by up
    to AMP_STEP, OFF_STEP, PSI_STEP."""
    gain = float(10 ** (x[2 * j] * GAIN_DECADES))
    law = HeadingLaw(gain, float(offset0 + x[2 * j + 1] * math.pi), source)
    rest = x[2 * j + 2 :]
    phase = rest[:n_phase] * PHASE_MAX if n_phase else None
    base = None
    if base0 is not None:
        d = rest[n_phase:]
        amp = np.clip(base0[0] + d[:j] * AMP_STEP, 0.0, R_MAX)
        base = (amp, base0[1] + d[j : 2 * j] * OFF_STEP, base0[2] + d[2 * j :] * PSI_STEP)
    return Candidate(x[:j] * BIAS_MAX, x[j : 2 * j] * ASYM_MAX, law, phase, base)


def walk_to_targets(
    world: WalkWorld,
    law: SteeringLaw,
    candidates: list[Candidate],
    targets: np.ndarray,
    limit_s: float,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray]:
    """Every candidate walks to every target from the same perturbed starts, one batch (its
    heading averaged over the first candidate's ``window_s``); ((C,) mean scores, (C, K)
    reached)."""
    c, k = len(candidates), len(targets)
    phases = [x.phase for x in candidates if x.phase is not None]
    batch = law.with_directions(
        np.repeat([x.bias for x in candidates], k, axis=0),
        np.repeat([x.asym for x in candidates], k, axis=0),
        np.repeat(phases, k, axis=0) if phases else None,
    )
    if candidates[0].base is not None:
        bases = [x.base for x in candidates if x.base is not None]
        batch = batch.with_base(*(np.repeat([b[i] for b in bases], k, axis=0) for i in range(3)))
    tg = np.tile(targets, (c, 1))
    ctl = ToTargets(
        tg,
        np.repeat([x.heading.gain for x in candidates], k),
        np.repeat([x.heading.heading_offset_rad for x in candidates], k),
        world.segment,
        candidates[0].heading.source,
        candidates[0].heading.window_s,
    )
    starts = np.tile(world.start_states(k, rng), (c, 1))
    walk = world.run(batch, ctl, starts, limit_s)
    last = np.minimum(len(walk.times) - 1, np.round(walk.end_time / world.segment).astype(int))
    error = np.linalg.norm(walk.xy[np.arange(c * k), last] - tg, axis=1)
    reached = walk.finished & (error <= TOLERANCE_M)
    bad = walk.self_contact | walk.diverged
    score = target_score(reached, walk.end_time, error, bad, limit_s)
    return score.reshape(c, k).mean(axis=1), reached.reshape(c, k)


@dataclass(frozen=True)
class SearchOptions:
    """How the closed-loop search runs."""

    seed: int = 0
    popsize: int = 16
    """Candidates per generation (count)."""
    generations: int = 60
    sigma: float = 0.3
    """CMA-ES's initial step in the search's [-1, 1] coordinates."""
    source: str = "body"
    """The heading signal (HeadingLaw.source)."""
    base: bool = False
    """Search the base gait's amplitudes, offsets and phase lags too (about the file's)."""
    phase: bool = False
    """Steer the phase lags too: search a phase-lag direction (from the file's, or zero)."""
    speed_share: float = 0.5
    """A target scores as reached only within DIST_M / (speed_share x the straight speed):
    the issue's limit at 0.5; lower trains on a longer limit (the score still favours the
    sooner)."""
    axis: bool = False
    """With "body": the heading is the robot's heading axis (mirror.AXIS_PARTS: Quad6's spine)
    averaged over one CPG period, instead of the body axis over WINDOW_S."""


def _law_start(steering: dict[str, Any], offset0: float, source: str) -> np.ndarray:
    """The search's (gain, offset) coordinates of the file's law when it has one for this
    heading signal, else (0, 0): gain 1, the straight gait's offset."""
    law = steering.get("law")
    if not law or law.get("source", "body") != source:
        return np.zeros(2)
    gain = math.log10(float(law["gain"])) / GAIN_DECADES
    off = (float(law["heading_offset_rad"]) - offset0 + math.pi) % (2 * math.pi) - math.pi
    return np.clip([gain, off / math.pi], -0.99, 0.99)


def _start_point(
    steering: dict[str, Any], offset0: float, opts: SearchOptions, j: int, e: int
) -> np.ndarray:
    """The search's first mean: the file's directions and law (decode's coordinates)."""
    phase0 = np.asarray(steering.get("phase_bias_rad", np.zeros(e))) / PHASE_MAX
    return np.concatenate(
        [
            np.asarray(steering["offset_bias_rad"]) / BIAS_MAX,
            np.asarray(steering["amplitude_asymmetry"]) / ASYM_MAX,
            _law_start(steering, offset0, opts.source),
            phase0[: e if opts.phase else 0],
            np.zeros(2 * j + e if opts.base else 0),
        ]
    )


def _heading_axis(world: WalkWorld, opts: SearchOptions) -> tuple[tuple[str, str] | None, float]:
    """(the heading axis's parts or None, the window its yaw is averaged over, s); the world
    reads yaw from that axis from here on."""
    axis = AXIS_PARTS.get(world.robot.name) if opts.axis else None
    if opts.axis and axis is None:
        raise ValueError(f"axis: {world.robot.name} has no heading axis (mirror.AXIS_PARTS)")
    world.use_axis(axis)
    return axis, 1.0 / world.net.nu if axis else WINDOW_S


def closed_loop_search(
    world: WalkWorld,
    law: SteeringLaw,
    steering: dict[str, Any],
    opts: SearchOptions = SearchOptions(),
    progress: Callable[[int, float, float], None] | None = None,
) -> tuple[SteeringLaw, HeadingLaw, dict[str, Any]]:
    """The directions and heading law of ``law`` (a steerable gait's, ``steering`` its object:
    the search starts from its directions), and with ``opts.base`` its base gait, that walk to
    targets best."""
    j, e = world.robot.n_joints, len(world.robot.edges)
    straight = next(m for m in steering["map"] if m["turn"] == 0 and m["speed"] == 1)
    if opts.source not in SOURCES:
        raise ValueError(f"source: must be one of {', '.join(SOURCES)}, got {opts.source!r}")
    offset0 = float(straight["course_offset_rad"]) if opts.source == "body" else 0.0
    # the limit stays the best straight speed the file knows even when the base gait changes
    best_straight = straight_speed(steering)
    limit_s = DIST_M / (opts.speed_share * best_straight)
    base0: Base | None = (law.amplitude, law.offset, law.psi) if opts.base else None
    n_phase = e if opts.phase else 0
    x0 = _start_point(steering, offset0, opts, j, e)
    rng = np.random.default_rng(np.random.SeedSequence([int(opts.seed), 2121]))
    es = cma.CMAEvolutionStrategy(
        np.clip(x0, -0.99, 0.99),
        opts.sigma,
        {
            "bounds": [-1.0, 1.0],
            "popsize": opts.popsize,
            "seed": int(rng.integers(1, 2**31 - 1)),
            "verbose": -9,
        },
    )
    targets = training_targets()
    history = []
    axis, window = _heading_axis(world, opts)

    def decode_x(x: np.ndarray) -> Candidate:
        c = decode(x, j, offset0, opts.source, base0, n_phase)
        law = dataclasses.replace(c.heading, axis_parts=axis, window_s=window)
        return dataclasses.replace(c, heading=law)

    for g in range(opts.generations):
        xs = np.array(es.ask())
        cands = [decode_x(x) for x in xs]
        score, _ = walk_to_targets(world, law, cands, targets, limit_s, rng)
        es.tell(list(xs), list(-score))
        history.append([float(score.max()), float(score.mean())])
        if progress is not None:
            progress(g + 1, float(score.max()), float(score.mean()))
    best = decode_x(np.asarray(es.result.xfavorite))
    # two rounds of new starts: one batch holds one set of starts for every candidate
    check_limit_s = DIST_M / (0.5 * best_straight)  # the issue's, whatever was trained on
    rounds = [walk_to_targets(world, law, [best], targets, check_limit_s, rng) for _ in range(2)]
    reached = np.concatenate([r[1] for r in rounds])
    info = {
        "objective": "targets 2 m away reached at rest within 0.15 m before 2 m / "
        f"({opts.speed_share:g} x straight speed), 1 to 1.5 (sooner higher), else 0.5 x the "
        "distance closed; -1 self contact; checked at 0.5",
        "optimizer": "cmaes",
        "popsize": opts.popsize,
        "generations": opts.generations,
        "targets": len(targets),
        "limit_s": limit_s,
        "check_limit_s": check_limit_s,
        "history": history,
        "check_score": float(np.concatenate([r[0] for r in rounds]).mean()),
        "check_reached": int(reached.sum()),
        "check_runs": int(reached.size),
    }
    found = law.with_directions(best.bias, best.asym, best.phase)
    if best.base is not None:
        found = found.with_base(*best.base)
        info["base_from"] = {"straight_m_s": best_straight}
    return found, best.heading, info


def closed_loop_gait(
    record: dict[str, Any],
    opts: SearchOptions = SearchOptions(),
    nthread: int = 1,
    progress: Callable[[int, float, float], None] | None = None,
) -> dict[str, Any]:
    """A steerable gait file with directions and ``steering.law`` from the closed-loop search
    (and with ``opts.base`` its base gait: ``u``, joints and couplings re-encoded, the file's
    before kept in ``steering.law.search.base_from``), its steering map measured anew."""
    t0 = time.perf_counter()
    robot = get_robot(str(record["robot"]))
    steering = check_steering(record, robot.n_joints, len(robot.edges))
    params = PhysicsParams(**record.get("physics", {}))
    with WalkWorld(robot, params, nthread=nthread) as world:
        law, heading, info = closed_loop_search(
            world, law_from_record(record, robot), steering, opts, progress=progress
        )
        world.use_axis(None)  # the map's offsets and rates are the body axis's (docs/formats.md)
        smap = steering_map(world, law, steering_rng(opts.seed))
    out = dict(record)
    if opts.base:
        layout = Layout(robot.n_joints, len(robot.edges))
        u = layout.encode(law.amplitude, law.offset, law.psi)[0]
        info["base_from"]["u"] = [float(v) for v in record["u"]]
        out.update(gait_to_json(robot.joint_names, robot.edges, law.modes, u))
    # not wrapped: at turn s the lag moves by s x the bias, so pi and -pi differ below |s| = 1
    phases = None if law.phase_bias is None else [float(v) for v in law.phase_bias]
    out["steering"] = {
        **steering,
        "offset_bias_rad": [float(v) for v in law.offset_bias],
        "amplitude_asymmetry": [float(v) for v in law.amplitude_asymmetry],
        **({} if phases is None else {"phase_bias_rad": phases}),
        **smap,
        "law": {**heading.as_json(), "search": info},
        "steering_s": float(steering.get("steering_s", 0.0)) + time.perf_counter() - t0,
    }
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="closed-loop steering directions for a steerable gait")
    ap.add_argument("gait", help="a steerable gait file (web_assets/gaits/<ROBOT>.json)")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--popsize", type=int, default=16)
    ap.add_argument("--generations", type=int, default=60)
    ap.add_argument("--sigma", type=float, default=0.3)
    ap.add_argument("--source", choices=SOURCES, default="body", help="the heading signal")
    ap.add_argument(
        "--base",
        action="store_true",
        help="search the base gait's amplitudes, offsets and phase lags too",
    )
    ap.add_argument(
        "--phase", action="store_true", help="steer the phase lags too (a phase-lag direction)"
    )
    ap.add_argument(
        "--speed-share",
        type=float,
        default=0.5,
        help="train on the limit 2 m / (share x straight speed) (the issue's: 0.5)",
    )
    ap.add_argument(
        "--axis",
        action="store_true",
        help="heading from the robot's heading axis (Quad6: its spine) over one CPG period",
    )
    ap.add_argument("--threads", type=int, default=1, help="MuJoCo threads")
    args = ap.parse_args(argv)
    from tqdm import tqdm

    try:
        record = read_steerable(args.gait)
    except ValueError as exc:  # nothing is written
        print(exc, file=sys.stderr)
        return 2
    bar = tqdm(total=args.generations, desc="closed-loop steering", unit="gen")

    def step(g: int, best: float, mean: float) -> None:
        bar.update(1)
        bar.set_postfix(best=f"{best:.3f}", mean=f"{mean:.3f}")

    opts = SearchOptions(
        args.seed,
        args.popsize,
        args.generations,
        args.sigma,
        args.source,
        args.base,
        args.phase,
        args.speed_share,
        args.axis,
    )
    out = closed_loop_gait(record, opts, nthread=args.threads, progress=step)
    bar.close()
    Path(args.output).write_text(json.dumps(out, indent=1) + "\n")
    s = out["steering"]["law"]["search"]
    print(
        f"check: {s['check_reached']} of {s['check_runs']} targets reached, score {s['check_score']:.3f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
