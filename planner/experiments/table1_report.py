"""Table I's report: every cell in every mode beside the paper's, the summary, and whether each
mode reproduces the paper's three findings (docs/results/table1.md)."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from planner.control.force import OUR_STRATEGY, PAPER_STRATEGIES
from planner.experiments.stats import permutation_p, sign_flip_p
from planner.experiments.table1 import CONDITIONS, MODE_STRATEGIES, MODES, PAPER, Table1Run
from planner.geometry.metamodule import TYPE_NAMES

ALPHA = 0.05
"""Significance level of the orderings (one-sided)."""
SOURCE = "the paper's Table I"
"""The paper's own numbers, as a pseudo-mode of the findings."""
LABELS = {"paper": "paper mode", "augmented": "augmented", "ours": "ours"}


def _result(success: bool, collisions: int) -> str:
    if not success:
        return "*"
    return str(collisions) if collisions else "ok"


def _cell(r: Table1Run | None) -> str:
    if r is None:
        return "-"
    return f"{r['moves_mean']:.0f} / {_result(r['success'], r['collisions'])}"


def _paper_cell(type_name: str, strategy: str, condition: int) -> str:
    v = PAPER.get((type_name, strategy))
    if v is None:
        return "-"
    m, res = v[condition]
    return f"{m} / {res}"


def _paper_runs() -> list[Table1Run]:
    """The paper's Table I as runs (a dead-lock's collisions are not given: 0)."""
    return [
        {
            "mode": SOURCE,
            "type": t,
            "strategy": s,
            "condition": c,
            "success": res != "*",
            "moves_mean": float(m),
            "collisions": res if isinstance(res, int) else 0,
        }
        for (t, s), cells in PAPER.items()
        for c, (m, res) in enumerate(cells)
    ]


def _p(p: float) -> str:
    return f"p = {p:.3f}" if p >= 0.001 else "p < 0.001"


def _of(runs: Iterable[Table1Run], **want) -> list[Table1Run]:
    return [r for r in runs if all(r[k] == v for k, v in want.items())]


def finding_types(runs: list[Table1Run]) -> tuple[bool, str]:
    """SRZ and SRS better than PAR: more of their runs assemble (two-sample permutation test
    on success over the 3 strategies x 3 conditions of each type)."""
    good = [float(r["success"]) for t in ("SRZ", "SRS") for r in _of(runs, type=t)]
    par = [float(r["success"]) for r in _of(runs, type="PAR")]
    p = permutation_p(good, par)
    rates = {t: sum(r["success"] for r in _of(runs, type=t)) for t in TYPE_NAMES}
    ok = p < ALPHA
    text = (
        f"assembled SRZ {rates['SRZ']}, SRS {rates['SRS']}, PAR {rates['PAR']}, PER "
        f"{rates['PER']} of 9; SRZ+SRS > PAR: {_p(p)}"
    )
    return ok, text


def finding_moves(runs: list[Table1Run]) -> tuple[bool, str]:
    """Greedy takes the fewest moves: paired by (type, condition) where both runs assembled,
    greedy's moves per metamodule below slope's and below step's (sign-flip tests; a
    dead-lock's moves count how long it wandered, not what assembling took). The same tests
    over every pair are given beside them."""
    by = {(r["type"], r["strategy"], r["condition"]): r for r in runs}
    parts, ok = [], True
    for other in ("slope", "step"):
        pairs = [
            (by[(t, "greedy", c)], by[(t, other, c)])
            for t in TYPE_NAMES
            for c in CONDITIONS
            if (t, other, c) in by and (t, "greedy", c) in by
        ]
        both = [(g, o) for g, o in pairs if g["success"] and o["success"]]
        p = sign_flip_p([o["moves_mean"] - g["moves_mean"] for g, o in both])
        p_all = sign_flip_p([o["moves_mean"] - g["moves_mean"] for g, o in pairs])
        ok &= p < ALPHA
        if both:
            g_mean = np.mean([g["moves_mean"] for g, _ in both])
            o_mean = np.mean([o["moves_mean"] for _, o in both])
            parts.append(
                f"greedy < {other} over the {len(both)} pairs both assembled "
                f"({g_mean:.1f} against {o_mean:.1f}): {_p(p)}"
            )
        else:
            parts.append(f"greedy < {other}: no pair both assembled")
        parts.append(f"over all {len(pairs)} pairs: {_p(p_all)}")
    mean = {
        s: np.mean([r["moves_mean"] for r in runs if r["strategy"] == s]) for s in PAPER_STRATEGIES
    }
    text = (
        f"moves/metamodule, every run: greedy {mean['greedy']:.1f}, slope {mean['slope']:.1f}, "
        f"step {mean['step']:.1f}; " + "; ".join(parts)
    )
    return ok, text


