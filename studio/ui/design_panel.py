"""The Design tab: click to add voxels, shift+click to remove, box fill, symmetry, undo."""

from __future__ import annotations

from typing import Literal

import viser

from studio.core import service
from studio.core.editor import Cell, EditError, Hit, Symmetry, pick
from studio.core.session import DesignSession
from studio.ui.scene import DesignScene
from studio.ui.view_geometry import centred

TOOLS = ("Voxel", "Box")
SYMMETRIES = ("Off", "Mirror x (even)", "Mirror x (odd)", "Mirror y (even)", "Mirror y (odd)")

HELP = (
    "Click a face of the floor or of a voxel to add a voxel there; **shift+click** a voxel to "
    "remove it. **Box**: click two corners to fill the box between (shift on the second click "
    "removes it)."
)
HISTORY = ("Undo", "Redo", "Clear")
HistoryAction = Literal["Undo", "Redo", "Clear"]


class DesignPanel:
    """The Design tab; clicks on ``scene`` edit the session's design."""

    def __init__(self, gui: viser.GuiApi, session: DesignSession, scene: DesignScene) -> None:
        self.session = session
        self.scene = scene
        bounds = session.bounds
        gui.add_markdown(HELP)
        self.tool = gui.add_dropdown("Tool", TOOLS, initial_value="Voxel")
        self.symmetry = gui.add_dropdown("Symmetry", SYMMETRIES, initial_value="Off")
        self.plane = gui.add_number(
            "Mirror plane",
            initial_value=bounds.nx // 2,
            min=0,
            max=max(bounds.nx, bounds.ny),
            step=1,
            hint="even: plane on this grid line; odd: through this column",
        )
        with gui.add_folder("Edit"):
            row = gui.add_button_group("History", HISTORY)
        templates = service.list_templates() or ["(none)"]
        self.template = gui.add_dropdown("Template", tuple(templates), initial_value=templates[0])
        self.load = gui.add_button("Load template")
        self.message = gui.add_markdown("")
        self.anchor: Cell | None = None

        self.tool.on_update(lambda _: self._set_anchor(None))
        self.symmetry.on_update(lambda _: self._apply_symmetry())
        self.plane.on_update(lambda _: self._apply_symmetry())
        row.on_click(lambda ev: self.history(ev.target.value))  # type: ignore[arg-type]
        self.load.on_click(lambda _: self.load_template(self.template.value))
        scene.on_ray_click(self.click)

    # --- actions (also called by tests and the benchmark) --------------------------------------
    def click(self, origin, direction, remove: bool) -> Hit | None:
        """A click along the ray ``origin`` + s ``direction`` (cells): add (or, with
        ``remove``, remove) a voxel, or a corner of a box."""
        session = self.session
        editor = session.editor
        with session.lock:
            hit = pick(origin, direction, editor.cells, session.bounds)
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
                    self.scene.show_anchor(None)
                    changed = editor.box(a, target, remove=remove)
                elif remove:
                    if hit.on_floor:
                        return hit
                    changed = editor.remove([hit.cell])
                else:
                    changed = editor.add([hit.adjacent])
            except EditError as exc:
                self.say(f"Refused: {exc}")
                return hit
            self.say("")
        if changed:
            session.edited()
        return hit

    def load_template(self, name: str) -> None:
        try:
            tname, cells = service.load_template(name)
            self.session.load_cells(tname, centred(cells, self.session.bounds))
        except (service.BadInput, service.Unavailable, EditError) as exc:
            self.say(f"Could not load template: {exc}")
            return
        self.say(f"Loaded template **{tname}**.")

    def history(self, which: HistoryAction) -> None:
        """What the History buttons do: Undo, Redo or Clear the design."""
        session = self.session
        editor = session.editor
        with session.lock:
            self._set_anchor(None)
            done = {"Undo": editor.undo, "Redo": editor.redo, "Clear": editor.clear}[which]()
        if done:
            session.edited()

    def _apply_symmetry(self) -> None:
        value = self.symmetry.value
        if value == "Off":
            self.session.editor.set_symmetry(None)
            return
        axis = 0 if "x" in value.split()[1] else 1
        parity = "odd" if "odd" in value else "even"
        try:
            self.session.editor.set_symmetry(Symmetry(axis, int(self.plane.value), parity))
        except EditError as exc:
            self.say(f"Refused: {exc}")

    def _set_anchor(self, cell: Cell | None) -> None:
        self.anchor = cell
        self.scene.show_anchor(cell)

    def say(self, text: str) -> None:
        self.message.content = text
