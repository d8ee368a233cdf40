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
from sim.locomotion.fig10_report import PAPER_CM_S, significance, write_outputs
from sim.locomotion.gait import SETTINGS
from sim.locomotion.optimize import GaitRecord, run_gait

__all__ = [
    "BASELINES",
    "PAPER_BUDGET",
    "ROBOTS",
    "RunSpec",
    "campaign",
    "load_record",
    "run_campaign",
    "summarise",
    "write_outputs",
]

ROBOTS: tuple[str, ...] = ("PAR", "PER", "SRS", "SRZ", "quad6")
BASELINES: tuple[str, ...] = ("pso-paper", "cmaes", "random")
"""Optimisers run beside ours in the hybrid setting: the paper's two-layer PSO
(``sim.locomotion.pso_paper``; in a one-mode setting it is ours exactly, so it is run only where
modes are searched), CMA-ES and random search."""
PAPER_BUDGET: dict[str, int] = {"particles": 50, "iterations": 100, "runs": 10}
"""The paper's budget: 50 particles x 100 iterations, 10 runs per cell."""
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
    optimizer: str = "pso",
) -> list[RunSpec]:
    """Every run: ``optimizer`` for each setting, and each baseline in the hybrid setting,
    seeds seed0+r."""
    out = []
    robots, settings, baselines = tuple(robots), tuple(settings), tuple(baselines)
    for r in range(runs):  # run-major: a stopped campaign has every cell at the same depth
        for robot in robots:
            for s in settings:
                out.append(
                    RunSpec(
                        robot=robot,
                        setting=s,
                        optimizer=optimizer,
                        seed=seed0 + r,
                        particles=particles,
                        iterations=iterations,
                        duration=duration,
                    )
                )
            for b in baselines:
                if b == optimizer and BASELINE_SETTING in settings:
                    continue  # already one of the settings' runs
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


def load_record(path: pathlib.Path, spec: RunSpec) -> GaitRecord:
    """A kept run's record; refused (naming the file and field) if it is not this run's, e.g. a
    campaign directory of another budget resumed with this one."""
    rec = json.loads(path.read_text())
    want = {
        "robot": spec.robot,
        "mode": spec.setting,
        "optimizer": spec.optimizer,
        "seed": spec.seed,
        "particles": spec.particles,
        "iterations": spec.iterations,
    }
    for field, value in want.items():
        if rec.get(field) != value:
            raise ValueError(f"{path}: {field} is {rec.get(field)!r}, this campaign's is {value!r}")
    duration = rec.get("episode", {}).get("duration")
    if duration != spec.duration:
        raise ValueError(
            f"{path}: episode.duration is {duration!r}, this campaign's is {spec.duration!r}"
        )
    return rec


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
            records[spec.key] = load_record(path, spec)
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
            # a local cluster (no address) needs no dashboard: its processes take CPU from the runs
            if address:
                ray.init(address=address, log_to_driver=False)
            else:
                ray.init(include_dashboard=False, log_to_driver=False)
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


def _planned(specs: list[RunSpec]) -> dict[str, list[str]]:
    """Robot -> its columns, in campaign order (a cell with no finished run yet included)."""
    out: dict[str, list[str]] = {}
    for spec in specs:
        cols = out.setdefault(spec.robot, [])
        if spec.column not in cols:
            cols.append(spec.column)
    return out


def summarise(specs: list[RunSpec], records: dict[str, GaitRecord]) -> dict[str, Any]:
    """Per robot and column: validated means of the runs, their mean and spread (cm/s), the
    Mann-Whitney test of hybrid against each other column and the paper's figures; the JSON
    object of fig10.json. Runs of ``specs`` without a record (a campaign still running) are left
    out: each cell counts the runs it has."""
    cells: dict[str, dict[str, dict]] = {}
    done = [spec for spec in specs if spec.key in records]
    for spec in done:
        rec = records[spec.key]
        cell = cells.setdefault(spec.robot, {}).setdefault(
            spec.column,
            {
                "robot": spec.robot,
                "setting": spec.setting,
                "optimizer": spec.optimizer,
                "particles": spec.particles,
                "iterations": spec.iterations,
                "runs": 0,
                "run_records": [],
            },
        )
        cell["runs"] += 1
        cell["run_records"].append(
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
            v = np.array([r["validated_mean_cm_s"] for r in cell["run_records"]])
            cell["mean_cm_s"] = float(v.mean())
            cell["spread_cm_s"] = float(v.std())
            cell["max_cm_s"] = float(v.max())
    first = specs[0] if specs else None
    records = {s.key: records[s.key] for s in done}
    return {
        "budget": {
            "particles": first.particles if first else 0,
            "iterations": first.iterations if first else 0,
            "duration_s": first.duration if first else 0.0,
            "runs": len({s.seed for s in specs}),
            "runs_planned": len(specs),
            "runs_done": len(done),
        },
        "planned": _planned(specs),
        "paper": PAPER_CM_S,
        "significance": significance(cells),
        "episode": dataclasses.asdict(EpisodeSpec(duration=first.duration if first else 10.0)),
        "cells": cells,
        "diverged_episodes": int(sum(r["diverged_episodes"] for r in records.values())),
        "evaluations": int(sum(r["evaluations"] for r in records.values())),
        "selection_evaluations": int(
            sum(r.get("selection", {}).get("evaluations", 0) for r in records.values())
        ),
        "optimisation_s": float(sum(r["optimisation_s"] for r in records.values())),
    }
