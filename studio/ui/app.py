"""The studio's viser UI, composed: the server, the shared design session (studio.core.session), its
scene and the panels around it, and the listeners that redraw them when the design changes."""

from __future__ import annotations

import contextlib
import importlib
import threading
from collections.abc import Iterable

import viser

from studio.core.editor import Bounds
from studio.core.jobs import JobManager
from studio.core.library import Library
from studio.core.session import DesignSession, warm_up
from studio.playback.poses import PART_KINDS
from studio.ui.assembly_panel import AssemblyPanel
from studio.ui.design_panel import DesignPanel
from studio.ui.files_panel import FilesPanel
from studio.ui.fix_panel import FixPanel
from studio.ui.gait_panel import GaitPanel
from studio.ui.library_panel import LibraryPanel
from studio.ui.load_panel import LoadPanel
from studio.ui.metamodules import STREAM_SEGMENTS, part_mesh
from studio.ui.navigate_panel import NavigatePanel, floor_middle
from studio.ui.page_fixes import fix_page
from studio.ui.recipe_panel import RecipePanel, StatusLine
from studio.ui.room_panel import RoomPanel
from studio.ui.room_view import GatedScene
from studio.ui.upload_toasts import UploadToasts
from studio.web.guards import LOOPBACK_HOSTS
from studio.web.ui_gate import UiGate

FIRST_LOOK_HINT = (
    "*New here?* Open the **Assemble** tab and press **Assemble** to watch this design build "
    "itself; in **Design**, click a face to add a cell."
)
"""The one line above the tabs when the studio opens with a template designed."""


class StudioUI:
    """The viser server with the design editor, live recipe, assembly, room, gait, files and
    library panels around one ``DesignSession``; ``first_look``: a template designed at the start,
    with a one-line hint of what to click (None: an empty floor). Served on ``host:port``
    through studio.web.ui_gate.UiGate: only requests naming ``allowed_hosts``, from no other
    site's page, and with a ``token`` only those carrying it."""

    def __init__(
        self,
        host: str = "127.0.0.1",
        port: int = 8080,
        library: Library | None = None,
        jobs: JobManager | None = None,
        bounds: Bounds | None = None,
        environment: bool = True,
        recipe_time_limit_s: float = 5.0,
        verbose: bool = False,
        first_look: str | None = None,
        allowed_hosts: Iterable[str] = LOOPBACK_HOSTS,
        token: str | None = None,
    ) -> None:
        # viser on a loopback port of its own, the public one ours: viser has no hook into its
        # websocket's handshake (studio.web.ui_gate)
        self.server = viser.ViserServer(host="127.0.0.1", port=0, verbose=verbose)
        self.gate = UiGate(self.server.get_port(), host, port, allowed_hosts, token)
        try:
            self.gate.start()
        except BaseException:
            self.server.stop()
            raise
        _configure(self.server, environment)
        self.library = library
        self.jobs = jobs
        self.session = DesignSession(bounds, recipe_time_limit_s=recipe_time_limit_s)
        # the design scene whose clicks the Room tab turns off while the room shows
        self.scene = GatedScene(self.server, self.session.bounds, shadows=environment)
        self.scene.point_cameras(self.scene.design_view)
        _preload()
        self._build_panels(first_look is not None)
        session = self.session
        session.on_change(self.status.refresh)
        session.on_change(self._draw_design)
        session.on_change(self.recipe_panel.refresh)
        session.on_change(self.fix_panel.refresh)
        session.on_change(self.assembly_panel.on_design_change)
        session.on_change(self.load_panel.on_design_change)
        session.refresh()
        if first_look is not None:
            # a newcomer finds a piece of furniture designed and its recipe solving, not a bare floor
            self.design_panel.load_template(first_look)
        threading.Thread(target=warm_up, args=(session.type_name,), daemon=True).start()

    def _build_panels(self, hint: bool) -> None:
        server, session, scene, jobs = self.server, self.session, self.scene, self.jobs
        gui = server.gui
        toasts = UploadToasts(server)
        self.hint = gui.add_markdown(FIRST_LOOK_HINT) if hint else None
        self.status = StatusLine(gui, session)
        tabs = gui.add_tab_group()
        with tabs.add_tab("Design"):
            self.design_panel = DesignPanel(gui, session, scene)
        with tabs.add_tab("Recipe"):
            self.recipe_panel = RecipePanel(gui, session)
            self.load_panel = LoadPanel(gui, session, scene)
            self.fix_panel = FixPanel(gui, session, scene)
        with tabs.add_tab("Assemble"):
            self.assembly_panel = AssemblyPanel(server, session, scene, jobs)
        with tabs.add_tab("Room"):
            self.room_panel = RoomPanel(server, session, scene, jobs, self.library)
        with tabs.add_tab("Gait"):
            self.gait_panel = GaitPanel(server, session, scene, jobs, toasts)
            self.navigate_panel = NavigatePanel(server, scene, floor_middle(session.bounds))
        with tabs.add_tab("Files"):
            self.files_panel = FilesPanel(gui, session, toasts)
        with tabs.add_tab("Library"):
            self.library_panel = LibraryPanel(gui, session, self.library)

    def _draw_design(self, scene: bool) -> None:
        """The session listener that draws the design in the scene (once its recipe came)."""
        if scene:
            with self.session.lock:
                self.scene.show_design(self.session.editor.cells, self.session.current_outcome())

    @property
    def port(self) -> int:
        return self.gate.port

    def close(self) -> None:
        self.session.close()
        self.gate.stop()
        self.server.stop()


def _configure(server: viser.ViserServer, environment: bool) -> None:
    server.gui.configure_theme(control_width="large", dark_mode=False)
    fix_page(server)
    # the panel docked to the right edge instead of floating over the scene: the canvas is
    # the area beside it, so no pixel is drawn under the panel (a software renderer pays
    # per pixel; bench/bench_studio.py)
    server.gui.main_panel.dock_right()
    if not environment:
        # the default HDRI stalls software-rendered (headless) browsers for seconds, and the
        # default light's 3 cascaded shadow maps cost more than the rest of a frame
        server.scene.configure_environment_map(None)
        server.scene.configure_default_lights(enabled=True, cast_shadow=False)
        server.scene.add_light_ambient("/lights/ambient", intensity=0.4)
        server.scene.add_light_directional(
            "/lights/sun", intensity=1.2, position=(-6.0, -10.0, 14.0)
        )


def _preload() -> None:
    """Import MuJoCo-backed modules on this (main) thread: importing them first inside a
    callback thread can stall behind the import lock while other threads import."""
    for name in (
        "sim.locomotion.evaluate",
        "sim.locomotion.optimize",
        "sim.meshes",
        "sim.assembly.world",
        "sim.assembly.strong",
        "planner.worlds.assemble",
        "planner.adaptive",
    ):
        with contextlib.suppress(ImportError):
            importlib.import_module(name)
    for kind in PART_KINDS:
        part_mesh(kind)
    part_mesh("B_outer", STREAM_SEGMENTS)
