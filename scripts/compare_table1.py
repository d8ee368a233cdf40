"""Compares a Table I run (``roombots table1 --out DIR``, its table1.json) with the golden runs
in tests/golden/table1_runs.json, run for run: success, moves, collisions, dead-lock reason and
simulated time. Exit 0 when all 48 are identical, 1 (listing the differences) otherwise. The
golden runs predate the modes and the pair count: they are the augmented and ours runs, and
their ``collisions`` are the world's bumps (a run's ``bumps`` now).

    python scripts/compare_table1.py DIR/table1.json
"""

from __future__ import annotations

import json
import pathlib
import sys

KEYS = ("success", "moves_total", "collisions", "deadlock", "sim_time_s")
GOLDEN = pathlib.Path(__file__).resolve().parents[1] / "tests" / "golden" / "table1_runs.json"


def differences(runs: list[dict], golden: list[dict]) -> list[str]:
    def key(r: dict) -> tuple:
        return (r["type"], r["strategy"], r["condition"])

    want = {key(r): r for r in golden}
    got = {
        key(r): {**r, "collisions": r.get("bumps", r["collisions"])}
        for r in runs
        if r.get("mode", "augmented") != "paper"
    }
    out = [f"{k}: missing" for k in want if k not in got]
    for k, r in got.items():
        if k not in want:
            out.append(f"{k}: not in the golden runs")
            continue
        for field in KEYS:
            if r[field] != want[k][field]:
                out.append(f"{k} {field}: {r[field]!r}, golden {want[k][field]!r}")
    return out


def main(argv: list[str]) -> int:
    runs = json.loads(pathlib.Path(argv[0]).read_text())
    diff = differences(runs, json.loads(GOLDEN.read_text()))
    n = sum(r.get("mode", "augmented") != "paper" for r in runs)
    print("\n".join(diff) if diff else f"all {n} runs identical to the golden runs")
    return 1 if diff else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
