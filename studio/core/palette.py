"""The seed colours: the scene, the assembly view and the exported meshes draw seed ``n`` in
``seed_colour(n)``, so a picture, a download and the studio agree (no viser import here)."""

from __future__ import annotations

SEED_PALETTE: tuple[tuple[int, int, int], ...] = (
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (255, 187, 120),
    (188, 189, 34),
    (23, 190, 207),
    (57, 59, 121),
    (99, 121, 57),
    (140, 109, 49),
    (132, 60, 57),
    (123, 65, 115),
)


def seed_colour(order: int) -> tuple[int, int, int]:
    """The RGB colour of seed ``order`` (the palette repeats)."""
    return SEED_PALETTE[order % len(SEED_PALETTE)]
