"""Fix suggestions in the Recipe tab: for a design no type builds, the fewest cells to add or
remove after which one does (planner.recipes.suggest), shown in the scene as green ghost cells
to add and red cells to remove, applied with one click as one undo step.

The search runs in a thread of its own (a few seconds of CP-SAT), so the panel stays live; a
suggestion belongs to the design revision it was found for, and any edit clears it."""

from __future__ import annotations

import threading

import viser

from studio.core.editor import Cell, EditError, counted
from studio.core.session import DesignSession
from studio.ui.scene import DesignScene

SUGGEST_TIME_S = 10.0
"""How long the search may take from the button (the command line's default too)."""


def _warm_placements() -> None:
    from planner.geometry.metamodule import TYPE_NAMES
    from planner.recipes.placements import placement_catalogue

    for t in TYPE_NAMES:
        placement_catalogue(t)


class FixPanel:
    """The "Suggest a fix" and "Apply fix" buttons and the line between them; ``refresh`` is a
    session listener."""

    def __init__(self, gui: viser.GuiApi, session: DesignSession, scene: DesignScene) -> None:
        self.session, self.scene = session, scene
        self.suggest_button = gui.add_button("Suggest a fix", disabled=True)
        self.text = gui.add_markdown("")
        self.apply_button = gui.add_button("Apply fix", disabled=True, color="green")
        self._lock = threading.Lock()
        self._found: tuple[int, str, tuple[Cell, ...], tuple[Cell, ...]] | None = None
        """(editor revision, type, cells to add, cells to remove) of the suggestion shown."""
        self._searching: int | None = None
        """The revision a search is running for."""
        self._warmed = False
        self.suggest_button.on_click(lambda _: self._clicked(self.suggest))
        self.apply_button.on_click(lambda _: self._clicked(self.apply))

    @staticmethod
    def _clicked(action) -> None:  # noqa: ANN001 - a method of this panel
        action()

    def _unbuildable(self) -> bool:
        outcome = self.session.current_outcome()
        return outcome is not None and not outcome.ok and self.session.editor.count > 0

    def refresh(self, scene: bool = True) -> None:
        with self.session.lock:
            revision = self.session.editor.revision
            unbuildable = self._unbuildable()
        if unbuildable and not self._warmed:
            # every type's placements, which the search needs, built while the user reads the
            # problem (not at start: they would slow the first recipe down)
            self._warmed = True
            threading.Thread(target=_warm_placements, name="fix-warm-up", daemon=True).start()
        with self._lock:
            if self._found is not None and self._found[0] != revision:
                self._found = None
                self.scene.show_fix((), ())
                self.text.content = ""
            searching = self._searching == revision
            self.suggest_button.disabled = not unbuildable or searching or self._found is not None
            self.apply_button.disabled = self._found is None

    def suggest(self) -> threading.Thread | None:
        """Start the search for the design as it is now (the thread, or None: nothing to fix)."""
        with self.session.lock:
            if not self._unbuildable():
                return None
            revision = self.session.editor.revision
            cells = self.session.editor.sorted_cells()
            name = self.session.design_name
        with self._lock:
            if self._searching == revision:
                return None
            self._searching = revision
        self.suggest_button.disabled = True
        self.text.content = f"Looking for a fix (up to {SUGGEST_TIME_S:.0f} s) ..."
        thread = threading.Thread(
            target=self._search, args=(revision, cells, name), name="fix-suggestion", daemon=True
        )
        thread.start()
        return thread

    def _search(self, revision: int, cells: list[Cell], name: str) -> None:
        from planner.recipes.errors import RecipeError
        from planner.recipes.suggest import suggest_fix

        try:
            found = suggest_fix(cells, SUGGEST_TIME_S, name=name)
            problem = None
        except (RecipeError, ValueError) as exc:
            found, problem = None, str(exc)
        with self.session.lock:
            current = self.session.editor.revision == revision
        with self._lock:
            self._searching = None
            if not current:
                return  # edited meanwhile: the answer is of a design that is gone
            if found is None:
                self.text.content = problem or (
                    f"No fix of a few cells found in {SUGGEST_TIME_S:.0f} s."
                )
            elif found.size == 0:  # another type builds it as it is: Apply chooses that type
                self._found = (revision, found.type_name, (), ())
                self.text.content = (
                    f"**Fix:** choose {found.type_name}: it builds the design as it is "
                    f"({counted(len(found.recipe.seeds), 'metamodule')})."
                )
            else:
                self._found = (revision, found.type_name, found.add, found.remove)
                self.scene.show_fix(found.add, found.remove)
                parts = []
                if found.add:
                    parts.append(f"add {counted(len(found.add), 'cell')} (green)")
                if found.remove:
                    parts.append(f"remove {counted(len(found.remove), 'cell')} (red)")
                self.text.content = (
                    f"**Fix:** {' and '.join(parts)}: then {found.type_name} builds it "
                    f"({counted(len(found.recipe.seeds), 'metamodule')})."
                )
        self.refresh()

    def apply(self) -> bool:
        """The suggestion's edit, as one undo step, and its type chosen; False: none to apply."""
        with self._lock:
            found = self._found
        if found is None:
            return False
        revision, type_name, add, remove = found
        with self.session.lock:
            editor = self.session.editor
            if editor.revision != revision:
                return False
            try:
                editor.set_cells((editor.cells - set(remove)) | set(add))
            except EditError as exc:
                self.text.content = f"The fix cannot be applied here: {exc}"
                return False
            self.session.type_name = type_name
        with self._lock:
            self._found = None  # a type change alone leaves the revision as it was
        self.scene.show_fix((), ())
        self.text.content = ""
        self.session.edited()
        return True
