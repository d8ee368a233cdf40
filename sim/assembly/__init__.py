"""The MuJoCo assembly world: planner's controllers drive physical metamodules.

world (the world and its one call) runs on planner.worlds.base's event loop; motion (a
transition's servo path), hardware (servos, welds, sensing), scene and floor (the compiled
model), docking (pose maths), frames (the pose stream), results, stands (does the finished
furniture stand), loads, loadmodel and loadtest (will it hold a person), compare (lattice
against MuJoCo) and params (the numbers).
"""

from sim.assembly.compare import WorldsRow, compare_worlds
from sim.assembly.docking import body_poses, can_latch, pose_error, state_body_poses, weld_data
from sim.assembly.frames import Frame, FrameFile, FrameRecorder, load_frames
from sim.assembly.hardware import Hardware
from sim.assembly.loads import LoadCase, builtin_load, point_load
from sim.assembly.loadtest import LoadResult, PartLoad, Ratings, load_test
from sim.assembly.motion import Motion, Phase, Reversal
from sim.assembly.params import AssemblyPhysics
from sim.assembly.results import MujocoAssemblyResult
from sim.assembly.scene import Scene, build_scene
from sim.assembly.stands import StandsResult, furniture_stands, furniture_welds, recipe_states
from sim.assembly.world import MujocoWorld, run_mujoco_assembly

__all__ = [
    "AssemblyPhysics",
    "Frame",
    "FrameFile",
    "FrameRecorder",
    "Hardware",
    "LoadCase",
    "LoadResult",
    "Motion",
    "MujocoAssemblyResult",
    "MujocoWorld",
    "PartLoad",
    "Phase",
    "Ratings",
    "Reversal",
    "Scene",
    "StandsResult",
    "WorldsRow",
    "body_poses",
    "builtin_load",
    "build_scene",
    "can_latch",
    "compare_worlds",
    "furniture_stands",
    "furniture_welds",
    "load_test",
    "load_frames",
    "point_load",
    "pose_error",
    "recipe_states",
    "run_mujoco_assembly",
    "state_body_poses",
    "weld_data",
]
