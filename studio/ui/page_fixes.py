"""Two fixes to viser's page, run in every browser that opens the studio.

- Text boxes get their label as accessible name: viser's text input has a ``<label for=uuid>``
  beside it but no element of that id (its number inputs and dropdowns have one), so screen
  readers and ``get_by_label`` found no "Name" box in the Library tab. The label's text becomes
  the box's ``aria-label``, for every box drawn later too.
- The tab bar stays one row: seven tabs with Mantine's padding (444 px) overflow the docked
  panel's 384 px (less with its scroll bar), and "Library" wrapped to a second row; less
  padding beside each label makes them about 330 px, and the row does not wrap.

Sent once as a script message that viser replays to every client that connects later (the
message is part of its scene state, as the plotly script it was made for)."""

from __future__ import annotations

import viser
from viser import _messages

SCRIPT = """
(() => {
  const style = document.createElement("style");
  style.textContent =
    '[role="tab"] { padding-left: 0.3em !important; padding-right: 0.3em !important; }' +
    '[role="tablist"] { flex-wrap: nowrap !important; }';
  document.head.appendChild(style);
  const name = () => {
    for (const label of document.querySelectorAll("label[for]")) {
      if (document.getElementById(label.htmlFor)) continue;
      const row = label.closest("div") && label.closest("div").parentElement;
      const box = row && row.querySelector("input, textarea");
      if (box && box.getAttribute("aria-label") !== label.textContent) {
        box.setAttribute("aria-label", label.textContent);
      }
    }
  };
  new MutationObserver(name).observe(document.body, { childList: true, subtree: true });
  name();
})();
"""


def fix_page(server: viser.ViserServer) -> None:
    """Run SCRIPT in every browser of ``server``, now and when it connects later."""
    server._websock_server.queue_message(  # noqa: SLF001 - viser has no public script hook
        _messages.RunJavascriptMessage(source=SCRIPT)
    )
