"""The paper's Fig. 10 campaign: robots x joint-mode settings x runs, plus baselines beside.

Each run is one optimisation (sim.locomotion.optimize.run_gait) whose gait record is kept as
``DIR/runs/<robot>_<setting>_<optimizer>_s<seed>.json`` (itself a replayable gait file); a run
whose file exists is skipped, so an interrupted campaign resumes. Runs go either one after the
other in this process (``local``) or as Ray tasks (``ray``, one CPU and one physics thread each).
Results do not depend on the backend: every run is seeded and MuJoCo's rollout is deterministic.
"""

from __future__ import annotations

import dataclasses
import json
import pathlib
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

import numpy as np

from sim.locomotion.evaluate import EpisodeSpec
from sim.locomotion.gait import SETTINGS
from sim.locomotion.optimize import GaitRecord, run_gait

ROBOTS: tuple[str, ...] = ("PAR", "PER", "SRS", "SRZ", "quad6")
BASELINES: tuple[str, ...] = ("cmaes", "random")
BASELINE_SETTING = "hybrid"


@dataclass(frozen=True)
class RunSpec:
    """One optimisation run of the campaign."""

    robot: str
    setting: str
    optimizer: str
    seed: int
    particles: int
    iterations: int
    duration: float
    """Episode length (s)."""

    @property
    def key(self) -> str:
        return f"{self.robot}_{self.setting}_{self.optimizer}_s{self.seed}"

    @property
    def column(self) -> str:
        return self.setting if self.optimizer == "pso" else f"{self.setting} ({self.optimizer})"


def campaign(
    runs: int,
    particles: int = 50,
    iterations: int = 100,
    duration: float = EpisodeSpec.duration,
    robots: Iterable[str] = ROBOTS,
    settings: Iterable[str] = tuple(SETTINGS),
    baselines: Iterable[str] = BASELINES,
    seed0: int = 0,
) -> list[RunSpec]:
    """Every run: PSO for each setting, and each baseline in the hybrid setting, seeds seed0+r."""
    out = []
    robots, settings, baselines = tuple(robots), tuple(settings), tuple(baselines)
    for r in range(runs):  # run-major: a stopped campaign has every cell at the same depth
        for robot in robots:
            for s in settings:
                out.append(
                    RunSpec(
                        robot=robot,
                        setting=s,
                        optimizer="pso",
                        seed=seed0 + r,
                        particles=particles,
                        iterations=iterations,
                        duration=duration,
                    )
                )
            for b in baselines:
                out.append(
                    RunSpec(
                        robot=robot,
                        setting=BASELINE_SETTING,
                        optimizer=b,
                        seed=seed0 + r,
                        particles=particles,
                        iterations=iterations,
                        duration=duration,
                    )
                )
    return out


def execute(spec: RunSpec, nthread: int = 2) -> GaitRecord:
    """Run one optimisation and return its gait record."""
    return run_gait(
        spec.robot,
        spec.setting,
        spec.optimizer,
        spec.particles,
        spec.iterations,
        spec.seed,
        EpisodeSpec(duration=spec.duration),
        nthread=nthread,
    )


def _save(path: pathlib.Path, record: GaitRecord) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(record, indent=1))
    tmp.replace(path)


def run_campaign(
    out_dir: pathlib.Path,
    specs: list[RunSpec],
    backend: str = "local",
    address: str | None = None,
    nthread: int = 2,
    on_done: Callable[[RunSpec, GaitRecord, bool], None] | None = None,
) -> dict[str, GaitRecord]:
    """Run (or load) every run; returns key -> record. ``on_done(spec, record, cached)``."""
    runs_dir = out_dir / "runs"
    runs_dir.mkdir(parents=True, exist_ok=True)
    records: dict[str, GaitRecord] = {}
    todo = []
    for spec in specs:
        path = runs_dir / f"{spec.key}.json"
        if path.is_file():
            records[spec.key] = json.loads(path.read_text())
            if on_done:
                on_done(spec, records[spec.key], True)
        else:
            todo.append(spec)
    if backend == "local":
        for spec in todo:
            records[spec.key] = execute(spec, nthread)
            _save(runs_dir / f"{spec.key}.json", records[spec.key])
            if on_done:
                on_done(spec, records[spec.key], False)
    elif backend == "ray":
        import ray

        if not ray.is_initialized():
            ray.init(address=address, log_to_driver=False)
        task = ray.remote(num_cpus=1)(execute)
        # ray types a remote function by its required parameters only (nthread has a default)
        pending = {task.remote(spec, 1): spec for spec in todo}  # pyright: ignore[reportCallIssue]
        while pending:
            done, _ = ray.wait(list(pending), num_returns=1)
            spec = pending.pop(done[0])
            records[spec.key] = ray.get(done[0])
            _save(runs_dir / f"{spec.key}.json", records[spec.key])
            if on_done:
                on_done(spec, records[spec.key], False)
    else:
        raise ValueError(f"unknown backend {backend!r}; valid: local, ray")
    return records


