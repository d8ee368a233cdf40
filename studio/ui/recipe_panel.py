"""The Recipe tab: type selector, the live recipe summary, seed list and problems in words."""

from __future__ import annotations

from typing import TYPE_CHECKING

from planner.geometry.metamodule import TYPE_NAMES

if TYPE_CHECKING:
    from studio.ui.app import StudioUI

PROBLEM_TITLES = {
    "count": "Cell count",
    "floating": "Floating cells",
    "type": "Type cannot build it",
    "timeout": "Solver timed out",
    "invalid": "Invalid design",
    "unavailable": "Recipe solver unavailable",
    "internal": "Solver failure",
}


def recipe_summary(ui: StudioUI) -> str:
    """The text of the recipe box (a pure function of the UI state, used by tests too)."""
    with ui.lock:
        outcome = ui.outcome if ui.recipe_is_current() else None
        count = ui.editor.count
        type_name = ui.type_name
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
        src = "from file" if ui.imported_recipe else f"solved in {outcome.wall_s:.2f} s"
        return f"**Recipe: {len(seeds)} {outcome.type_name} metamodules** ({mix}), {src}."
    err = outcome.error or {}
    title = PROBLEM_TITLES.get(err.get("code", ""), "Problem")
    text = f"**{title}:** {err.get('message', '')}"
    if err.get("cells"):
        text += f"\n\n{len(err['cells'])} cell(s) highlighted in red."
    if err.get("other_types"):
        text += f"\n\nTypes that can build it: {', '.join(err['other_types'])}."
    return text


def seed_table(ui: StudioUI) -> str:
    with ui.lock:
        outcome = ui.outcome if ui.recipe_is_current() else None
    if outcome is None or not outcome.ok:
        return ""
    rows = ["| # | shape | foot cell | head cell |", "|---|---|---|---|"]
    for s in outcome.recipe.seeds:
        cells = [[int(v) for v in c] for c in s.cells]
        rows.append(f"| {int(s.order) + 1} | {s.shape} | {cells[0]} | {cells[-1]} |")
    return "\n".join(rows)


class RecipePanel:
    def __init__(self, ui: StudioUI) -> None:
        self.ui = ui
        gui = ui.server.gui
        self.type = gui.add_dropdown("Metamodule type", TYPE_NAMES, initial_value=ui.type_name)
        self.summary = gui.add_markdown("")
        self.seeds = gui.add_markdown("")
        self.type.on_update(lambda _: ui.set_type(self.type.value))

    def refresh(self) -> None:
        self.summary.content = recipe_summary(self.ui)
        self.seeds.content = seed_table(self.ui)
        if self.type.value != self.ui.type_name:
            self.type.value = self.ui.type_name
