"""The Files tab: download and upload shapes and recipes (uploads are validated first)."""

from __future__ import annotations

import json
import threading
from collections.abc import Callable

import viser

from studio.core import exports, service
from studio.core.editor import EditError
from studio.core.session import DesignSession
from studio.ui.upload_toasts import UploadToasts

MAX_UPLOAD_BYTES = 2_000_000


class FilesPanel:
    """The Files tab: the session's design and recipe to and from JSON files."""

    def __init__(
        self, gui: viser.GuiApi, session: DesignSession, toasts: UploadToasts | None = None
    ) -> None:
        self.session = session
        self.toasts = toasts
        gui.add_markdown("Shapes and recipes as JSON files (docs/formats.md).")
        self.down_shape = gui.add_button("Download shape")
        self.down_recipe = gui.add_button("Download recipe")
        gui.add_markdown("The recipe as a watertight mesh, or its build plan (docs/studio.md).")
        self.exports = {kind: gui.add_button(label) for kind, label in exports.DOWNLOADS.items()}
        self._exporting = threading.Lock()
        self.up_shape = gui.add_upload_button("Upload shape", mime_type="application/json")
        self.up_recipe = gui.add_upload_button("Upload recipe", mime_type="application/json")
        self.message = gui.add_markdown("")
        self.down_shape.on_click(lambda ev: self._download_shape(ev.client))
        self.down_recipe.on_click(lambda ev: self._download_recipe(ev.client))
        self.up_shape.on_upload(lambda ev: self._on_upload(ev, self.upload_shape, "Shape"))
        self.up_recipe.on_upload(lambda ev: self._on_upload(ev, self.upload_recipe, "Recipe"))
        for kind, button in self.exports.items():
            button.on_click(lambda ev, kind=kind: self._start_export(kind, ev.client))

    def say(self, text: str) -> None:
        self.message.content = text

    def _on_upload(
        self,
        event: viser.GuiEvent[viser.GuiUploadButtonHandle],
        load: Callable[[bytes], bool],
        what: str,
    ) -> None:
        button = event.target
        if not load(button.value.content) and self.toasts is not None:
            reason = self.message.content.replace("**", "").split(":", 1)[-1].strip()
            self.toasts.refuse(event, button, f"{what} refused: {button.value.name}", reason)

    def _download_shape(self, client: viser.ClientHandle | None) -> None:
        session = self.session
        with session.lock:
            name = session.design_name
            data = service.shape_to_json(name, session.editor.sorted_cells())
        if client is not None:
            # saved at once: without, the browser shows a toast with a link to click again
            client.send_file_download(
                f"{name}.shape.json", json.dumps(data, indent=1).encode(), save_immediately=True
            )

    def _download_recipe(self, client: viser.ClientHandle | None) -> None:
        doc = self.session.recipe_document()
        if doc is None:
            self.say("No recipe to download: the design has no valid recipe yet.")
            return
        if client is not None:
            client.send_file_download(
                f"{doc['name']}.recipe.json",
                json.dumps(doc, indent=1).encode(),
                save_immediately=True,
            )

    def _start_export(self, kind: str, client: viser.ClientHandle | None) -> None:
        doc = self.session.recipe_document()
        if doc is None:
            self.say("No recipe to export: the design has no valid recipe yet.")
            return
        if not self._exporting.acquire(blocking=False):
            self.say("An export is being made; wait for its download.")
            return
        for button in self.exports.values():
            button.disabled = True
        self.say(f"Making {exports.DOWNLOADS[kind].removeprefix('Download ')} ...")
        threading.Thread(target=self._export, args=(kind, doc, client), daemon=True).start()

    def _export(self, kind: str, doc: dict, client: viser.ClientHandle | None) -> None:
        """Runs off the callback thread: a plan runs an assembly (seconds)."""
        try:
            name, data = exports.download(doc, kind)
        except Exception as exc:  # a recipe whose plan cannot be made: said, not raised
            self.say(f"**Export failed:** {exc}")
        else:
            self.say(f"Exported **{name}** ({len(data) // 1024 + 1} kB).")
            if client is not None:
                client.send_file_download(name, data, save_immediately=True)
        finally:
            for button in self.exports.values():
                button.disabled = False
            self._exporting.release()

    def upload_shape(self, content: bytes) -> bool:
        """Replace the design by an uploaded shape file; refuse (and change nothing) when bad."""
        if len(content) > MAX_UPLOAD_BYTES:
            self.say(f"**Refused:** the file is larger than {MAX_UPLOAD_BYTES} bytes.")
            return False
        try:
            name, cells = service.shape_from_json(content)
            self.session.load_cells(name, cells)
        except (service.BadInput, service.Unavailable, EditError) as exc:
            self.say(f"**Refused:** {exc}")
            return False
        self.say(f"Loaded shape **{name}** ({len(cells)} cells).")
        return True

    def upload_recipe(self, content: bytes) -> bool:
        """Load an uploaded recipe (its cells become the design); refuse it when invalid."""
        if len(content) > MAX_UPLOAD_BYTES:
            self.say(f"**Refused:** the file is larger than {MAX_UPLOAD_BYTES} bytes.")
            return False
        try:
            recipe = service.recipe_from_json(content)
            self.session.load_recipe(recipe)
        except (service.BadInput, service.Unavailable, EditError) as exc:
            self.say(f"**Recipe refused:** {exc}")
            return False
        self.say(f"Loaded recipe **{recipe.name}** ({len(recipe.seeds)} seeds).")
        return True
