"""The Recipe tab: type selector, the live recipe summary, seed list and problems in words; and
the status line above the tabs (the design's size and its recipe summary)."""

from __future__ import annotations

import viser

from planner.geometry.metamodule import TYPE_NAMES
from studio.core.editor import counted
from studio.core.session import DesignSession

PROBLEM_TITLES = {
    "count": "Cell count",
    "floating": "Floating cells",
    "type": "Type cannot build it",
    "timeout": "Solver timed out",
    "invalid": "Invalid design",
    "unavailable": "Recipe solver unavailable",
    "internal": "Solver failure",
}


def recipe_summary(session: DesignSession) -> str:
    """The text of the recipe box (a pure function of the session's state, used by tests too)."""
    with session.lock:
        outcome = session.current_outcome()
        count = session.editor.count
        type_name = session.type_name
        imported = session.imported_recipe
    if count == 0:
        return "Add cells or load a template to get a recipe."
    if outcome is None:
        return f"Solving the {type_name} recipe for {count} cells ..."
    if outcome.ok:
        seeds = outcome.recipe.seeds
        shapes: dict[str, int] = {}
        for s in seeds:
            shapes[str(s.shape)] = shapes.get(str(s.shape), 0) + 1
        mix = ", ".join(f"{n} {k}" for k, n in sorted(shapes.items()))
        src = "from file" if imported else f"solved in {outcome.wall_s:.2f} s"
        what = counted(len(seeds), f"{outcome.type_name} metamodule")
        return f"**Recipe: {what}** ({mix}), {src}."
    err = outcome.error or {}
    title = PROBLEM_TITLES.get(err.get("code", ""), "Problem")
    text = f"**{title}:** {err.get('message', '')}"
    if err.get("cells"):
        text += f"\n\n{len(err['cells'])} cell(s) highlighted in red."
    if err.get("other_types"):
        text += f"\n\nTypes that can build it: {', '.join(err['other_types'])}."
    return text


def seed_table(session: DesignSession) -> str:
    """The recipe's seeds as a markdown table (empty without a current recipe)."""
    outcome = session.current_outcome()
    if outcome is None or not outcome.ok:
        return ""
    rows = ["| # | shape | foot cell | head cell |", "|---|---|---|---|"]
    for s in outcome.recipe.seeds:
        cells = [[int(v) for v in c] for c in s.cells]
        rows.append(f"| {int(s.order) + 1} | {s.shape} | {cells[0]} | {cells[-1]} |")
    return "\n".join(rows)


def status_text(session: DesignSession) -> str:
    """The status line: the design's size, then its recipe summary."""
    with session.lock:
        return f"**{session.editor.summary()}**\n\n{recipe_summary(session)}"


class StatusLine:
    """The line above the tabs; ``refresh`` is a session listener."""

    def __init__(self, gui: viser.GuiApi, session: DesignSession) -> None:
        self.session = session
        self.markdown = gui.add_markdown("**0 cells**")

    @property
    def content(self) -> str:
        return self.markdown.content

    def refresh(self, scene: bool = True) -> None:
        with self.session.lock:
            self.markdown.content = status_text(self.session)


class RecipePanel:
    """The Recipe tab; ``refresh`` is a session listener."""

    def __init__(self, gui: viser.GuiApi, session: DesignSession) -> None:
        self.session = session
        self.type = gui.add_dropdown("Metamodule type", TYPE_NAMES, initial_value=session.type_name)
        self.summary = gui.add_markdown("")
        self.seeds = gui.add_markdown("")
        self.type.on_update(lambda _: session.set_type(self.type.value))

    def refresh(self, scene: bool = True) -> None:
        session = self.session
        with session.lock:
            self.summary.content = recipe_summary(session)
            self.seeds.content = seed_table(session)
            if self.type.value != session.type_name:
                self.type.value = session.type_name
