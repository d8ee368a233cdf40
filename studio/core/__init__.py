"""What the studio does, whatever shows it: the voxel editor, the design library, jobs, and the
adapter over planner/ and sim/ (``service``)."""

from __future__ import annotations

from studio.core.editor import (
    Bounds,
    Cell,
    EditError,
    Hit,
    Symmetry,
    VoxelEditor,
    box_cells,
    pick,
    size_cm,
)
from studio.core.job_kinds import (
    WORLDS,
    WorldName,
    assembly_job,
    gait_job,
    mujoco_world_available,
    register_default_kinds,
)
from studio.core.jobs import (
    CANCELLED,
    DONE,
    FAILED,
    FINISHED,
    QUEUED,
    RUNNING,
    Cancelled,
    Job,
    JobContext,
    JobError,
    JobFn,
    JobManager,
    JobState,
)
from studio.core.library import Design, Library, LibraryError, NotFound, default_db_path
from studio.core.recipe_worker import RecipeRequest, RecipeWorker
from studio.core.service import BadInput, RecipeOutcome, Unavailable

__all__ = [
    "BadInput",
    "Bounds",
    "CANCELLED",
    "Cancelled",
    "Cell",
    "DONE",
    "Design",
    "EditError",
    "FAILED",
    "FINISHED",
    "Hit",
    "Job",
    "JobContext",
    "JobError",
    "JobFn",
    "JobManager",
    "JobState",
    "Library",
    "LibraryError",
    "NotFound",
    "QUEUED",
    "RUNNING",
    "RecipeOutcome",
    "RecipeRequest",
    "RecipeWorker",
    "Symmetry",
    "Unavailable",
    "VoxelEditor",
    "WORLDS",
    "WorldName",
    "assembly_job",
    "box_cells",
    "default_db_path",
    "gait_job",
    "mujoco_world_available",
    "pick",
    "register_default_kinds",
    "size_cm",
]
