"""Fig. 10's report: the paper's figures beside ours, the significance of "hybrid is fastest",
and fig10.json / fig10.md / fig10.png."""

from __future__ import annotations

import json
import pathlib
from typing import Any

import numpy as np

HYBRID = "hybrid"
"""The column every other one is tested against (our two-layer PSO, fully hybrid)."""

PAPER_CM_S: dict[str, Any] = {
    "source": (
        "its text says the PER metamodule reaches about 11 cm/s (hybrid); Quad6 33 cm/s with "
        "the optimised hybrid gait of Fig. 12 against 21 cm/s for the hand-designed walking gait; "
        "the other cells of its Fig. 10 are bars without printed values and were not read here"
    ),
    "cells": {"PER": {"hybrid": 11.0}, "quad6": {"hybrid": 33.0, "hand-designed walk": 21.0}},
}
"""The paper's speeds (cm/s) that its text states."""


def mann_whitney(a: list[float], b: list[float]) -> dict[str, Any]:
    """One-sided Mann-Whitney U test of ``a`` > ``b`` (exact for small samples without ties)."""
    from scipy.stats import mannwhitneyu

    out: dict[str, Any] = {"n_hybrid": len(a), "n_other": len(b)}
    if not a or not b:
        return {**out, "u": None, "p": None}
    res = mannwhitneyu(a, b, alternative="greater")
    return {**out, "u": float(res.statistic), "p": float(res.pvalue)}


def significance(cells: dict[str, dict[str, dict]]) -> dict[str, dict[str, dict[str, Any]]]:
    """Per robot, hybrid against each other column: one-sided Mann-Whitney over the runs'
    validated speeds (p < 0.05 is the claim "hybrid is faster")."""
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for robot, cols in cells.items():
        if HYBRID not in cols:
            continue
        h = [r["validated_mean_cm_s"] for r in cols[HYBRID]["run_records"]]
        out[robot] = {
            c: mann_whitney(h, [r["validated_mean_cm_s"] for r in cell["run_records"]])
            for c, cell in cols.items()
            if c != HYBRID
        }
    return out


def _p(test: dict[str, Any] | None) -> str:
    if not test or test.get("p") is None:
        return ""
    return f"p = {test['p']:.3g} (n {test['n_hybrid']} / {test['n_other']})"


def _layout(summary: dict[str, Any]) -> tuple[list[str], list[str]]:
    """(robots, columns) of the table and figure: every planned cell, finished or not."""
    planned = summary.get("planned") or {r: list(c) for r, c in summary["cells"].items()}
    columns: list[str] = []
    for cols in planned.values():
        for c in cols:
            if c not in columns:
                columns.append(c)
    return list(planned), columns


def report_lines(summary: dict[str, Any]) -> list[str]:
    """fig10.md: the table with n per cell, the paper's figures and the tests."""
    robots, columns = _layout(summary)
    b = summary["budget"]
    paper = summary.get("paper", PAPER_CM_S)
    done = b.get("runs_done")
    lines = [
        "# Fig. 10 regenerated",
        "",
        f"{b['particles']} particles x {b['iterations']} iterations per run, up to {b['runs']} "
        f"runs per cell"
        + (f" ({done} of {b['runs_planned']} runs finished)" if done is not None else "")
        + f", {b['duration_s']} s episodes; validated speed (mean of 10 perturbed starts of each "
        "run's gait, chosen among its 10 best by re-scoring from 5 other starts), mean +- spread "
        "over runs, cm/s, and n = runs in the cell.",
        "",
        "| robot | " + " | ".join(columns) + " | paper (text) |",
        "| --- |" + " --- |" * (len(columns) + 1),
    ]
    for r in robots:
        row = []
        for c in columns:
            cell = summary["cells"].get(r, {}).get(c)
            row.append(
                "(n 0)"
                if cell is None
                else f"{cell['mean_cm_s']:.2f} +- {cell['spread_cm_s']:.2f} (n {cell['runs']})"
            )
        ref = paper["cells"].get(r, {})
        lines.append(
            f"| {r} | "
            + " | ".join(row)
            + " | "
            + ", ".join(f"{k} {v:g}" for k, v in ref.items())
            + " |"
        )
    lines += ["", f"Paper: {paper['source']}.", ""]
    sig = summary.get("significance", {})
    if sig:
        lines += [
            "Hybrid against each column: one-sided Mann-Whitney U test over the runs' validated "
            "speeds (H1: hybrid faster), p and n (hybrid / other).",
            "",
            "| robot | " + " | ".join(c for c in columns if c != HYBRID) + " |",
            "| --- |" + " --- |" * (len(columns) - 1),
        ]
        for r in robots:
            lines.append(
                f"| {r} | "
                + " | ".join(_p(sig.get(r, {}).get(c)) for c in columns if c != HYBRID)
                + " |"
            )
        lines.append("")
    lines += [
        f"Evaluations: {summary['evaluations']} in the searches, "
        f"{summary.get('selection_evaluations', 0)} re-scoring the runs' best candidates, "
        f"10 per run validating; diverged episodes (scored 0): "
        f"{summary['diverged_episodes']}, optimisation time {summary['optimisation_s']:.0f} s.",
    ]
    return lines


def write_outputs(out_dir: pathlib.Path, summary: dict[str, Any]) -> None:
    """fig10.json, fig10.md (table) and fig10.png (bars with spread, n per bar) in ``out_dir``."""
    (out_dir / "fig10.json").write_text(json.dumps(summary, indent=1))
    (out_dir / "fig10.md").write_text("\n".join(report_lines(summary)) + "\n")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    robots, columns = _layout(summary)
    b = summary["budget"]
    fig, ax = plt.subplots(figsize=(11, 4.8))
    width = 0.8 / max(len(columns), 1)
    xs = np.arange(len(robots))
    for k, c in enumerate(columns):
        cells = [summary["cells"].get(r, {}).get(c, {}) for r in robots]
        means = [cell.get("mean_cm_s", 0.0) for cell in cells]
        spreads = [cell.get("spread_cm_s", 0.0) for cell in cells]
        pos = xs + (k - (len(columns) - 1) / 2) * width
        ax.bar(
            pos,
            means,
            width,
            yerr=spreads,
            capsize=3,
            label=c,
            hatch="//" if "(" in c else None,
        )
        for x, m, s, cell in zip(pos, means, spreads, cells, strict=True):
            if cell:
                ax.text(x, m + s + 0.3, f"n{cell['runs']}", ha="center", fontsize=6)
    paper = summary.get("paper", PAPER_CM_S)["cells"]
    for i, r in enumerate(robots):
        for name, v in paper.get(r, {}).items():
            ax.hlines(v, i - 0.45, i + 0.45, colors="k", linestyles="--", linewidth=1)
            ax.text(i + 0.46, v, f"paper {name} {v:g}", fontsize=6, va="center")
    ax.set_xticks(xs, robots)
    ax.set_ylabel("speed (cm/s)")
    ax.set_title(
        f"Fig. 10: {b['particles']} x {b['iterations']} per run, n = runs per bar "
        f"(up to {b['runs']}); dashed: the paper's text"
    )
    ax.legend(fontsize=7, ncols=4)
    fig.tight_layout()
    fig.savefig(out_dir / "fig10.png", dpi=120)
    plt.close(fig)
