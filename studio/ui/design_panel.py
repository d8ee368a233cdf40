"""The Design tab: click to add voxels, shift+click to remove, box fill, symmetry, undo."""

from __future__ import annotations

from typing import TYPE_CHECKING

from studio.core import service
from studio.core.editor import Cell, EditError, Hit, Symmetry, pick

if TYPE_CHECKING:
    from studio.ui.app import StudioUI

TOOLS = ("Voxel", "Box")
SYMMETRIES = ("Off", "Mirror x (even)", "Mirror x (odd)", "Mirror y (even)", "Mirror y (odd)")

HELP = (
    "Click a face of the floor or of a voxel to add a voxel there; **shift+click** a voxel to "
    "remove it. **Box**: click two corners to fill the box between (shift on the second click "
    "removes it)."
)


def centred(cells: list[Cell], bounds) -> list[Cell]:
    """``cells`` moved (in x and y) to the middle of the floor."""
    if not cells:
        return cells
    lo = [min(c[a] for c in cells) for a in (0, 1)]
    hi = [max(c[a] for c in cells) for a in (0, 1)]
    dx = (bounds.nx - (hi[0] - lo[0] + 1)) // 2 - lo[0]
    dy = (bounds.ny - (hi[1] - lo[1] + 1)) // 2 - lo[1]
    return [(c[0] + dx, c[1] + dy, c[2]) for c in cells]


class DesignPanel:
    def __init__(self, ui: StudioUI) -> None:
        self.ui = ui
        gui = ui.server.gui
        gui.add_markdown(HELP)
        self.tool = gui.add_dropdown("Tool", TOOLS, initial_value="Voxel")
        self.symmetry = gui.add_dropdown("Symmetry", SYMMETRIES, initial_value="Off")
        self.plane = gui.add_number(
            "Mirror plane",
            initial_value=ui.bounds.nx // 2,
            min=0,
            max=max(ui.bounds.nx, ui.bounds.ny),
            step=1,
            hint="even: plane on this grid line; odd: through this column",
        )
        with gui.add_folder("Edit"):
            row = gui.add_button_group("History", ("Undo", "Redo", "Clear"))
        templates = service.list_templates() or ["(none)"]
        self.template = gui.add_dropdown("Template", tuple(templates), initial_value=templates[0])
        self.load = gui.add_button("Load template")
        self.message = gui.add_markdown("")
        self.anchor: Cell | None = None

        self.tool.on_update(lambda _: self._set_anchor(None))
        self.symmetry.on_update(lambda _: self._apply_symmetry())
        self.plane.on_update(lambda _: self._apply_symmetry())
        row.on_click(lambda ev: self._history(ev.target.value))
        self.load.on_click(lambda _: self.load_template(self.template.value))

        ui.server.scene.on_click()(lambda ev: self.click(ev.ray_origin, ev.ray_direction, False))
        ui.server.scene.on_click(modifier="shift")(
            lambda ev: self.click(ev.ray_origin, ev.ray_direction, True)
        )

    # --- actions (also called by tests and the benchmark) --------------------------------------
    def click(self, origin, direction, remove: bool) -> Hit | None:
        ui = self.ui
        with ui.lock:
            hit = pick(origin, direction, ui.editor.cells, ui.bounds)
            if hit is None:
                return None
            try:
                if self.tool.value == "Box":
                    target = hit.cell if (remove and not hit.on_floor) else hit.adjacent
                    if self.anchor is None:
                        self._set_anchor(target)
                        self.say(f"Box from {list(target)}: click the opposite corner.")
                        return hit
                    a, self.anchor = self.anchor, None
                    ui.scene.show_anchor(None)
                    changed = ui.editor.box(a, target, remove=remove)
                elif remove:
                    if hit.on_floor:
                        return hit
                    changed = ui.editor.remove([hit.cell])
                else:
                    changed = ui.editor.add([hit.adjacent])
            except EditError as exc:
                self.say(f"Refused: {exc}")
                return hit
            self.say("")
        if changed:
            ui.edited()
        return hit

    def load_template(self, name: str) -> None:
        try:
            tname, cells = service.load_template(name)
            self.ui.load_cells(tname, centred(cells, self.ui.bounds))
        except (service.BadInput, service.Unavailable, EditError) as exc:
            self.say(f"Could not load template: {exc}")
            return
        self.say(f"Loaded template **{tname}**.")

    def _history(self, which: str) -> None:
        ui = self.ui
        with ui.lock:
            self._set_anchor(None)
            done = {"Undo": ui.editor.undo, "Redo": ui.editor.redo, "Clear": ui.editor.clear}[
                which
            ]()
        if done:
            ui.edited()

    def _apply_symmetry(self) -> None:
        value = self.symmetry.value
        if value == "Off":
            self.ui.editor.set_symmetry(None)
            return
        axis = 0 if "x" in value.split()[1] else 1
        parity = "odd" if "odd" in value else "even"
        try:
            self.ui.editor.set_symmetry(Symmetry(axis, int(self.plane.value), parity))
        except EditError as exc:
            self.say(f"Refused: {exc}")

    def _set_anchor(self, cell: Cell | None) -> None:
        self.anchor = cell
        self.ui.scene.show_anchor(cell)

    def say(self, text: str) -> None:
        self.message.content = text

    def refresh(self) -> None:
        """Nothing of this panel depends on the design itself."""