def finding_repulsion(runs: list[Table1Run]) -> tuple[bool, str]:
    """Repelling fields do not reduce collisions: paired by (type, condition), slope's and step's
    collisions are not significantly below greedy's (sign-flip tests of greedy > each);
    reproduced when neither is."""
    by = {(r["type"], r["strategy"], r["condition"]): r["collisions"] for r in runs}
    total = {s: sum(v for (_, st, _), v in by.items() if st == s) for s in PAPER_STRATEGIES}
    parts, reduced = [], False
    for other in ("slope", "step"):
        d = [
            by[(t, "greedy", c)] - by[(t, other, c)]
            for t in TYPE_NAMES
            for c in CONDITIONS
            if (t, other, c) in by and (t, "greedy", c) in by
        ]
        p = sign_flip_p(d)
        reduced |= p < ALPHA
        parts.append(f"{other} < greedy: {_p(p)}")
    text = (
        f"collisions greedy {total['greedy']}, slope {total['slope']}, step {total['step']}; "
        + ", ".join(parts)
    )
    return not reduced, text


FINDINGS = (
    ("SRZ and SRS better than PAR", finding_types),
    ("greedy takes the fewest moves", finding_moves),
    ("repulsion does not reduce collisions", finding_repulsion),
)


def character_lines(runs: list[Table1Run]) -> list[str]:
    """The findings section: per finding, per mode (and the paper's own numbers), reproduced or
    not, with the figures and the tests."""
    lines = [
        "## Character: the paper's three findings, mode by mode",
        "",
        f"One-sided permutation tests (planner/experiments/stats.py; exact, or {20000} seeded",
        f"draws), significant at p < {ALPHA}. Every test runs over the paper's three strategies;",
        "the first row of each finding applies the same tests to the values read from the",
        "paper's Table I",
        "(its dead-locks give no collision count: 0 there).",
        "",
        "| finding | mode | reproduced | figures and tests |",
        "|---|---|---|---|",
    ]
    sources = [(SOURCE, _paper_runs())]
    sources += [(m, _of(runs, mode=m)) for m in MODES if m != "ours"]
    for name, test in FINDINGS:
        for mode, rs in sources:
            rs = [r for r in rs if r["strategy"] in PAPER_STRATEGIES]
            if not rs:
                continue
            ok, text = test(rs)
            label = LABELS.get(mode, mode)
            lines.append(f"| {name} | {label} | {'yes' if ok else '**no**'} | {text} |")
    return lines


