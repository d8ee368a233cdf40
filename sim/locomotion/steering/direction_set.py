"""A gait file's walking directions (steering.directions): searched, mirrored, measured, kept.

    python -m sim.locomotion.steering.direction_set web_assets/gaits/Quad6.json -o Quad6.json \\
        --search 0 --generations 60

The set starts from the file's base gait; ``--search DEG`` adds a gait searched to walk DEG
degrees off the heading axis (directions.search_direction, from the file's base); then every
reflection of the robot (mirror.MIRRORS) and their composition add the mirror image of each
gait so far. All are measured from the same perturbed starts (directions.measure_gaits); a gait
is kept if it walks without self contact at KEEP_SPEED x the fastest's speed or more, steadily
(course spread under KEEP_SPREAD_DEG), and at least DISTINCT_DEG away from every faster one
kept. Format: docs/formats.md, "Walking directions".
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from sim.locomotion.gait import Layout
from sim.locomotion.robots import get_robot
from sim.locomotion.steering.directions import (
    DirectionGait,
    DirectionSearch,
    measure_gaits,
    search_direction,
)
from sim.locomotion.steering.mirror import AXIS_PARTS, MIRRORS, Base, joint_mirror, mirror_base
from sim.locomotion.steering.optimize import law_from_record
from sim.locomotion.steering.record import check_steering, read_steerable
from sim.locomotion.steering.world import WalkWorld
from sim.model_builder import PhysicsParams

KEEP_SPEED = 0.6
"""A gait is kept at this share of the fastest gait's speed or more ..."""
KEEP_SPREAD_DEG = 30.0
"""... with its course spread under this (deg) ..."""
DISTINCT_DEG = 20.0
"""... and this far (deg) from the course of every faster gait kept."""


def candidates(
    world: WalkWorld, modes: np.ndarray, file_base: Base, searched: list[tuple[float, Base]]
) -> tuple[list[Base], list[str]]:
    """The file's base, the searched gaits and the mirror images of all of them."""
    bases, origins = [file_base], ["file"]
    for deg, b in searched:
        bases.append(b)
        origins.append(f"search {deg:g}")
    robot = world.robot
    mirrors = MIRRORS.get(robot.name, {})
    maps = [(name, *joint_mirror(robot.joint_names, world.model, m)) for name, m in mirrors.items()]
    if len(maps) == 2:
        (n1, p1, s1), (n2, p2, s2) = maps
        # reflect by the first, then by the second: joint i -> p2[p1[i]], sign s1[i] x s2[p1[i]]
        maps.append((f"{n1}, {n2}", p2[p1], s1 * s2[p1]))
    first = len(bases)
    for i in range(first):
        for name, perm, sign in maps:
            bases.append(mirror_base(robot.edges, perm, sign, bases[i]))
            origins.append(f"{name} of {i}")
    return bases, origins


def keep(gaits: list[DirectionGait]) -> list[DirectionGait]:
    """The gaits the file keeps, fastest first (the file's own base first when it is kept)."""
    fastest = max((g.speed_m_s for g in gaits if not g.bad), default=0.0)
    ok = [
        g
        for g in gaits
        if not g.bad
        and g.speed_m_s >= KEEP_SPEED * fastest
        and math.degrees(g.spread_rad) < KEEP_SPREAD_DEG
    ]
    ok.sort(key=lambda g: (g.origin != "file", -g.speed_m_s))
    kept: list[DirectionGait] = []
    for g in ok:
        off = [
            abs((g.course_offset_rad - k.course_offset_rad + math.pi) % (2 * math.pi) - math.pi)
            for k in kept
        ]
        if all(math.degrees(o) >= DISTINCT_DEG for o in off):
            kept.append(g)
    return kept


