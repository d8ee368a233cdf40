"""A small picture of a design: its cells as isometric cubes, each seed in its studio colour.

Drawn with Pillow (painter's order: the cubes farthest from the viewer first, three faces each,
shaded as lit from above), at twice the size and scaled down for smooth edges; no GL, so it
works in any process. A design's thumbnail depends on its cells and seeds only, so it is
cached by them (a library list redrawn after a save draws only the new one).
"""

from __future__ import annotations

import functools
import io
from collections.abc import Iterable, Sequence

from PIL import Image, ImageDraw

from studio.core.palette import seed_colour

Cell = tuple[int, int, int]

THUMB_PX = 96
PLAIN = (170, 178, 190)
"""A cell of no seed (a design saved without a recipe): the design view's voxel grey."""
SHADES = (1.0, 0.78, 0.62)
"""Top, +x and +y faces."""
_C30, _S30 = 0.8660254, 0.5


def _project(x: float, y: float, z: float) -> tuple[float, float]:
    # seen from +x, +y, +z: x to the lower right, y to the lower left, z up
    return ((x - y) * _C30, (x + y) * _S30 - z)


def _faces(c: Cell) -> list[list[tuple[float, float, float]]]:
    i, j, k = c
    return [
        [(i, j, k + 1), (i + 1, j, k + 1), (i + 1, j + 1, k + 1), (i, j + 1, k + 1)],
        [(i + 1, j, k), (i + 1, j + 1, k), (i + 1, j + 1, k + 1), (i + 1, j, k + 1)],
        [(i, j + 1, k), (i + 1, j + 1, k), (i + 1, j + 1, k + 1), (i, j + 1, k + 1)],
    ]


def thumbnail_png(
    cells: Iterable[Sequence[int]], seeds: Iterable[dict] = (), size: int = THUMB_PX
) -> bytes:
    """PNG bytes of ``cells`` (a recipe document's ``seeds`` colour theirs), ``size`` pixels
    square on a transparent background; an empty design gives an empty picture."""
    key = tuple(sorted((int(c[0]), int(c[1]), int(c[2])) for c in cells))
    colour_of = tuple(
        sorted(
            ((int(c[0]), int(c[1]), int(c[2])), int(s["order"]))
            for s in seeds
            for c in s.get("cells", [])
        )
    )
    return _draw(key, colour_of, int(size))


def design_thumbnail_png(cells: Iterable[Sequence[int]], recipe: dict | None) -> bytes:
    """A library design's thumbnail: its cells, coloured by its saved recipe's seeds."""
    seeds = (recipe or {}).get("seeds") or []
    return thumbnail_png(cells, seeds if isinstance(seeds, list) else [])


@functools.lru_cache(maxsize=256)
def _draw(cells: tuple[Cell, ...], colour_of: tuple[tuple[Cell, int], ...], size: int) -> bytes:
    big = 2 * size
    img = Image.new("RGBA", (big, big), (0, 0, 0, 0))
    if cells:
        order = dict(colour_of)
        have = set(cells)
        corners = [_project(*p) for c in cells for f in _faces(c) for p in f]
        xs, ys = [p[0] for p in corners], [p[1] for p in corners]
        span = max(max(xs) - min(xs), max(ys) - min(ys), 1e-9)
        scale = 0.9 * big / span
        ox = (big - (max(xs) - min(xs)) * scale) / 2 - min(xs) * scale
        oy = (big - (max(ys) - min(ys)) * scale) / 2 - min(ys) * scale
        draw = ImageDraw.Draw(img)
        outline = max(1, big // 128)
        for c in sorted(cells, key=lambda c: (c[0] + c[1] + c[2], c[2])):
            base = seed_colour(order[c]) if c in order else PLAIN
            hidden = ((c[0], c[1], c[2] + 1), (c[0] + 1, c[1], c[2]), (c[0], c[1] + 1, c[2]))
            for face, shade, cover in zip(_faces(c), SHADES, hidden, strict=True):
                if cover in have:
                    continue  # a neighbour's cube hides this face
                pts = [
                    (ox + x * scale, oy + y * scale) for x, y in map(lambda p: _project(*p), face)
                ]
                fill = tuple(int(v * shade) for v in base) + (255,)
                draw.polygon(pts, fill=fill, outline=(60, 64, 72, 255), width=outline)
    out = io.BytesIO()
    img.resize((size, size), Image.Resampling.LANCZOS).save(out, format="PNG", optimize=True)
    return out.getvalue()
