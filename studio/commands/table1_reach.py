"""Why paper mode dead-locks: each metamodule's distance to the active seed over a run (PNG).

The active seed at time t is the first not yet filled (seeds fill in order: a run's ``folds``
are the fold transitions' end times); a metamodule swinging round a seed it never lands on
shows as a distance of 1 to 2 cells held for the last 300 s."""

from __future__ import annotations

import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from studio.commands.table1_plots import COLOURS  # noqa: E402

PANELS = (
    ("PAR", "step", 0),
    ("PER", "slope", 0),
    ("SRS", "greedy", 0),
    ("SRZ", "slope", 0),
)
"""One dead-locked run of each type (condition 0), each strategy shown at least once."""


def distances(run: dict) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """Metamodule -> (times of its steps, cells from its foot to the active seed's foot)."""
    feet = np.asarray(run["seed_feet"], dtype=float)
    filled = np.sort([f["t"] for f in run["folds"]])
    out = {}
    for mm in sorted({t["mm"] for t in run["trace"]}):
        steps = [t for t in run["trace"] if t["mm"] == mm]
        times = np.array([t["t"] for t in steps], dtype=float)
        active = np.searchsorted(filled, times, side="right")
        keep = active < len(feet)
        cells = np.array([t["cell"] for t in steps], dtype=float)[keep]
        d = np.linalg.norm(cells - feet[active[keep]], axis=1)
        out[mm] = (times[keep], d)
    return out


def write_reach_plot(runs: list[dict], out: pathlib.Path) -> pathlib.Path | None:
    """table1_paper_reach.png for the paper-mode runs of PANELS (None when there are none)."""
    by = {(r["type"], r["strategy"], r["condition"]): r for r in runs if r["mode"] == "paper"}
    panels = [by[k] for k in PANELS if k in by and "trace" in by[k]]
    if not panels:
        return None
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 2.4 * len(panels)), sharex=False)
    for ax, run in zip(np.atleast_1d(axes), panels, strict=True):
        for mm, (t, d) in distances(run).items():
            ax.plot(t, d, "-", lw=0.8, color=COLOURS[mm % len(COLOURS)], label=f"{mm + 1}")
        for f in run["folds"]:
            ax.axvline(f["t"], color="k", lw=0.6, ls=":")
        bumps = run.get("bump_log", [])
        for mm in sorted({b["mm"] for b in bumps}):
            t = [b["t"] for b in bumps if b["mm"] == mm]
            ax.plot(t, [0.4 + 0.3 * mm] * len(t), "|", ms=4, color=COLOURS[mm % len(COLOURS)])
        why = "assembled" if run["success"] else str(run["deadlock"])[:90]
        ax.set_title(f"{run['type']} {run['strategy']} c{run['condition']}: {why}", fontsize=8)
        ax.set_ylabel("cells to seed", fontsize=7)
        ax.set_ylim(bottom=0)
        ax.tick_params(labelsize=6)
        ax.legend(title="mm", fontsize=6, title_fontsize=6, loc="upper right")
    np.atleast_1d(axes)[-1].set_xlabel(
        "time (s); dotted: a seed filled; ticks at the bottom: bumps (a stopped step)", fontsize=7
    )
    fig.suptitle("Paper mode: each metamodule's distance to the active seed's foot", fontsize=9)
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.06, top=0.93, hspace=0.55)
    path = out / "table1_paper_reach.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
