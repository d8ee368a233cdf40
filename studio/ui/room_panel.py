"""The Room tab: a room of furniture laid out by clicking, saved in the library, built by the
metamodules from its storage area, and changed piece by piece (reshaped into another design,
moved elsewhere) while the others stay.

The room is a room document (planner.io.room_format's JSON) held here; every edit makes a new
document (studio.core.room_layout) that is checked (studio.core.rooms.parse_room) before it
replaces the old one, so a refused edit shows the planner's RoomError, its cells in red, and
changes nothing. The Design tab's design is only read (as the "current design" source).
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Collection
from typing import Any, Literal

import numpy as np
import viser

from studio.core import room_jobs, rooms, service
from studio.core import room_layout as layout
from studio.core.jobs import JobManager
from studio.core.library import Library, LibraryError
from studio.core.session import DesignSession
from studio.ui.room_build import RoomBuild
from studio.ui.room_geometry import floor_cell, ray_hits
from studio.ui.room_view import GatedScene, RoomPicture, RoomView

HELP = (
    "**Place**: click the floor to put the chosen design there (its corner at the cell). "
    "**Select**: click a piece. **Move**: click where the selected piece goes. The design is "
    "not edited while the room shows (**Close** goes back to it)."
)
VIEWS = ("3D", "From above", "Close")
ViewAction = Literal["3D", "From above", "Close"]
CLICKS = ("Place", "Select", "Move")
PIECE_ACTIONS = ("Rotate 90°", "Delete")
PieceAction = Literal["Rotate 90°", "Delete"]
NO_PIECE: str = "(no piece)"
"""The Piece list's first option: none selected (typed str: the options are names)."""
NONE: str = "(none)"
EXAMPLE = "example: "


def _on_click(button: viser.GuiButtonHandle, action: Callable[[], object]) -> None:
    """Run ``action`` on every click of ``button`` (its answer, for tests, is dropped)."""

    def clicked(_: object) -> None:
        action()

    button.on_click(clicked)


def _refill(dropdown: viser.GuiDropdownHandle, options: tuple[str, ...], preferred: str) -> None:
    """New ``options``, keeping the choice when it is still there, else ``preferred`` (when
    listed) or the first."""
    keep = dropdown.value
    if keep not in options:
        keep = preferred if preferred in options else options[0]
    dropdown.options = options
    dropdown.value = keep


def _initial_room() -> dict[str, Any]:
    names = rooms.example_rooms()
    return rooms.load_example(names[0]) if names else dict(layout.DEFAULT_ROOM)


