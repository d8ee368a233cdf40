"""Playback of studio runs: assembly timelines and frame sources, gait frames, part poses, and
the player thread that draws them."""

from studio.playback.assembly import AssemblyTimeline
from studio.playback.gait import GaitFrames, gait_frames
from studio.playback.player import Player, Tick
from studio.playback.pose_stream import LatticeFrames, SampledFrames
from studio.playback.poses import (
    PART_KINDS,
    display_rotations,
    matrix_wxyz,
    metamodule_kinds,
    metamodule_wxyz,
    seed_pose,
)

__all__ = [
    "PART_KINDS",
    "AssemblyTimeline",
    "GaitFrames",
    "LatticeFrames",
    "Player",
    "SampledFrames",
    "Tick",
    "display_rotations",
    "gait_frames",
    "matrix_wxyz",
    "metamodule_kinds",
    "metamodule_wxyz",
    "seed_pose",
]
