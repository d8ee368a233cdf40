"""`make bench`: run every benchmark script in bench/ (bench_*.py), each printing its figures,
then the issue-22 summary: every ``FIG`` line the scripts printed, cold beside warm.

A script adds a row to the summary by printing a line that starts with ``FIG `` (the name, then
its figures: bench_coldstart.py's ``fig`` is the format). FIGURE_SOURCES lists the scripts whose
rows the summary expects; one that printed none is named, so a missing row shows."""

from __future__ import annotations

import pathlib
import subprocess
import sys

HERE = pathlib.Path(__file__).parent

# issue 22, physics: the MuJoCo world's real-time factor for 4, 16 and 64 metamodules, the
# baseline physics beside today's (the defaults, spelled out)
MUJOCO_ARGS = ("--sizes", "4", "16", "64", "--cap", "60")
EXTRA_ARGS: dict[str, tuple[str, ...]] = {"bench_mujoco_assembly.py": MUJOCO_ARGS}
"""Arguments of a script run here."""
ALSO_ROWS = {"bench_mujoco_assembly.py": "RTF"}
"""Scripts whose figure lines are not FIG lines yet: lines holding this text are summary rows."""
FIGURE_SOURCES = {
    "bench_coldstart.py": "table1, first studio assemblies, recipes, template reshapes: cold and warm",
    "bench_scale.py": "lattice world wall time for 64, 256, 1,024 metamodules, growth exponent",
    "bench_mujoco_assembly.py": "MuJoCo real-time factor for 4, 16, 64 metamodules",
}


def run(script: pathlib.Path) -> tuple[int, list[str]]:
    """Run one script, its output passed through; its return code and its FIG lines."""
    also = ALSO_ROWS.get(script.name)
    proc = subprocess.Popen(
        [sys.executable, "-u", str(script), *EXTRA_ARGS.get(script.name, ())],
        cwd=HERE.parent,
        stdout=subprocess.PIPE,
        text=True,
    )
    figs = []
    assert proc.stdout is not None
    for line in proc.stdout:
        sys.stdout.write(line)
        sys.stdout.flush()
        if line.startswith("FIG ") or (also is not None and also in line):
            figs.append(line.rstrip())
    return proc.wait(), figs


def main() -> int:
    failed = []
    figures: dict[str, list[str]] = {}
    for script in sorted(HERE.glob("bench_*.py")):
        print(f"\n=== {script.name} ===", flush=True)
        code, figures[script.name] = run(script)
        if code != 0:
            failed.append(script.name)
    print("\n=== summary (issue 22) ===")
    for name, what in FIGURE_SOURCES.items():
        rows = figures.get(name, [])
        print(f"{name}: {what}" + ("" if rows else " -- no FIG rows printed"))
        for row in rows:
            print("  " + row)
    if failed:
        print(f"\nfailed: {', '.join(failed)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
