"""The design session without a GUI: edits, the live recipe, and what its listeners hear."""

from __future__ import annotations

import threading
import time

import pytest

from studio.core import service
from studio.core.service import RecipeOutcome
from studio.core.session import SCENE_WAIT_S, DesignSession

LINE = [(4, 4, 0), (5, 4, 0), (6, 4, 0), (7, 4, 0)]


class GatedSolver:
    """A solver that answers (an outcome without a recipe) only once ``gate`` is set."""

    def __init__(self) -> None:
        self.gate = threading.Event()
        self.calls: list[tuple[list, str]] = []

    def __call__(self, cells, type_name: str) -> RecipeOutcome:
        self.calls.append((list(cells), type_name))
        self.gate.wait(10)
        return RecipeOutcome(list(cells), type_name, error={"code": "count", "message": "x"})


@pytest.fixture()
def gated():
    solver = GatedSolver()
    session = DesignSession(solver=solver)
    heard: list[bool] = []
    session.on_change(heard.append)
    yield session, solver, heard
    solver.gate.set()
    session.close()


def test_an_edit_is_told_at_once_and_the_scene_after_the_wait(gated):
    session, solver, heard = gated
    with session.lock:
        session.editor.add(LINE)
    session.edited()
    assert heard == [False]  # the text at once; the scene waits for the recipe
    assert session.current_outcome() is None
    time.sleep(SCENE_WAIT_S + 0.2)
    assert heard == [False, True]  # no recipe yet: the edit alone after SCENE_WAIT_S
    solver.gate.set()
    assert session.worker.wait_idle(10)
    time.sleep(0.05)
    assert heard == [False, True, True]
    outcome = session.current_outcome()
    assert outcome is not None and outcome.error["code"] == "count"
    assert solver.calls == [(sorted(LINE), "SRZ")]


def test_a_quick_recipe_draws_the_scene_once(gated):
    session, solver, heard = gated
    solver.gate.set()
    session.load_cells("line", LINE)
    assert session.design_name == "line" and session.editor.cells == set(LINE)
    assert session.worker.wait_idle(10)
    time.sleep(SCENE_WAIT_S + 0.2)
    # the recipe's refresh replaced the waiting one (a quick one may come before the text's)
    assert sorted(heard) == [False, True]
    assert session.recipe_is_current()


def test_an_edit_makes_the_recipe_stale(gated):
    session, solver, heard = gated
    solver.gate.set()
    session.load_cells("line", LINE)
    assert session.worker.wait_idle(10)
    assert session.recipe_is_current()
    solver.gate.clear()
    with session.lock:
        session.editor.remove([LINE[-1]])
    session.edited()
    assert not session.recipe_is_current() and session.current_outcome() is None
    session.set_type("PER")
    solver.gate.set()
    assert session.worker.wait_idle(10)
    time.sleep(0.05)
    assert session.type_name == "PER" and solver.calls[-1] == (sorted(LINE[:-1]), "PER")


def test_a_type_change_makes_the_recipe_stale(gated):
    session, solver, heard = gated
    solver.gate.set()
    session.load_cells("line", LINE)
    assert session.worker.wait_idle(10) and session.current_outcome().type_name == "SRZ"
    solver.gate.clear()
    session.set_type("PER")  # the cells are the same; the SRZ recipe is not PER's
    assert session.current_outcome() is None
    solver.gate.set()
    assert session.worker.wait_idle(10)
    time.sleep(0.05)
    assert session.current_outcome().type_name == "PER"


def test_a_loaded_recipe_is_shown_and_the_solver_does_not_replace_it(gated):
    session, solver, heard = gated
    recipe = service.generate_recipe(LINE, "SRZ", time_limit_s=30).recipe
    assert recipe is not None
    with session.lock:
        session.editor.add([(0, 0, 0)])
    session.edited()  # a solve under way while the file comes
    session.load_recipe(recipe)
    assert session.imported_recipe and session.editor.cells == set(recipe.cells)
    assert session.type_name == recipe.type_name and session.design_name == recipe.name
    outcome = session.current_outcome()
    assert outcome is not None and outcome.recipe is recipe and outcome.recipe_json
    assert heard[-1] is True  # shown with the scene
    solver.gate.set()
    assert session.worker.wait_idle(10)
    time.sleep(0.05)
    assert session.current_outcome() is outcome  # the stale solve's result is dropped
