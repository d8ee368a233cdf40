"""The design every panel of the studio shares: the voxel editor, its live recipe and who to tell
when either changes. No GUI here (no viser): the panels and the scene listen to it.

All connected browsers see and edit the same design (a studio is a single workspace). Panel
callbacks run in viser's thread pool; ``DesignSession.lock`` serialises edits, and recipe
solving runs in a ``RecipeWorker`` thread so that a click never waits for the solver.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterable
from typing import TYPE_CHECKING

from studio.core.editor import Bounds, Cell, VoxelEditor
from studio.core.recipe_worker import RecipeWorker, Solver
from studio.core.service import RecipeOutcome, generate_recipe, recipe_to_json

if TYPE_CHECKING:
    from planner.recipes.solver import Recipe

SCENE_WAIT_S = 0.25
"""How long the scene waits after an edit for its recipe before drawing the edit alone (s): a
chair's solve takes about a tenth of a second (docs/studio.md, "Figures"), and drawing the edit
first costs a software-rendered browser one more frame before the recipe's."""

Listener = Callable[[bool], None]
"""Called after the design or its recipe changed, with ``scene``: False for the text-only
redraw right after an edit (the scene waits up to SCENE_WAIT_S for the recipe), True when the
scene should be drawn as well."""


class DesignSession:
    """The shared design: editor, lock, the recipe outcome and its listeners."""

    def __init__(
        self,
        bounds: Bounds | None = None,
        recipe_time_limit_s: float = 5.0,
        type_name: str = "SRZ",
        solver: Solver | None = None,
    ) -> None:
        """``solver`` (cells, type name) -> RecipeOutcome replaces the recipe solver (tests)."""
        self.bounds = bounds or Bounds()
        """The floor and height the design lives in (cells)."""
        self.editor = VoxelEditor(bounds=self.bounds)
        self.lock = threading.RLock()
        """Held while reading or changing the design, the outcome and the names together."""
        self.type_name = type_name
        """The metamodule type the recipe is solved for."""
        self.design_name = "design"
        """The design's name (file names, the library, gait robots)."""
        self.outcome: RecipeOutcome | None = None
        """The latest recipe outcome; it belongs to the design while ``recipe_is_current()``."""
        self.outcome_revision = -1
        """The editor revision ``outcome`` was solved (or loaded) for."""
        self.imported_recipe = False
        """True while the shown recipe came from a file rather than from the solver."""
        self.listeners: list[Listener] = []
        """Called in order, outside the lock, after every change (``on_change``)."""
        self.worker = RecipeWorker(self._on_recipe, solver=solver, time_limit_s=recipe_time_limit_s)
        self._scene_timer: threading.Timer | None = None

    def on_change(self, listener: Listener) -> None:
        self.listeners.append(listener)

    # --- reading ------------------------------------------------------------------------------
    def recipe_is_current(self) -> bool:
        """The outcome is of the design as it is now and of the chosen type (a type change
        leaves the cells as they were: the last type's recipe is not this one's)."""
        with self.lock:
            return (
                self.outcome is not None
                and self.outcome_revision == self.editor.revision
                and self.outcome.type_name == self.type_name
            )

    def current_outcome(self) -> RecipeOutcome | None:
        """The outcome of the design as it is now, or None while it is being solved."""
        with self.lock:
            return self.outcome if self.recipe_is_current() else None

    def recipe_document(self) -> dict | None:
        """The current recipe as a recipe file's JSON, named after the design (the solver
        names none), or None without a valid current recipe."""
        with self.lock:
            outcome = self.current_outcome()
            if outcome is None or not outcome.ok or outcome.recipe_json is None:
                return None
            return {**outcome.recipe_json, "name": self.design_name}

    # --- changing -----------------------------------------------------------------------------
    def edited(self) -> None:
        """Call after every change of ``editor`` (with or without the lock held).

        The listeners hear of the edit at once without the scene, then with the scene when the
        recipe comes or after ``SCENE_WAIT_S``, so a quick solve costs a software-rendered
        browser one frame, not two."""
        with self.lock:
            self.imported_recipe = False
            self.worker.submit(self.editor.cells, self.type_name)
            if self._scene_timer is not None:
                self._scene_timer.cancel()
            self._scene_timer = threading.Timer(SCENE_WAIT_S, self.refresh)
            self._scene_timer.daemon = True
            self._scene_timer.start()
        self.refresh(scene=False)

    def set_type(self, type_name: str) -> None:
        with self.lock:
            self.type_name = type_name
        self.edited()

    def load_cells(self, name: str, cells: Iterable[Cell], type_name: str | None = None) -> None:
        """Replace the design by ``cells`` named ``name`` (built of ``type_name`` metamodules
        when given, else of the type chosen now)."""
        with self.lock:
            self.editor.set_cells(cells)
            self.design_name = name
            if type_name is not None:
                self.type_name = type_name
        self.edited()

    def load_recipe(self, recipe: Recipe) -> None:
        """Replace the design by a recipe's cells and show that recipe (an uploaded file)."""
        cells = sorted({tuple(int(v) for v in c) for s in recipe.seeds for c in s.cells})
        with self.lock:
            self.editor.set_cells(cells)  # type: ignore[arg-type]
            self.design_name = str(recipe.name)
            self.type_name = str(recipe.type_name)
            outcome = RecipeOutcome(cells, self.type_name)  # type: ignore[arg-type]
            outcome.recipe = recipe
            outcome.recipe_json = recipe_to_json(recipe)
        self.show_recipe(outcome)

    def show_recipe(self, outcome: RecipeOutcome) -> None:
        """Show a recipe that did not come from the solver (an uploaded file)."""
        with self.lock:
            self.imported_recipe = True
            self.outcome = outcome
            self.outcome_revision = self.editor.revision
        self.refresh()

    def _on_recipe(self, generation: int, outcome: RecipeOutcome) -> None:
        with self.lock:
            if generation != self.worker.generation or self.imported_recipe:
                return
            self.outcome = outcome
            self.outcome_revision = self.editor.revision
        self.refresh()

    def refresh(self, scene: bool = True) -> None:
        """Tell the listeners (a scene refresh replaces the one the last edit was waiting for)."""
        with self.lock:
            if scene and self._scene_timer is not None:
                self._scene_timer.cancel()
                self._scene_timer = None
        for listener in list(self.listeners):
            listener(scene)

    def close(self) -> None:
        if self._scene_timer is not None:
            self._scene_timer.cancel()
        self.worker.stop()


def warm_up(type_name: str) -> None:
    """Build the solver's per-type tables once, so the first edit's recipe comes quickly."""
    generate_recipe([(0, 0, 0), (1, 0, 0), (2, 0, 0), (3, 0, 0)], type_name, time_limit_s=60)
