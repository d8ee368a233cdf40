"""The Files tab: download and upload shapes and recipes (uploads are validated first)."""

from __future__ import annotations

import json
from collections.abc import Callable

import viser

from studio.core import service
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
        self.up_shape = gui.add_upload_button("Upload shape", mime_type="application/json")
        self.up_recipe = gui.add_upload_button("Upload recipe", mime_type="application/json")
        self.message = gui.add_markdown("")
        self.down_shape.on_click(lambda ev: self._download_shape(ev.client))
        self.down_recipe.on_click(lambda ev: self._download_recipe(ev.client))
        self.up_shape.on_upload(lambda ev: self._on_upload(ev, self.upload_shape, "Shape"))
        self.up_recipe.on_upload(lambda ev: self._on_upload(ev, self.upload_recipe, "Recipe"))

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