class RoomPanel:
    """The Room tab over ``session`` (read only), ``library`` (rooms and designs) and ``jobs``."""

    def __init__(
        self,
        server: viser.ViserServer,
        session: DesignSession,
        scene: GatedScene,
        jobs: JobManager | None,
        library: Library | None,
    ) -> None:
        gui = server.gui
        self.session = session
        self.library = library
        self.store = rooms.RoomStore(library) if library is not None else None
        self.view = RoomView(server, scene)
        self.lock = threading.RLock()
        self.doc: dict[str, Any] = _initial_room()
        self.room: Any = None
        """The planner Room of ``doc`` (None until it was checked)."""
        self.selected: str | None = None
        self.hidden: frozenset[str] = frozenset()
        """The pieces whose voxels are left out: the latest run's metamodules show them."""
        self._syncing = False
        self.armed_move = False
        """The next click on the floor says where "Move piece here" moves the piece."""
        gui.add_markdown(HELP)
        self.views = gui.add_button_group("View", VIEWS)
        with gui.add_folder("Layout"):
            self.design = gui.add_dropdown("Design", (NONE,))
            self.click_mode = gui.add_dropdown("Click", CLICKS, initial_value="Place")
            self.piece = gui.add_dropdown("Piece", (NO_PIECE,), initial_value=NO_PIECE)
            self.piece_row = gui.add_button_group("Selected piece", PIECE_ACTIONS)
        with gui.add_folder("Room file", expand_by_default=False):
            self.name = gui.add_text("Room name", initial_value=str(self.doc.get("name", "room")))
            self.save = gui.add_button("Save room")
            self.rooms = gui.add_dropdown("Rooms", (NONE,))
            self.load = gui.add_button("Load room")
        self.message = gui.add_markdown("")
        with gui.add_folder("Build"):
            self.build = RoomBuild(server, scene, jobs)
        self.views.on_click(lambda ev: self.look(ev.target.value))  # type: ignore[arg-type]
        self.piece.on_update(lambda _: self._on_piece_pick())
        self.piece_row.on_click(lambda ev: self.act(ev.target.value))  # type: ignore[arg-type]
        _on_click(self.save, lambda: self.save_room(self.name.value))
        _on_click(self.load, lambda: self.load_room(self.rooms.value))
        _on_click(self.build.assemble, self.assemble)
        _on_click(self.build.reshape, lambda: self.reshape(self.build.into.value))
        _on_click(self.build.move, self.arm_move)
        server.scene.on_click()(lambda ev: self.click(ev.ray_origin, ev.ray_direction))
        self.reload()

    def say(self, text: str) -> None:
        self.message.content = text

    # --- the lists --------------------------------------------------------------------------------
    def reload(self) -> None:
        """Refill the design and room dropdowns from the templates and the library."""
        designs = [d.name for d in self.library.list()] if self.library is not None else []
        choices = tuple(layout.design_choices(service.list_templates(), designs))
        into = tuple(c for c in choices if c != layout.CURRENT) or (NONE,)
        saved = [f"{r.id}: {r.name}" for r in self.store.list()] if self.store else []
        listed = tuple([EXAMPLE + n for n in rooms.example_rooms()] + saved) or (NONE,)
        _refill(self.design, choices, "template: stool")
        _refill(self.build.into, into, "template: table")
        _refill(self.rooms, listed, "")

    def _pieces_changed(self) -> None:
        names = (NO_PIECE, *layout.piece_names(self.doc))
        if self.selected not in names:
            self.selected = None
        self._syncing = True  # the list follows the room: that is not the user picking a piece
        try:
            self.piece.options = names
            self.piece.value = self.selected or NO_PIECE
        finally:
            self._syncing = False

    def _on_piece_pick(self) -> None:
        value = self.piece.value
        with self.lock:
            if self._syncing:
                return
            chosen = None if value == NO_PIECE else value
            if chosen != self.selected:
                self.selected = chosen
                self.view.mark(chosen)

    # --- the view ---------------------------------------------------------------------------------
    def show(self) -> bool:
        """The room in the scene (checked first); False with the reason when it is refused."""
        with self.lock:
            if self.room is None and not self.apply(self.doc):
                return False
            if not self.view.is_open:
                self.view.draw(RoomPicture.of_room(self.room), self.selected)
                self.view.look(from_above=False)
            return True

    def look(self, which: ViewAction) -> None:
        """What the View buttons do: the room in 3D, from above, or Close (back to the design)."""
        self.reload()
        if which == "Close":
            self.build.run.close()
            self.view.close()
            self.armed_move = False
            return
        if self.show():
            self.view.look(from_above=which == "From above")

    def _redraw(self, problems: list[list[int]] | None = None, keep_run: bool = False) -> None:
        """The room again; an edit after a run (not ``keep_run``) takes the run out of the scene
        and shows every piece."""
        if self.build.run.showing and not self.build.busy and not keep_run:
            self.build.run.close()
            self.hidden = frozenset()
        if self.room is not None:
            self.view.draw(
                RoomPicture.of_room(self.room), self.selected, problems or (), self.hidden
            )

    def _hide(self, names: Collection[str]) -> None:
        """The pieces a run rebuilds: their voxels give way to its metamodules."""
        self.hidden = frozenset(names)
        self.view.show_pieces(self.hidden)

    # --- edits ------------------------------------------------------------------------------------
    def apply(self, doc: dict[str, Any], what: str = "") -> bool:
        """Make ``doc`` the room when it is valid; otherwise say why, mark its cells and keep
        the room as it was."""
        with self.lock:
            try:
                room = rooms.parse_room(doc, self.library)
            except rooms.RoomRefused as exc:
                self.say(f"**Refused:** {exc}")
                if self.room is not None:
                    self._redraw(exc.cells)
                return False
            except (service.BadInput, service.Unavailable) as exc:
                self.say(f"**Refused:** {exc}")
                return False
            self.doc, self.room = doc, room
            self._pieces_changed()
            self._redraw()
            self.say(what)
            return True

    def click(self, origin: Any, direction: Any) -> None:
        """A click on the scene while the room shows: place, select, move, or the target of
        "Move piece here"."""
        if not self.view.is_open or self.room is None:
            return
        with self.lock:
            if self.armed_move:
                cell = floor_cell(origin, direction)
                if cell is not None:
                    self.armed_move = False
                    self.move_here(cell)
                return
            mode = self.click_mode.value
            if mode == "Select":
                self.select_at(origin, direction)
                return
            cell = floor_cell(origin, direction)
            if cell is None or self.build.busy:
                return
            if mode == "Place":
                self.place(self.design.value, cell)
            elif mode == "Move" and self.selected is not None:
                self.apply(
                    layout.move_piece(self.doc, self.selected, cell), f"Moved to {list(cell)}."
                )

    def place(self, label: str, cell: tuple[int, int], yaw: int = 0) -> bool:
        """Put a piece of design ``label`` (a Design dropdown entry) with its corner at ``cell``."""
        with self.lock:
            try:
                design = layout.chosen_design(label, self._current_form())
            except service.BadInput as exc:
                self.say(f"**Refused:** {exc}")
                return False
            doc = layout.add_piece(self.doc, design, cell, yaw)
            name = layout.piece_names(doc)[-1]
            if not self.apply(doc, f"Placed **{name}** at {list(cell)}."):
                return False
            self.selected = name
            self._pieces_changed()
            self.view.mark(name)
            return True

    def select_at(self, origin: Any, direction: Any) -> str | None:
        picture = RoomPicture.of_room(self.room)
        owners = [name for name, cells in picture.pieces for _ in cells]
        cells = np.array([c for _, cells in picture.pieces for c in cells]).reshape(-1, 3)
        hit = ray_hits(origin, direction, cells)
        if hit is None:
            return None
        self.selected = owners[hit[0]]
        self._pieces_changed()
        self.view.mark(self.selected)
        self.say(f"Selected **{self.selected}**.")
        return self.selected

    def act(self, which: PieceAction) -> None:
        """What the Selected piece buttons do: rotate it a quarter turn, or delete it."""
        with self.lock:
            if self.selected is None or self.build.busy:
                self.say("Select a piece first (the Piece list or a click in Select mode).")
                return
            if which == "Delete":
                name = self.selected
                self.selected = None
                self.apply(layout.remove_piece(self.doc, name), f"Deleted **{name}**.")
            else:
                self.apply(layout.rotate_piece(self.doc, self.selected), "Turned 90°.")

    def _current_form(self) -> dict[str, Any] | None:
        """The Design tab's design as a piece design: its recipe when current and of the
        room's type, else its cells; None when it is empty."""
        session = self.session
        with session.lock:
            cells = session.editor.sorted_cells()
            outcome = session.current_outcome()
            name = session.design_name
        if not cells:
            return None
        room_type = self.doc.get("type")
        recipe = outcome.recipe_json if outcome is not None and outcome.ok else None
        if recipe is not None and outcome is not None and outcome.type_name == room_type:
            return {"recipe": {**recipe, "name": name}}
        return {"shape": service.shape_to_json(name, cells)}

    # --- files ------------------------------------------------------------------------------------
    def save_room(self, name: str) -> bool:
        if self.store is None:
            self.say("No library configured.")
            return False
        with self.lock:
            try:
                saved = self.store.save(self.doc, name=name, overwrite=True)
            except LibraryError as exc:
                self.say(f"**Refused:** {exc}")
                return False
            self.doc = saved.room
        self.reload()
        self.rooms.value = f"{saved.id}: {saved.name}"
        self.say(f"Saved room **{saved.name}** ({len(layout.pieces(saved.room))} pieces).")
        return True

    def load_room(self, label: str) -> bool:
        """Load an example room or one of the library (a Rooms dropdown entry)."""
        try:
            if label.startswith(EXAMPLE):
                doc = rooms.load_example(label[len(EXAMPLE) :])
            elif self.store is not None and ":" in label:
                doc = self.store.get(int(label.split(":", 1)[0])).room
            else:
                self.say("Choose a room first.")
                return False
        except (service.BadInput, LibraryError) as exc:
            self.say(f"**Refused:** {exc}")
            return False
        with self.lock:
            self.selected = None
            if not self.apply(doc, f"Loaded room **{doc.get('name')}**."):
                return False
            self.name.value = str(doc.get("name", "room"))
            if not self.view.is_open:
                self.show()
            else:
                self.view.look(from_above=False)
            return True

    # --- jobs -------------------------------------------------------------------------------------
    def _goal(self) -> np.ndarray:
        cells = [c for p in (self.room.pieces if self.room else ()) for c in p.cells]
        return np.asarray(cells, dtype=float).reshape(-1, 3)

    def _job_room(self) -> dict[str, Any] | None:
        try:
            return rooms.inline_designs(self.doc, self.library)
        except rooms.RoomRefused as exc:
            self.say(f"**Refused:** {exc}")
            return None

    def assemble(self) -> bool:
        """Build every piece from the storage area (a room job)."""
        if not self.show():
            return False
        if not layout.pieces(self.doc):
            self.say("Place some furniture first.")
            return False
        options, doc = self.build.options(), self._job_room()
        if options is None or doc is None:
            return False
        self._hide(layout.piece_names(self.doc))
        return self.build.start("room", {"room": doc, **options}, self._goal(), self._after(None))

    def reshape(self, label: str) -> bool:
        """Rebuild the selected piece as design ``label`` where it stands (a reshape job)."""
        if self.selected is None:
            self.say("Select the piece to reshape first.")
            return False
        try:
            to = layout.chosen_design(label)
        except service.BadInput as exc:
            self.say(f"**Refused:** {exc}")
            return False
        return self._reshape_job(self.selected, to, None)

    def arm_move(self) -> None:
        if self.selected is None:
            self.say("Select the piece to move first.")
            return
        if self.show():
            self.armed_move = True
            self.say(f"Click the floor where **{self.selected}** goes.")

    def move_here(self, cell: tuple[int, int]) -> bool:
        """Move the built selected piece's corner to ``cell``, its yaw kept (a reshape job into
        itself)."""
        name = self.selected
        if name is None:
            return False
        yaw = int(layout.pieces(self.doc)[layout.find_piece(self.doc, name)].get("yaw", 0))
        return self._reshape_job(name, None, [cell[0], cell[1], yaw])

    def _reshape_job(self, name: str, to: dict[str, Any] | None, at: list[int] | None) -> bool:
        """A reshape job of piece ``name`` into ``to`` at ``at``, refused before it starts (its
        message, the cells in red) when the piece would not fit there."""
        options, doc = self.build.options(), self._job_room()
        if options is None or doc is None:
            return False
        try:
            inline = None if to is None else rooms.inline_design(to, self.library, "to", name)
            room_jobs.reshaped_room(doc, name, inline, at)
        except service.BadInput as exc:
            self.say(f"**Refused:** {exc}")
            self._redraw(getattr(exc, "cells", None))
            return False
        params = {"room": doc, "piece": name, "to": inline, "at": at, **options}
        self._hide([name])  # the others stand as they are (obstacles to the run)
        return self.build.start("reshape", params, self._goal(), self._after((name, to, at)))

    def _after(self, change: tuple | None):
        """What a finished job leaves in the room: a reshape's new design or place (the
        library references of the room kept)."""

        def done(result: dict[str, Any] | None) -> None:
            if not self.build.run.showing:  # it ended before its run showed: the pieces again
                self._hide(())
            if result is None or not result.get("success") or change is None:
                return
            name, design, at = change
            with self.lock:
                doc = layout.reshaped(self.doc, name, design, at)
                try:
                    self.room = rooms.parse_room(doc, self.library)
                except service.BadInput:
                    return
                self.doc = doc
                self._pieces_changed()
                self._redraw(keep_run=True)  # the piece's new place, its metamodules showing
                what = f"at {at[:2]}" if design is None else f"a {layout.design_label(design)}"
                self.say(f"**{name}** is now {what}.")

        return done
