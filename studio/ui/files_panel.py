"""The Files tab: download and upload shapes and recipes (uploads are validated first)."""

from __future__ import annotations

import json
from collections.abc import Callable

import viser

from studio.core import service
from studio.core.editor import EditError
from studio.core.session import DesignSession

MAX_UPLOAD_BYTES = 2_000_000


class FilesPanel:
    """The Files tab: the session's design and recipe to and from JSON files."""

    def __init__(self, gui: viser.GuiApi, session: DesignSession) -> None:
        self.session = session
        gui.add_markdown("Shapes and recipes as JSON files (docs/formats.md).")
        self.down_shape = gui.add_button("Download shape")
        self.down_recipe = gui.add_button("Download recipe")
        self.up_shape = gui.add_upload_button("Upload shape", mime_type="application/json")
        self.up_recipe = gui.add_upload_button("Upload recipe", mime_type="application/json")
        self.message = gui.add_markdown("")
        self.down_shape.on_click(lambda ev: self._download_shape(ev.client))
        self.down_recipe.on_click(lambda ev: self._download_recipe(ev.client))
        self.up_shape.on_upload(lambda _: self._on_upload(self.upload_shape, self.up_shape))
        self.up_recipe.on_upload(lambda _: self._on_upload(self.upload_recipe, self.up_recipe))

    def say(self, text: str) -> None:
        self.message.content = text

    @staticmethod
    def _on_upload(load: Callable[[bytes], bool], button: viser.GuiUploadButtonHandle) -> None:
        load(button.value.content)

    def _download_shape(self, client: viser.ClientHandle | None) -> None:
        session = self.session
        with session.lock:
            name = session.design_name
            data = service.shape_to_json(name, session.editor.sorted_cells())
        if client is not None:
            client.send_file_download(f"{name}.shape.json", json.dumps(data, indent=1).encode())

    def _download_recipe(self, client: viser.ClientHandle | None) -> None:
        outcome = self.session.current_outcome()
        if outcome is None or not outcome.ok or outcome.recipe_json is None:
            self.say("No recipe to download: the design has no valid recipe yet.")
            return
        if client is not None:
            client.send_file_download(
                f"{self.session.design_name}.recipe.json",
                json.dumps(outcome.recipe_json, indent=1).encode(),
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