def _summary_lines(runs: list[Table1Run]) -> list[str]:
    """Per mode and strategy: assembled, collision-free, moves, collisions, bumps; per type."""
    lines: list[str] = []
    lines += [
        "",
        "## Summary",
        "",
        "| mode | strategy | assembled | collision-free | moves/metamodule (assembled) |"
        " collisions (pairs) | bumps | paper assembled |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for m in MODES:
        for s in MODE_STRATEGIES[m]:
            rs = _of(runs, mode=m, strategy=s)
            if not rs:
                continue
            ok = sum(r["success"] for r in rs)
            free = sum(r["success"] and r["collisions"] == 0 for r in rs)
            moves = np.mean([r["moves_mean"] for r in rs if r["success"]]) if ok else float("nan")
            coll = sum(r["collisions"] for r in rs)
            bumps = sum(r["bumps"] for r in rs)
            paper = [res for (_, st), v in PAPER.items() if st == s for (_, res) in v]
            pap = f"{sum(x != '*' for x in paper)} of {len(paper)}" if paper else "-"
            lines.append(
                f"| {LABELS[m]} | {s} | {ok} of {len(rs)} | {free} of {len(rs)} | {moves:.1f} | {coll} "
                f"| {bumps} | {pap} |"
            )
    lines += [
        "",
        "Assembled by type (the paper's three strategies x 3 conditions):",
        "",
        "| type | the paper's Table I | "
        + " | ".join(LABELS[m] for m in MODES if m != "ours")
        + " |",
    ]
    lines.append("|---|---|" + "---|" * (len(MODES) - 1))
    for t in TYPE_NAMES:
        paper = [res for (tt, _), v in PAPER.items() if tt == t for (_, res) in v]
        row = [f"{sum(x != '*' for x in paper)} of {len(paper)}"]
        for m in MODES:
            if m == "ours":
                continue
            rs = _of(runs, mode=m, type=t)
            row.append(f"{sum(r['success'] for r in rs)} of {len(rs)}" if rs else "-")
        lines.append(f"| {t} | " + " | ".join(row) + " |")
    return lines


def table1_markdown(runs: list[Table1Run]) -> str:
    """Every cell of the table in every mode beside the paper's, the summary per mode and
    strategy, the findings, and each mode's wall time (its runs' ``mode_wall_s``)."""
    walls = {r["mode"]: r["mode_wall_s"] for r in runs if "mode_wall_s" in r}
    by = {(r["mode"], r["type"], r["strategy"], r["condition"]): r for r in runs}
    lines = [
        "# Table I, regenerated",
        "",
        "Each cell: average moves per metamodule / result (`ok` = assembled without collision,",
        "a number = assembled with that many collisions, `*` = dead-lock). Columns: the paper's",
        "values (read from the paper's Table I; blank result cells read as successes), paper",
        "mode (the paper's strategies as the paper describes them), augmented (the paper's force",
        "fields on our navigation) and ours (`reserve`, the same type and condition; the paper",
        "has no such strategy). A collision is a pair of metamodules whose clouds overlapped,",
        'once per pair and run (docs/assembly.md, "Counting collisions"); `bumps` counts every',
        'stopped transition. Modes and recipes: docs/assembly.md, "Paper mode".',
        "",
        "| exp | type | strategy | condition | paper | paper mode | augmented | ours |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for t in TYPE_NAMES:
        for k, s in enumerate(PAPER_STRATEGIES):
            for c in CONDITIONS:
                cells = [
                    _paper_cell(t, s, c),
                    _cell(by.get(("paper", t, s, c))),
                    _cell(by.get(("augmented", t, s, c))),
                    _cell(by.get(("ours", t, OUR_STRATEGY, c))),
                ]
                lines.append(f"| {3 * k + c + 1} | {t} | {s} | {c} | " + " | ".join(cells) + " |")
    lines += _summary_lines(runs)
    lines += [
        "",
        *character_lines(runs),
        "",
        'Where paper mode does not reproduce a finding, why, traced: docs/assembly.md, "Paper',
        'mode, traced", with [table1_paper_reach.png](table1_paper_reach.png) (each',
        "metamodule's distance to the active seed over a run, bumps marked) and",
        "[table1_traces_paper.png](table1_traces_paper.png) (foot traces and forces, condition",
        "0); augmented and ours: [table1_traces.png](table1_traces.png).",
    ]
    if walls:
        lines += [
            "",
            "Wall time of each mode's runs (`roombots table1`, 2 processes): "
            + ", ".join(f"{LABELS[m]} {w:.1f} s" for m, w in walls.items()),
        ]
    return "\n".join(lines) + "\n"


__all__ = ["FINDINGS", "character_lines", "table1_markdown"]
