"""Table I's report: every mode's cell beside the paper's, and the findings' verdicts."""

from __future__ import annotations

import planner.experiments.table1 as table1
from planner.experiments.table1_report import character_lines, table1_markdown


def _runs(success_of, moves_of, collisions_of):
    return [
        {
            "mode": m,
            "type": t,
            "strategy": s,
            "condition": c,
            "success": success_of(t, s),
            "moves_mean": float(moves_of(t, s, c)),
            "collisions": collisions_of(s, c),
            "bumps": 2 * collisions_of(s, c),
            "mode_wall_s": 1.5,
        }
        for (m, t, s, c) in table1.table_jobs()
    ]


def test_a_mode_that_behaves_like_the_paper_reproduces_all_three():
    runs = _runs(
        lambda t, s: t != "PAR",
        lambda t, s, c: {"greedy": 15, "slope": 25, "step": 30}.get(s, 20) + c,
        lambda s, c: {"greedy": 0, "slope": 1, "step": 1}.get(s, 0),
    )
    rows = [r for r in character_lines(runs) if r.startswith("| ") and "augmented" in r]
    assert len(rows) == 3 and all("| yes |" in r for r in rows)


def test_fewer_collisions_with_repulsion_is_not_reproduced_and_the_cells_line_up():
    runs = _runs(
        lambda t, s: True,
        lambda t, s, c: 20,
        lambda s, c: {"greedy": 3, "slope": 1, "step": 0}.get(s, 0),
    )
    row = next(r for r in character_lines(runs) if "repulsion" in r and "paper mode" in r)
    assert "| **no** |" in row
    md = table1_markdown(runs)
    # exp 1 of PAR: the paper's 33 / *, then paper mode, augmented (greedy) and ours
    assert "| 1 | PAR | greedy | 0 | 33 / * | 20 / 3 | 20 / 3 | 20 / ok |" in md
    assert "paper mode 1.5 s, augmented 1.5 s, ours 1.5 s" in md
