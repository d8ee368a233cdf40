"""Fig. 6-style top views of the Table I runs: foot traces with force-field quivers (PNG)."""

from __future__ import annotations

import multiprocessing
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from planner.control.force import PAPER_STRATEGIES  # noqa: E402
from planner.experiments.table1 import STRATEGY_COLUMNS  # noqa: E402
from planner.geometry.metamodule import TYPE_NAMES  # noqa: E402

COLOURS = ("tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown")


def _draw(ax, run: dict) -> None:
    trace = run["trace"]
    for mm in sorted({t["mm"] for t in trace}):
        pts = np.array([t["cell"] for t in trace if t["mm"] == mm], dtype=float) + 0.5
        force = np.array([t["force"] for t in trace if t["mm"] == mm], dtype=float)
        colour = COLOURS[mm % len(COLOURS)]
        ax.plot(pts[:, 0], pts[:, 1], "-o", ms=2.5, lw=1, color=colour, label=f"{mm + 1}")
        ax.quiver(
            pts[:, 0],
            pts[:, 1],
            force[:, 0],
            force[:, 1],
            color=colour,
            alpha=0.5,
            angles="xy",
            scale_units="xy",
            scale=1.0,
            width=0.004,
        )
    goal = np.array([[0, 0], [4, 0], [4, 2], [0, 2], [0, 0]], dtype=float)
    ax.plot(goal[:, 0], goal[:, 1], "k-", lw=1.5)
    ok = "assembled" if run["success"] else "dead-lock"
    ax.set_title(f"{run['type']} {run['strategy']}: {ok}, {run['collisions']} coll.", fontsize=8)
    ax.set_aspect("equal")
    ax.tick_params(labelsize=6)


def _grid(by: dict, path: pathlib.Path, condition: int, columns: tuple, title: str) -> None:
    fig, axes = plt.subplots(len(TYPE_NAMES), len(columns), figsize=(3.5 * len(columns), 12))
    for i, t in enumerate(TYPE_NAMES):
        for j, s in enumerate(columns):
            if (t, s, condition) in by:
                _draw(axes[i, j], by[(t, s, condition)])
    fig.suptitle(f"{title}: foot traces (top view, cells) and force vectors, condition {condition}")
    # fixed margins: tight_layout measures every tick label, a third of the plotting time
    fig.subplots_adjust(left=0.03, right=0.99, bottom=0.03, top=0.93, wspace=0.2, hspace=0.3)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def write_plots(runs: list[dict], out: pathlib.Path, condition: int = 0) -> list[pathlib.Path]:
    """For the modes in ``runs``: a grid of every type x strategy for one condition
    (table1_traces.png: augmented and ours; table1_traces_paper.png: paper mode), and the two
    panels of Fig. 6 (augmented). The paper mode's grid is drawn in a forked process while this
    one draws the rest."""
    by = {(r["type"], r["strategy"], r["condition"]): r for r in runs if r["mode"] != "paper"}
    paper = {(r["type"], r["strategy"], r["condition"]): r for r in runs if r["mode"] == "paper"}
    files: list[pathlib.Path] = []
    child = None
    if paper:
        files.append(out / "table1_traces_paper.png")
        args = (paper, files[-1], condition, PAPER_STRATEGIES, "Paper mode")
        if "fork" in multiprocessing.get_all_start_methods():
            child = multiprocessing.get_context("fork").Process(target=_grid, args=args)
            child.start()
        else:
            _grid(*args)
    if by:
        files.append(out / "table1_traces.png")
        _grid(by, files[-1], condition, STRATEGY_COLUMNS, "Augmented and ours")
    for name, key in (
        ("fig6a_srs_greedy.png", ("SRS", "greedy")),
        ("fig6b_srz_slope.png", ("SRZ", "slope")),
    ):
        run = by.get((*key, condition))
        if run is None:
            continue
        fig, ax = plt.subplots(figsize=(7, 4))
        _draw(ax, run)
        ax.legend(title="metamodule", fontsize=7)
        fig.subplots_adjust(left=0.07, right=0.98, bottom=0.09, top=0.92)
        files.append(out / name)
        fig.savefig(files[-1], dpi=120)
        plt.close(fig)
    if child is not None:
        child.join()
        if child.exitcode != 0:
            raise RuntimeError(
                f"drawing {out / 'table1_traces_paper.png'} failed (exit code {child.exitcode})"
            )
    return files
