"""An upload's toast tells how its file was taken: a refused file's toast is red.

Viser's upload button shows a toast of its own while a file is sent and ends it with a green
"File uploaded successfully." once the bytes arrived, before the studio has read them: a broken
file got a green toast beside the panel's "Refused". The toast is the browser's, named after
the transfer ("upload-" + its uuid, viser's client/src/components/UploadButton.tsx), so the
studio notes each transfer's uuid as it starts and, when it refuses the file, hides that toast
by name and shows its own red one."""

from __future__ import annotations

import threading

import viser
from viser import _messages

REFUSED_TOAST_S = 10.0
"""How long the red toast of a refused file stays (s)."""


class UploadToasts:
    """Which transfer each client's upload button sent last, and its toast's verdict."""

    def __init__(self, server: viser.ViserServer) -> None:
        self._last: dict[tuple[int, str], str] = {}
        self._lock = threading.Lock()
        server._websock_server.register_handler(  # noqa: SLF001 - no public hook for transfers
            _messages.FileTransferStartUpload, self._started
        )

    def _started(self, client_id: int, message: _messages.FileTransferStartUpload) -> None:
        with self._lock:
            self._last[(client_id, message.source_component_uuid)] = message.transfer_uuid

    def refuse(
        self, event: viser.GuiEvent, button: viser.GuiUploadButtonHandle, title: str, body: str
    ) -> bool:
        """Replace the toast of ``button``'s last upload by ``event``'s client with a red one
        of ``title`` and ``body``; False when that upload is not known (nothing shown)."""
        client = event.client
        if client is None or event.client_id is None:
            return False
        with self._lock:
            transfer = self._last.get((event.client_id, button._impl.uuid))  # noqa: SLF001
        if transfer is None:
            return False
        # a hide of a toast the browser has not ended yet or has ended both work: the browser's
        # own update of a hidden toast does nothing
        client._websock_connection.queue_message(  # noqa: SLF001
            _messages.RemoveNotificationMessage(f"upload-{transfer}")
        )
        client.add_notification(
            title, body, with_close_button=True, auto_close_seconds=REFUSED_TOAST_S, color="red"
        )
        return True