def direction_set(
    record: dict[str, Any],
    search_deg: list[float],
    opts: DirectionSearch | None = None,
    nthread: int = 1,
    progress: Callable[[int, float, float], None] | None = None,
) -> dict[str, Any]:
    """``record['steering']['directions']`` for a steerable gait file (docs/formats.md)."""
    t0 = time.perf_counter()
    opts = opts or DirectionSearch()
    robot = get_robot(str(record["robot"]))
    check_steering(record, robot.n_joints, len(robot.edges))
    law = law_from_record(record, robot)
    layout = Layout(robot.n_joints, len(robot.edges))
    params = PhysicsParams(**record.get("physics", {}))
    axis = AXIS_PARTS.get(robot.name)
    file_base: Base = (law.amplitude, law.offset, law.psi)
    with WalkWorld(robot, params, nthread=nthread) as world:
        world.use_axis(axis)
        searched, infos = [], []
        for deg in search_deg:
            found, info = search_direction(
                world, law.modes, file_base, math.radians(deg), opts, progress
            )
            searched.append((deg, found))
            infos.append(info)
        bases, origins = candidates(world, law.modes, file_base, searched)
        rng = np.random.default_rng(np.random.SeedSequence([int(opts.seed), 5151]))
        gaits = measure_gaits(world, law.modes, bases, origins, rng)
        axis_names = axis or tuple(
            world.part_names[list(world.part_ids).index(b)] for b in world.axis_parts
        )
    kept = keep(gaits)
    if not kept:
        raise ValueError(
            "no walking directions: no gait walks without self contact and steadily "
            f"(course spread under {KEEP_SPREAD_DEG:g} deg)"
        )
    return {
        "axis_parts": list(axis_names),
        "gaits": [gait_json(layout, g) for g in kept],
        "measured": [
            {**{k: v for k, v in gait_json(layout, g).items() if k != "u"}, "bad": g.bad}
            for g in gaits
        ],
        "searches": infos,
        "directions_s": time.perf_counter() - t0,
    }


def gait_json(layout: Layout, g: DirectionGait) -> dict[str, Any]:
    return {
        "origin": g.origin,
        "u": [float(v) for v in layout.encode(*g.base)[0]],
        "course_offset_rad": g.course_offset_rad,
        "speed_m_s": g.speed_m_s,
        "turn_rate_rad_s": g.turn_rate_rad_s,
        "spread_rad": g.spread_rad,
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description="walking directions for a steerable gait file")
    ap.add_argument("gait", help="a steerable gait file (web_assets/gaits/<ROBOT>.json)")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument(
        "--search",
        type=float,
        action="append",
        default=[],
        metavar="DEG",
        help="search a gait walking DEG degrees off the heading axis (repeatable)",
    )
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--popsize", type=int, default=16)
    ap.add_argument("--generations", type=int, default=40)
    ap.add_argument("--sigma", type=float, default=0.12)
    ap.add_argument("--threads", type=int, default=1, help="MuJoCo threads")
    args = ap.parse_args(argv)
    from tqdm import tqdm

    try:
        record = read_steerable(args.gait)
    except ValueError as exc:  # nothing is written
        print(exc, file=sys.stderr)
        return 2
    bar = tqdm(total=args.generations * len(args.search), desc="direction search", unit="gen")

    def step(g: int, best: float, mean: float) -> None:
        bar.update(1)
        bar.set_postfix(best=f"{100 * best:.1f} cm/s", mean=f"{100 * mean:.1f} cm/s")

    opts = DirectionSearch(args.seed, args.popsize, args.generations, args.sigma)
    try:
        dirs = direction_set(record, args.search, opts, args.threads, step)
    except ValueError as exc:  # nothing is written
        bar.close()
        print(f"{args.gait}: {exc}", file=sys.stderr)
        return 2
    bar.close()
    out = dict(record)
    out["steering"] = {**record["steering"], "directions": dirs}
    Path(args.output).write_text(json.dumps(out, indent=1) + "\n")
    for g in dirs["measured"]:
        print(
            f"{g['origin']:>28}: {math.degrees(g['course_offset_rad']):7.1f} deg, "
            f"{100 * g['speed_m_s']:5.1f} cm/s, turning {math.degrees(g['turn_rate_rad_s']):5.1f} "
            f"deg/s, spread {math.degrees(g['spread_rad']):4.1f} deg, bad {g['bad']}"
        )
    print("kept:", ", ".join(g["origin"] for g in dirs["gaits"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
