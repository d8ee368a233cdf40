"""The Library tab: save, open, rename, delete designs; preferred floor places."""

from __future__ import annotations

import base64
import html
from typing import Literal

import viser

from planner.geometry.metamodule import TYPE_NAMES
from studio.core import service
from studio.core.editor import EditError
from studio.core.library import Design, Library, LibraryError
from studio.core.session import DesignSession
from studio.core.thumbnails import design_thumbnail_png

NONE: str = "(no designs)"
"""The one option while the library holds no design (typed str: the options are names)."""
ACTIONS = ("Open", "Rename", "Delete")
DesignAction = Literal["Open", "Rename", "Delete"]


GALLERY_MAX = 60
"""Most designs the list draws a thumbnail for (the dropdown names them all)."""


def gallery_html(designs: list[Design]) -> str:
    """The library as a list: each design's thumbnail (a PNG data URL) beside its id and name."""
    rows = []
    for d in designs[:GALLERY_MAX]:
        png = base64.b64encode(design_thumbnail_png(d.cells, d.recipe)).decode("ascii")
        kind = (d.recipe or {}).get("type")
        label = html.escape(f"{d.id}: {d.name}")
        what = html.escape(f"{len(d.cells)} cells" + (f", {kind}" if kind in TYPE_NAMES else ""))
        rows.append(
            '<li style="display:flex;align-items:center;gap:8px;margin:2px 0">'
            f'<img src="data:image/png;base64,{png}" width="48" height="48" '
            f'alt="thumbnail of {label}" data-design="{d.id}">'
            f"<span><b>{label}</b><br><small>{what}</small></span></li>"
        )
    more = len(designs) - GALLERY_MAX
    tail = f"<small>and {more} more</small>" if more > 0 else ""
    return (
        f'<ul aria-label="Saved designs" style="list-style:none;padding:0;margin:0">'
        f"{''.join(rows)}</ul>{tail}"
        if rows
        else ""
    )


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
        self.gallery = gui.add_html("")
        """Every design of the library with its thumbnail (studio.core.thumbnails)."""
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
        designs = lib.list()
        names = [f"{d.id}: {d.name}" for d in designs]
        self.gallery.content = gallery_html(designs)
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
