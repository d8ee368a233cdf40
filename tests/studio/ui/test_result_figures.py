"""The Assemble tab's figures of a run that did not build say what to try."""

from __future__ import annotations

from studio.ui.assembly_panel import best_strategy, result_figures


def test_a_dead_lock_says_what_to_try():
    res = {
        "success": False,
        "deadlock": "cannot fold into seed 2: cloud blocked",
        "strategy": "greedy",
        "world": "mujoco",
    }
    text = result_figures(res)
    assert "Dead-lock: cannot fold into seed 2" in text
    assert "Try the **reserve** strategy" in text and "the lattice world" in text
    reserve = result_figures({**res, "strategy": "reserve", "world": "lattice"})
    assert reserve.endswith("Try another random seed.")


def test_a_built_run_suggests_nothing():
    assert "Try" not in result_figures({"success": True, "strategy": "greedy"})


def test_the_default_strategy_is_the_best_there_is():
    assert best_strategy(("greedy", "slope", "reserve")) == "reserve"
    assert best_strategy(("greedy", "slope")) == "greedy"
