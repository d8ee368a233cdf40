"""An unstructured floor for walking robots: seeded smooth bumps, a MuJoCo heightfield.

The bumps are white noise drawn from ``seed``, smoothed by a Gaussian of ``smooth_m`` and
scaled so that the highest is ``height_m`` above the flat floor (the lowest at it): a room's
rugs, thresholds and uneven tiles rather than terrain. Within ``flat_m`` of the robot's start
the floor stays flat (blending to the bumps over ``smooth_m``), so that every start rests on
the floor as on the flat one. A robot's model of itself (WalkWorld.twin) does not know the
bumps: its predictions are of a flat floor.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

HFIELD = "rough_floor"
"""Name of the heightfield and of its geom."""


@dataclass(frozen=True)
class RoughFloor:
    """The bumps' parameters."""

    height_m: float = 0.01
    """The highest bump (m above the flat floor)."""
    smooth_m: float = 0.08
    """Standard deviation of the smoothing (m): about the bumps' half-width."""
    cell_m: float = 0.02
    """Spacing of the heightfield's samples (m)."""
    half_m: float = 3.5
    """The field covers this far round the start in x and y (m)."""
    flat_m: float = 0.45
    """Radius of the flat patch round the start (m)."""
    seed: int = 0

    def __post_init__(self) -> None:
        if not 0 < self.height_m <= 0.1:
            raise ValueError(f"rough floor: height_m {self.height_m} must be in (0, 0.1] m")
        if not 0 < self.cell_m <= self.smooth_m <= 1.0:
            raise ValueError("rough floor: need 0 < cell_m <= smooth_m <= 1 m")

    def heights(self) -> np.ndarray:
        """(n, n) heights in [0, 1] (times ``height_m``), row = y, column = x, from -half_m."""
        from scipy.ndimage import gaussian_filter

        n = int(np.ceil(2 * self.half_m / self.cell_m)) + 1
        rng = np.random.default_rng(np.random.SeedSequence([self.seed, 17]))
        z = gaussian_filter(rng.standard_normal((n, n)), self.smooth_m / self.cell_m, mode="wrap")
        c = np.linspace(-self.half_m, self.half_m, n)
        r = np.hypot(*np.meshgrid(c, c, indexing="xy"))
        ramp = np.clip((r - self.flat_m) / self.smooth_m, 0.0, 1.0)
        z = (z - z.min()) * ramp
        top = float(z.max())
        return z / top if top > 0 else z

    def add_to(self, spec: mujoco.MjSpec, centre: np.ndarray, friction: float) -> None:
        """The heightfield and its geom, centred on ``centre`` (x, y world m), on the floor."""
        h = self.heights()
        n = h.shape[0]
        spec.add_hfield(
            name=HFIELD,
            size=[self.half_m, self.half_m, self.height_m, 0.01],
            nrow=n,
            ncol=n,
            userdata=h.ravel().tolist(),
        )
        spec.worldbody.add_geom(
            name=HFIELD,
            type=mujoco.mjtGeom.mjGEOM_HFIELD,
            hfieldname=HFIELD,
            pos=[float(centre[0]), float(centre[1]), 0.0],
            friction=[friction, 0.005, 0.0001],
            rgba=[0.7, 0.68, 0.62, 1],
        )
