"""Benchmark of adaptive furniture (issue 16): reshapes among the templates, a room of four
pieces, and faults, in the lattice world (SRZ, our strategy unless --strategy).

For each reshape pair, over --seeds seeds: success, collisions, kept metamodules, moves_total
and, on the first --baseline-seeds seeds, moves_from_scratch (the old piece taken apart to
storage and the new one built from there, by running it) and their ratio. For the room: success
and wall time per run over --room-seeds seeds. For --fail N on each of --fail-names: the share
of --fail-seeds runs that finished with spares. Seeds run on --jobs processes (default every
core); prints a table, writes --out (JSON) and a PNG beside it.

    .venv/bin/python bench/bench_adaptive.py                       # a quick look (make bench)
    .venv/bin/python bench/bench_adaptive.py --seeds 100 --baseline-seeds 20 --room-seeds 20 \\
        --fail-seeds 100 --out bench/out/adaptive.json             # the issue's figures
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import time
from multiprocessing import get_context

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

PAIRS = "chair:table,stool:bench,bench:sofa,table:shelf"


def _recipe(name: str):
    from planner.io.templates import load_template
    from planner.recipes.for_assembly import assembly_recipe

    return assembly_recipe(load_template(name).cells, "SRZ", name=name)


def _reshape(task: tuple) -> dict:
    from planner.adaptive import run_reshape, storage_beside
    from planner.io.templates import load_template

    a, b, seed, baseline, strategy = task
    old = _recipe(a)
    new = [tuple(c) for c in load_template(b).cells]
    pool = storage_beside(old, new)
    t = time.perf_counter()
    try:
        r = run_reshape(old, new, pool, strategy, seed, baseline=baseline).to_json()
    except ValueError as exc:
        return {"pair": f"{a}->{b}", "seed": seed, "error": str(exc)}
    r.pop("moves_per_metamodule", None)
    return {"pair": f"{a}->{b}", "seed": seed, "wall_s": time.perf_counter() - t, **r}


def _room(task: tuple) -> dict:
    from planner.adaptive import run_room
    from planner.io.room_format import load_room

    path, seed, strategy = task
    room = load_room(path)
    t = time.perf_counter()
    r = run_room(room, strategy, seed).to_json()
    r.pop("moves_per_metamodule", None)
    return {"room": room.name, "seed": seed, "wall_s": time.perf_counter() - t, **r}


def _fault(task: tuple) -> dict:
    from planner.adaptive import run_pieces
    from planner.worlds.starts import default_starts

    name, fail, seed, strategy = task
    recipe = _recipe(name)
    pool = default_starts(recipe, len(recipe.seeds) + fail)
    r = run_pieces([recipe], [name], pool, strategy, seed, fail).to_json()
    return {"piece": name, "seed": seed, "success": r["success"], **r["failures"]}


def _map(fn, tasks: list, jobs: int, desc: str) -> list[dict]:
    from tqdm import tqdm

    if jobs <= 1:
        return [fn(t) for t in tqdm(tasks, desc=desc, file=sys.stderr, leave=False)]
    with get_context("fork").Pool(jobs) as pool:
        return list(
            tqdm(pool.imap(fn, tasks), total=len(tasks), desc=desc, file=sys.stderr, leave=False)
        )


def _pair_rows(runs: list[dict]) -> list[dict]:
    rows = []
    for pair in dict.fromkeys(r["pair"] for r in runs):
        mine = [r for r in runs if r["pair"] == pair]
        ok = [r for r in mine if "error" not in r]
        base = [r for r in ok if r.get("moves_from_scratch")]
        ratio = [r["moves_total"] / r["moves_from_scratch"] for r in base]
        rows.append(
            {
                "pair": pair,
                "runs": len(mine),
                "success_rate": float(np.mean([r.get("success", False) for r in mine])),
                "collisions": int(sum(r.get("collisions", 0) for r in ok)),
                "kept": ok[0]["kept_metamodules"] if ok else None,
                "moves_mean": float(np.mean([r["moves_total"] for r in ok])) if ok else None,
                "moves_from_scratch_mean": float(np.mean([r["moves_from_scratch"] for r in base]))
                if base
                else None,
                "ratio_mean": float(np.mean(ratio)) if ratio else None,
                "ratio_max": float(np.max(ratio)) if ratio else None,
                "wall_s_mean": float(np.mean([r["wall_s"] for r in ok])) if ok else None,
                "errors": sorted({r["error"] for r in mine if "error" in r}),
                "deadlocks": [r["deadlock"] for r in ok if r.get("deadlock")][:3],
            }
        )
    return rows


def _plot(rows: list[dict], room: dict | None, faults: list[dict], path: pathlib.Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    names = [r["pair"] for r in rows]
    x = np.arange(len(rows))
    axes[0].bar(x - 0.2, [r["moves_mean"] or 0 for r in rows], 0.4, label="reshape")
    axes[0].bar(
        x + 0.2, [r["moves_from_scratch_mean"] or 0 for r in rows], 0.4, label="from scratch"
    )
    axes[0].set_xticks(x, names, rotation=15)
    axes[0].set_ylabel("moves (mean over seeds)")
    axes[0].legend()
    axes[0].set_title("Reshape vs. taking apart and building anew")
    labels = [f"{r['pair']}" for r in rows] + ([f"room ({room['metamodules']})"] if room else [])
    labels += [f"{f['piece']} --fail {f['fail']}" for f in faults]
    rates = [r["success_rate"] for r in rows] + ([room["success_rate"]] if room else [])
    rates += [f["finished_rate"] for f in faults]
    axes[1].barh(np.arange(len(labels)), [100 * v for v in rates])
    axes[1].set_yticks(np.arange(len(labels)), labels)
    axes[1].set_xlim(0, 100)
    axes[1].set_xlabel("% of runs assembled (finished, with faults)")
    axes[1].set_title("Success")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    ap.add_argument("--pairs", default=PAIRS, help=f"FROM:TO,... (default {PAIRS})")
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--baseline-seeds", type=int, default=1)
    ap.add_argument("--room", default=str(ROOT / "web_assets" / "rooms" / "living_room.json"))
    ap.add_argument("--room-seeds", type=int, default=1)
    ap.add_argument("--fail", type=int, default=2)
    ap.add_argument("--fail-names", default="chair,table")
    ap.add_argument("--fail-seeds", type=int, default=4)
    ap.add_argument("--strategy", default="reserve")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--out", default=str(ROOT / "bench" / "out" / "adaptive.json"))
    args = ap.parse_args(argv)
    pairs = [p.split(":") for p in args.pairs.split(",") if p]
    for a, _ in pairs:  # recipes and maps cached once, before the processes fork
        _recipe(a)
    tasks = [
        (a, b, s, s < args.baseline_seeds, args.strategy)
        for a, b in pairs
        for s in range(args.seeds)
    ]
    runs = _map(_reshape, tasks, args.jobs, "reshapes")
    rows = _pair_rows(runs)
    room, rr = None, []
    if args.room_seeds:
        rr = _map(
            _room,
            [(args.room, s, args.strategy) for s in range(args.room_seeds)],
            args.jobs,
            "room",
        )
        room = {
            "room": rr[0]["room"],
            "metamodules": rr[0]["seeds_filled"] if rr[0]["success"] else None,
            "runs": len(rr),
            "success_rate": float(np.mean([r["success"] for r in rr])),
            "collisions": int(sum(r["collisions"] for r in rr)),
            "wall_s_mean": float(np.mean([r["wall_s"] for r in rr])),
            "wall_s_max": float(np.max([r["wall_s"] for r in rr])),
        }
    faults, fault_runs = [], []
    for name in [n for n in args.fail_names.split(",") if n]:
        fr = _map(
            _fault,
            [(name, args.fail, s, args.strategy) for s in range(args.fail_seeds)],
            args.jobs,
            f"{name} --fail",
        )
        fault_runs += fr
        faults.append(
            {
                "piece": name,
                "fail": args.fail,
                "runs": len(fr),
                "finished_rate": float(np.mean([r["finished"] for r in fr])),
                "closed_by_dead": int(sum(1 for r in fr if r.get("closed_by_dead"))),
                "finished_rate_finishable": float(
                    np.mean([r["finished"] for r in fr if not r.get("closed_by_dead")])
                ),
                "seeds_retaken": int(sum(r["seeds_retaken"] for r in fr)),
                "dead_in_furniture": int(sum(len(r["in_furniture"]) for r in fr)),
                "why_not": [r["why"] for r in fr if r["why"]][:3],
            }
        )
    print(
        f"{'pair':16} {'runs':>4} {'ok %':>6} {'coll':>4} {'kept':>4} {'moves':>7} {'scratch':>8} {'ratio':>6} {'max':>6} {'wall s':>7}"
    )
    for r in rows:

        def f(v, fmt):
            return format(v, fmt) if v is not None else "-"

        print(
            f"{r['pair']:16} {r['runs']:4d} {100 * r['success_rate']:6.1f} {r['collisions']:4d} {f(r['kept'], '4d')} "
            f"{f(r['moves_mean'], '7.1f')} {f(r['moves_from_scratch_mean'], '8.1f')} {f(r['ratio_mean'], '6.2f')} "
            f"{f(r['ratio_max'], '6.2f')} {f(r['wall_s_mean'], '7.1f')}"
        )
        for e in r["errors"]:
            print(f"    error: {e}")
    if room:
        print(
            f"room {room['room']!r}: {room['runs']} runs, {100 * room['success_rate']:.1f} % assembled, "
            f"{room['collisions']} collisions, wall {room['wall_s_mean']:.1f} s mean, {room['wall_s_max']:.1f} s max"
        )
    for f_ in faults:
        print(
            f"{f_['piece']} --fail {f_['fail']}: {f_['runs']} runs, {100 * f_['finished_rate']:.1f} % finished, "
            f"{f_['seeds_retaken']} seeds re-taken, {f_['dead_in_furniture']} dead in the furniture; "
            f"{f_['closed_by_dead']} runs a dead one closed a seed for good, "
            f"{100 * f_['finished_rate_finishable']:.1f} % of the others finished"
        )
    out = pathlib.Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(
        json.dumps(
            {
                "pairs": rows,
                "room": room,
                "faults": faults,
                "runs": runs,
                "room_runs": rr,
                "fault_runs": fault_runs,
            },
            indent=1,
        )
    )
    _plot(rows, room, faults, out.with_suffix(".png"))
    print(f"wrote {out} and {out.with_suffix('.png')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
