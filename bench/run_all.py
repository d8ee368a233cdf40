"""`make bench`: run every benchmark script in bench/ (bench_*.py), each printing its figures."""

from __future__ import annotations

import pathlib
import subprocess
import sys

HERE = pathlib.Path(__file__).parent

# issue 22, physics: the MuJoCo world's real-time factor for 4, 16 and 64 metamodules, the
# baseline physics beside today's (the defaults, spelled out)
MUJOCO_ARGS = ("--sizes", "4", "16", "64", "--cap", "60")
EXTRA_ARGS: dict[str, tuple[str, ...]] = {"bench_mujoco_assembly.py": MUJOCO_ARGS}


def main() -> int:
    failed = []
    for script in sorted(HERE.glob("bench_*.py")):
        print(f"\n=== {script.name} ===", flush=True)
        cmd = [sys.executable, str(script), *EXTRA_ARGS.get(script.name, ())]
        if subprocess.run(cmd, cwd=HERE.parent).returncode != 0:
            failed.append(script.name)
    if failed:
        print(f"\nfailed: {', '.join(failed)}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