def summarise(specs: list[RunSpec], records: dict[str, GaitRecord]) -> dict[str, Any]:
    """Per robot and column: validated means of the runs, their mean and spread (cm/s); the
    JSON object of fig10.json."""
    cells: dict[str, dict[str, dict]] = {}
    for spec in specs:
        rec = records[spec.key]
        cell = cells.setdefault(spec.robot, {}).setdefault(spec.column, {"runs": []})
        cell["runs"].append(
            {
                "seed": spec.seed,
                "validated_mean_cm_s": rec["validated"]["mean_cm_s"],
                "validated_spread_cm_s": rec["validated"]["spread_cm_s"],
                "best_cm_s": rec["best_fitness_cm_s"],
                "modes": [j["mode"] for j in rec["joints"]],
                "diverged_episodes": rec["diverged_episodes"],
                "optimisation_s": rec["optimisation_s"],
            }
        )
    for robot in cells.values():
        for cell in robot.values():
            v = np.array([r["validated_mean_cm_s"] for r in cell["runs"]])
            cell["mean_cm_s"] = float(v.mean())
            cell["spread_cm_s"] = float(v.std())
            cell["max_cm_s"] = float(v.max())
    first = specs[0] if specs else None
    return {
        "budget": {
            "particles": first.particles if first else 0,
            "iterations": first.iterations if first else 0,
            "duration_s": first.duration if first else 0.0,
            "runs": len({s.seed for s in specs}),
        },
        "episode": dataclasses.asdict(EpisodeSpec(duration=first.duration if first else 10.0)),
        "cells": cells,
        "diverged_episodes": int(sum(r["diverged_episodes"] for r in records.values())),
        "evaluations": int(sum(r["evaluations"] for r in records.values())),
        "selection_evaluations": int(
            sum(r.get("selection", {}).get("evaluations", 0) for r in records.values())
        ),
        "optimisation_s": float(sum(r["optimisation_s"] for r in records.values())),
    }


def write_outputs(out_dir: pathlib.Path, summary: dict[str, Any]) -> None:
    """fig10.json, fig10.md (table) and fig10.png (bars with spread) in ``out_dir``."""
    (out_dir / "fig10.json").write_text(json.dumps(summary, indent=1))
    robots = list(summary["cells"])
    columns: list[str] = []
    for r in robots:
        for c in summary["cells"][r]:
            if c not in columns:
                columns.append(c)
    b = summary["budget"]
    lines = [
        "# Fig. 10 regenerated",
        "",
        f"{b['runs']} runs per cell, {b['particles']} particles x {b['iterations']} iterations, "
        f"{b['duration_s']} s episodes; validated speed (mean of 10 perturbed starts of each run's "
        "gait, chosen among its 10 best by re-scoring from 5 other starts), mean +- spread "
        "over runs, cm/s.",
        "",
        "| robot | " + " | ".join(columns) + " |",
        "| --- |" + " --- |" * len(columns),
    ]
    for r in robots:
        row = []
        for c in columns:
            cell = summary["cells"][r].get(c)
            row.append(
                "" if cell is None else f"{cell['mean_cm_s']:.2f} +- {cell['spread_cm_s']:.2f}"
            )
        lines.append(f"| {r} | " + " | ".join(row) + " |")
    lines += [
        "",
        f"Evaluations: {summary['evaluations']} in the searches, "
        f"{summary.get('selection_evaluations', 0)} re-scoring the runs' best candidates, "
        f"10 per run validating; diverged episodes (scored 0): "
        f"{summary['diverged_episodes']}, optimisation time {summary['optimisation_s']:.0f} s.",
    ]
    (out_dir / "fig10.md").write_text("\n".join(lines) + "\n")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(10, 4.5))
    width = 0.8 / max(len(columns), 1)
    xs = np.arange(len(robots))
    for k, c in enumerate(columns):
        means = [summary["cells"][r].get(c, {}).get("mean_cm_s", 0.0) for r in robots]
        spreads = [summary["cells"][r].get(c, {}).get("spread_cm_s", 0.0) for r in robots]
        hatch = "//" if "(" in c else None
        ax.bar(
            xs + (k - (len(columns) - 1) / 2) * width,
            means,
            width,
            yerr=spreads,
            capsize=3,
            label=c,
            hatch=hatch,
        )
    ax.set_xticks(xs, robots)
    ax.set_ylabel("speed (cm/s)")
    ax.set_title(f"Fig. 10: {b['runs']} runs, {b['particles']} x {b['iterations']} per run")
    ax.legend(fontsize=8, ncols=3)
    fig.tight_layout()
    fig.savefig(out_dir / "fig10.png", dpi=120)
    plt.close(fig)
