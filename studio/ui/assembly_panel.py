"""The Assemble tab: strategy, world and seed, the Assemble button, progress and results."""

from __future__ import annotations

from typing import TYPE_CHECKING

from studio import service

if TYPE_CHECKING:
    from studio.ui.app import StudioUI

STRATEGIES = ("greedy", "slope", "step")
WORLDS = ("lattice", "mujoco")


class AssemblyPanel:
    def __init__(self, ui: StudioUI) -> None:
        self.ui = ui
        gui = ui.server.gui
        self.strategy = gui.add_dropdown("Strategy", STRATEGIES, initial_value="greedy")
        self.world = gui.add_dropdown("World", WORLDS, initial_value="lattice")
        self.seed = gui.add_number("Random seed", initial_value=0, step=1, min=0)
        self.button = gui.add_button("Assemble")
        self.progress = gui.add_progress_bar(0.0, visible=False)
        self.message = gui.add_markdown("")
        self.button.on_click(lambda _: self.start())

    def start(self) -> None:
        if not service.feature_status()["assembly"]:
            self.message.content = (
                "Assembly is not available in this build yet (planner.assembly is missing)."
            )
            return
        self.message.content = "Assembly starting ..."
