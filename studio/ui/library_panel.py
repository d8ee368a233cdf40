"""The Library tab: save, open, rename, delete designs; preferred floor places."""

from __future__ import annotations

from typing import Literal

import viser

from planner.geometry.metamodule import TYPE_NAMES
from studio.core import service
from studio.core.editor import EditError
from studio.core.library import Library, LibraryError
from studio.core.session import DesignSession

NONE: str = "(no designs)"
"""The one option while the library holds no design (typed str: the options are names)."""
ACTIONS = ("Open", "Rename", "Delete")
DesignAction = Literal["Open", "Rename", "Delete"]


class LibraryPanel:
    """The Library tab: the session's design saved to and opened from ``library``."""

    def __init__(self, gui: viser.GuiApi, session: DesignSession, library: Library | None) -> None:
        self.session = session
        self.library = library
        self.name = gui.add_text("Name", initial_value="my design")
        self.save = gui.add_button("Save design")
        self.pick = gui.add_dropdown("Designs", (NONE,), initial_value=NONE)
        row = gui.add_button_group("Design", ACTIONS)
        with gui.add_folder("Preferred places", expand_by_default=False):
            self.px = gui.add_number("x (cells)", initial_value=0, step=1)
            self.py = gui.add_number("y (cells)", initial_value=0, step=1)
            self.prot = gui.add_dropdown("Rotation", ("0", "90", "180", "270"), initial_value="0")
            self.add_place = gui.add_button("Add place to selected design")
        self.message = gui.add_markdown("")
        self.save.on_click(lambda _: self._on_save())
        row.on_click(lambda ev: self.act(ev.target.value))  # type: ignore[arg-type]
        self.add_place.on_click(lambda _: self.add_selected_place())
        self.reload()

    def _on_save(self) -> None:
        self.save_current(self.name.value)

    def say(self, text: str) -> None:
        self.message.content = text

    def reload(self) -> None:
        lib = self.library
        if lib is None:
            self.say("No library configured.")
            return
        names = [f"{d.id}: {d.name}" for d in lib.list()]
        options = tuple(names) or (NONE,)
        self.pick.options = options
        if self.pick.value not in options:
            self.pick.value = options[0]

    def _selected_id(self) -> int | None:
        v = self.pick.value
        return None if v == NONE else int(v.split(":", 1)[0])

    def save_current(self, name: str) -> bool:
        """Save the design (and its recipe, when current) as ``name``; False when refused."""
        session, lib = self.session, self.library
        if lib is None:
            return False
        with session.lock:
            cells = [list(c) for c in session.editor.sorted_cells()]
            recipe = session.recipe_document()
            if recipe is not None and isinstance(name, str) and name.strip():
                recipe["name"] = name.strip()
        try:
            old = lib.find(name) if isinstance(name, str) else None
            d = lib.save(
                name,
                cells,
                recipe=recipe,
                gaits=old.gaits if old else None,
                places=old.places if old else None,
                overwrite=True,
            )
        except LibraryError as exc:
            self.say(f"**Refused:** {exc}")
            return False
        with session.lock:
            session.design_name = d.name
        self.reload()
        self.pick.value = f"{d.id}: {d.name}"
        self.say(f"Saved **{d.name}** ({len(cells)} cells{', with recipe' if recipe else ''}).")
        return True

    def act(self, which: DesignAction) -> None:
        """What the Design buttons do to the selected design: Open, Rename or Delete it."""
        lib = self.library
        design_id = self._selected_id()
        if lib is None or design_id is None:
            self.say("Select a design first.")
            return
        try:
            if which == "Open":
                d = lib.get(design_id)
                # the type its recipe was solved for: the design opens as it was saved
                kind = (d.recipe or {}).get("type")
                self.session.load_cells(
                    d.name,
                    [tuple(c) for c in d.cells],  # type: ignore[misc]
                    kind if kind in TYPE_NAMES else None,
                )
                self.name.value = d.name
                self.say(f"Opened **{d.name}**; places: {d.places or 'none'}.")
            elif which == "Rename":
                d = lib.rename(design_id, self.name.value)
                self.reload()
                self.pick.value = f"{d.id}: {d.name}"
                self.say(f"Renamed to **{d.name}**.")
            elif which == "Delete":
                lib.delete(design_id)
                self.reload()
                self.say("Deleted.")
        except (LibraryError, EditError, service.BadInput) as exc:
            self.say(f"**Refused:** {exc}")

    def add_selected_place(self) -> None:
        """Add the place of the x, y and rotation fields to the selected design."""
        lib = self.library
        design_id = self._selected_id()
        if lib is None or design_id is None:
            self.say("Select a design first.")
            return
        place = {"x": int(self.px.value), "y": int(self.py.value), "rot_deg": int(self.prot.value)}
        try:
            d = lib.get(design_id)
            d = lib.update(design_id, places=[*d.places, place])
        except LibraryError as exc:
            self.say(f"**Refused:** {exc}")
            return
        self.say(f"**{d.name}** places: {d.places}")
