"""A build plan (planner.io.plan_format) as a page to read: Markdown with a picture per seed.

Seed ``n``'s picture shows the structure as it stands once seed ``n`` is filled: the seeds
before it in grey, seed ``n`` in its studio colour, all pictures in the same frame.
"""

from __future__ import annotations

import io
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from studio.core.palette import seed_colour  # noqa: E402

BUILT_COLOUR = (0.78, 0.80, 0.83, 1.0)
KIND_WORDS = {"step": "step", "turn": "turn", "fold": "fold into the seed"}
END_WORDS = {0: "foot (M1.A)", 1: "head (M2.B)"}


def picture_name(order: int) -> str:
    return f"seed-{order:02d}.png"


def seed_picture(plan: dict[str, Any], order: int, dpi: int = 72) -> bytes:
    """PNG of the structure once seed ``order`` is filled, that seed highlighted."""
    seeds = plan["seeds"]
    every = np.array([c for s in seeds for c in s["cells"]])
    lo = every.min(axis=0)
    size = every.max(axis=0) - lo + 1
    filled = np.zeros(size, dtype=bool)
    colours = np.zeros((*size, 4))
    for s in seeds[: order + 1]:
        rgba = (*(v / 255 for v in seed_colour(s["order"])), 1.0)
        for c in np.array(s["cells"]) - lo:
            filled[tuple(c)] = True
            colours[tuple(c)] = rgba if s["order"] == order else BUILT_COLOUR
    fig = plt.figure(figsize=(3.2, 3.2), dpi=dpi)
    try:
        ax = fig.add_subplot(projection="3d")
        ax.voxels(filled, facecolors=colours, edgecolor=(0.2, 0.2, 0.2, 0.4), linewidth=0.3)
        ax.set_box_aspect(tuple(int(v) for v in size))
        ax.set_xlim(0, size[0])
        ax.set_ylim(0, size[1])
        ax.set_zlim(0, size[2])
        ax.set_axis_off()
        ax.set_title(f"seed {order}", fontsize=9)
        buf = io.BytesIO()
        fig.savefig(buf, format="png", bbox_inches="tight")
    finally:
        plt.close(fig)
    return buf.getvalue()


def seed_pictures(plan: dict[str, Any]) -> dict[str, bytes]:
    """Every seed's picture, by file name (picture_name)."""
    return {picture_name(s["order"]): seed_picture(plan, s["order"]) for s in plan["seeds"]}


def _cells(cells: list[list[int]]) -> str:
    return " ".join(f"({c[0]},{c[1]},{c[2]})" for c in cells)


def plan_markdown(plan: dict[str, Any], pictures_dir: str) -> str:
    """The plan as Markdown; the pictures are linked as ``pictures_dir/seed-NN.png``."""
    by_seed = {mm["seed"]: mm for mm in plan["metamodules"] if mm["seed"] >= 0}
    spares = [mm["id"] for mm in plan["metamodules"] if mm["seed"] < 0]
    lines = [
        f"# Build plan: {plan['name']}",
        "",
        f"{len(plan['seeds'])} {plan['type']} metamodules fill {len(plan['seeds'])} seeds in "
        f"{plan['moves_total']} moves, {plan['duration_s']:.1f} s of lattice time "
        f"(strategy {plan['strategy']}, random seed {plan['random_seed']}).",
        "",
        "Cells are `(i,j,k)`: the cube [i, i+1] x [j, j+1] x [k, k+1] in 110 mm cells, +z up, "
        "k = 0 on the floor. A metamodule's four cells are listed in chain order "
        "(M1.A, M1.B, M2.A, M2.B). Moves of different metamodules overlap in time; a "
        "metamodule's own moves are in order. Seeds are filled in the order below.",
        "",
    ]
    for s in plan["seeds"]:
        mm = by_seed.get(s["order"])
        lines += [
            f"## Seed {s['order']} ({s['shape']}): {_cells(s['cells'])}",
            "",
            f"![seed {s['order']}]({pictures_dir}/{picture_name(s['order'])})",
            "",
        ]
        if mm is None:
            lines += ["No metamodule ends in this seed.", ""]
            continue
        start = mm["start"]
        lines += [
            f"Metamodule {mm['id']} starts at {_cells(mm['start_cells'])} (configuration "
            f"{start['config']}, fixed end {END_WORDS.get(start['fixed_end'], start['fixed_end'])}"
            f") and makes {len(mm['moves'])} moves:",
            "",
            "| # | move | start (s) | takes (s) | cells before | cells after |",
            "| --- | --- | --- | --- | --- | --- |",
        ]
        for n, mv in enumerate(mm["moves"], 1):
            lines.append(
                f"| {n} | {KIND_WORDS.get(mv['kind'], mv['kind'])} | {mv['t_start_s']:.2f} | "
                f"{mv['duration_s']:.2f} | {_cells(mv['cells_before'])} | "
                f"{_cells(mv['cells_after'])} |"
            )
        lines.append("")
    if spares:
        lines += [f"Spare metamodules (no seed): {', '.join(map(str, spares))}.", ""]
    return "\n".join(lines)


__all__ = ["picture_name", "plan_markdown", "seed_picture", "seed_pictures"]
