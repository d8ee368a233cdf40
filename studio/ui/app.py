"""The studio's viser UI: one shared design session, its scene, and the panels around it.

All connected browsers see and edit the same design (a studio is a single workspace). Panel
callbacks run in viser's thread pool; ``StudioUI.lock`` serialises edits, and recipe solving runs
in a ``RecipeWorker`` thread so a click never waits for the solver.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from pathlib import Path

import viser

from studio.core.editor import Bounds, Cell, VoxelEditor
from studio.core.library import Library
from studio.core.recipe_worker import RecipeWorker
from studio.core.service import RecipeOutcome, generate_recipe, seed_view
from studio.ui.scene import DesignScene

SCENE_WAIT_S = 0.25
"""How long the scene waits after an edit for its recipe before drawing the edit alone (s): a
chair's solve takes 0.06-0.16 s on the shared machine (0.28 s at worst), and drawing the edit
first costs a software-rendered browser one more frame before the recipe's."""


class StudioUI:
    """The viser server with the design editor, live recipe, files and library panels."""

    def __init__(
        self,
        host: str = "127.0.0.1",
        port: int = 8080,
        library: Library | None = None,
        jobs: object | None = None,
        bounds: Bounds | None = None,
        environment: bool = True,
        recipe_time_limit_s: float = 5.0,
        verbose: bool = False,
    ) -> None:
        self.server = viser.ViserServer(host=host, port=port, verbose=verbose)
        self.server.gui.configure_theme(control_width="large", dark_mode=False)
        # the panel docked to the right edge instead of floating over the scene: the canvas is
        # the area beside it, so no pixel is drawn under the panel (a software renderer pays
        # per pixel; bench/bench_studio.py)
        self.server.gui.main_panel.dock_right()
        if not environment:
            # the default HDRI stalls software-rendered (headless) browsers for seconds, and the
            # default light's 3 cascaded shadow maps cost more than the rest of a frame
            self.server.scene.configure_environment_map(None)
            self.server.scene.configure_default_lights(enabled=True, cast_shadow=False)
            self.server.scene.add_light_ambient("/lights/ambient", intensity=0.4)
            self.server.scene.add_light_directional(
                "/lights/sun", intensity=1.2, position=(-6.0, -10.0, 14.0)
            )
        self.bounds = bounds or Bounds()
        self.editor = VoxelEditor(bounds=self.bounds)
        self.library = library
        self.jobs = jobs
        self.lock = threading.RLock()
        self.type_name = "SRZ"
        self.design_name = "design"
        self.outcome: RecipeOutcome | None = None
        self.outcome_revision = -1
        self.imported_recipe = False
        """True while the shown recipe came from a file rather than from the solver."""
        self.listeners: list[Callable[[], None]] = []
        """Called (outside the lock) after the design or its recipe changed."""
        self.last_result_at = 0.0
        self._scene_timer: threading.Timer | None = None
        self.scene = DesignScene(self.server, self.bounds, shadows=environment)
        self.worker = RecipeWorker(self._on_recipe, time_limit_s=recipe_time_limit_s)
        cx, cy = self.bounds.nx / 2, self.bounds.ny / 2
        self.server.initial_camera.position = (cx + 5.0, cy - 9.0, 7.5)
        self.server.initial_camera.look_at = (cx, cy, 1.0)
        self.design_camera = ((cx + 5.0, cy - 9.0, 7.5), (cx, cy, 1.0))
        """(position, look_at) of the design view, restored when the assembly view closes."""
        _preload()
        self._build_panels()
        self.refresh()
        threading.Thread(target=warm_up, args=(self.type_name,), daemon=True).start()

    def _build_panels(self) -> None:
        from studio.ui import (
            assembly_panel,
            design_panel,
            files_panel,
            gait_panel,
            library_panel,
            recipe_panel,
        )

        gui = self.server.gui
        self.status = gui.add_markdown("**0 cells**")
        tabs = gui.add_tab_group()
        with tabs.add_tab("Design"):
            self.design_panel = design_panel.DesignPanel(self)
        with tabs.add_tab("Recipe"):
            self.recipe_panel = recipe_panel.RecipePanel(self)
        with tabs.add_tab("Assemble"):
            self.assembly_panel = assembly_panel.AssemblyPanel(self)
        with tabs.add_tab("Gait"):
            self.gait_panel = gait_panel.GaitPanel(self)
        with tabs.add_tab("Files"):
            self.files_panel = files_panel.FilesPanel(self)
        with tabs.add_tab("Library"):
            self.library_panel = library_panel.LibraryPanel(self)

    # --- state changes ----------------------------------------------------------------------
    @property
    def port(self) -> int:
        return self.server.get_port()

    def edited(self) -> None:
        """Call after every change of ``editor`` (with or without the lock held).

        The text shows the edit at once; the scene waits up to ``SCENE_WAIT_S`` for the new
        recipe, so that a quick solve costs a software-rendered browser one frame, not two."""
        with self.lock:
            self.imported_recipe = False
            cells = self.editor.cells
            self.worker.submit(cells, self.type_name)
            if self._scene_timer is not None:
                self._scene_timer.cancel()
            self._scene_timer = threading.Timer(SCENE_WAIT_S, self.refresh)
            self._scene_timer.daemon = True
            self._scene_timer.start()
        self.refresh(scene=False)

    def set_type(self, type_name: str) -> None:
        with self.lock:
            self.type_name = type_name
        self.edited()

    def show_recipe(self, outcome: RecipeOutcome) -> None:
        """Show a recipe that did not come from the solver (an uploaded file)."""
        with self.lock:
            self.imported_recipe = True
            self.outcome = outcome
            self.outcome_revision = self.editor.revision
        self.refresh()

    def _on_recipe(self, generation: int, outcome: RecipeOutcome) -> None:
        with self.lock:
            if generation != self.worker.generation or self.imported_recipe:
                return
            self.outcome = outcome
            self.outcome_revision = self.editor.revision
            self.last_result_at = time.perf_counter()
        self.refresh()

    def recipe_is_current(self) -> bool:
        with self.lock:
            return self.outcome is not None and self.outcome_revision == self.editor.revision

    def refresh(self, scene: bool = True) -> None:
        """Redraw the panels (and the scene) from the current state."""
        with self.lock:
            if scene and self._scene_timer is not None:
                self._scene_timer.cancel()
                self._scene_timer = None
            cells = self.editor.cells
            outcome = self.outcome if self.outcome_revision == self.editor.revision else None
            seeds = None
            problems: list[Cell] = []
            if outcome is not None and outcome.ok:
                seeds = seed_view(outcome.recipe)
            elif outcome is not None and outcome.error:
                problems = [tuple(c) for c in outcome.error.get("cells", [])]  # type: ignore[misc]
            self.status.content = self._status_text()
            if scene:
                self.scene.show_cells(cells, seeds)
                self.scene.show_problems(problems)
            self.design_panel.refresh()
            self.recipe_panel.refresh()
        for fn in list(self.listeners):
            fn()

    def _status_text(self) -> str:
        from studio.ui.recipe_panel import recipe_summary

        return f"**{self.editor.summary()}**\n\n{recipe_summary(self)}"

    # --- files -------------------------------------------------------------------------------
    def load_cells(self, name: str, cells: list[Cell]) -> None:
        with self.lock:
            self.editor.set_cells(cells)
            self.design_name = name
        self.edited()

    def point_cameras(self, position, look_at) -> None:
        """Move every connected browser's camera (and new browsers' first one) to look at
        ``look_at`` from ``position`` (cells)."""
        pos = tuple(float(v) for v in position)
        at = tuple(float(v) for v in look_at)
        self.server.initial_camera.position = pos
        self.server.initial_camera.look_at = at
        for client in list(self.server.get_clients().values()):
            with client.atomic():
                client.camera.position = pos
                client.camera.look_at = at

    def close(self) -> None:
        if self._scene_timer is not None:
            self._scene_timer.cancel()
        self.worker.stop()
        self.server.stop()


def _preload() -> None:
    """Import MuJoCo-backed modules on this (main) thread: importing them first inside a
    callback thread stalled behind the import lock while other threads were importing."""
    import contextlib
    import importlib

    for name in (
        "sim.locomotion.evaluate",
        "sim.locomotion.optimize",
        "sim.meshes",
        "sim.assembly.world",
        "planner.worlds.assemble",
    ):
        with contextlib.suppress(ImportError):
            importlib.import_module(name)
    from studio.ui.metamodules import PART_KINDS, STREAM_SEGMENTS, part_mesh

    for kind in PART_KINDS:
        part_mesh(kind)
    part_mesh("B_outer", STREAM_SEGMENTS)


def warm_up(type_name: str) -> None:
    """Build the solver's per-type tables once, so the first edit's recipe comes quickly."""
    generate_recipe([(0, 0, 0), (1, 0, 0), (2, 0, 0), (3, 0, 0)], type_name, time_limit_s=60)


def web_asset(path: str) -> Path:
    return Path(__file__).resolve().parents[2] / "web_assets" / path
