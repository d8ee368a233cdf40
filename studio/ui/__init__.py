"""The studio's viser UI: the scene, the panels and their geometry.

``StudioUI`` (studio.ui.app) composes them around the shared design session
(studio.core.session); the panels get the session and what else they use
(the GUI, the scene, the job runner, the library) explicitly."""

from studio.ui.app import StudioUI
from studio.ui.assembly_panel import AssemblyPanel, result_figures
from studio.ui.assembly_view import AssemblyView
from studio.ui.design_panel import DesignPanel
from studio.ui.files_panel import FilesPanel
from studio.ui.gait_panel import GaitPanel, robot_label
from studio.ui.library_panel import LibraryPanel
from studio.ui.metamodules import BodyView, MetamoduleView, PartsView, part_mesh
from studio.ui.recipe_panel import RecipePanel, StatusLine, recipe_summary, seed_table
from studio.ui.scene import DesignScene, seed_colour
from studio.ui.view_geometry import (
    CameraPose,
    FloorRect,
    Mesh,
    assembly_floor,
    centred,
    centring_offset,
    design_view,
    floor_sockets,
    framing,
    in_view,
    lattice_lines,
    merged_path,
    ribbon,
)

__all__ = [
    "AssemblyPanel",
    "AssemblyView",
    "BodyView",
    "CameraPose",
    "DesignPanel",
    "DesignScene",
    "FilesPanel",
    "FloorRect",
    "GaitPanel",
    "LibraryPanel",
    "Mesh",
    "MetamoduleView",
    "PartsView",
    "RecipePanel",
    "StatusLine",
    "StudioUI",
    "assembly_floor",
    "centred",
    "centring_offset",
    "design_view",
    "floor_sockets",
    "framing",
    "in_view",
    "lattice_lines",
    "merged_path",
    "part_mesh",
    "recipe_summary",
    "result_figures",
    "ribbon",
    "robot_label",
    "seed_colour",
    "seed_table",
]
