"""The views' geometry without a server: cameras, floor lines, foot-trace ribbons, placement."""

from __future__ import annotations

import ast
from pathlib import Path

import numpy as np
import pytest

from planner.geometry.lattice import PITCH_M
from studio.core import service
from studio.core.editor import Bounds
from studio.ui.view_geometry import (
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

ROOT = Path(__file__).resolve().parents[3]


def test_ribbon_follows_the_path():
    pts = np.array([[0, 0, 0], [3, 0, 0], [3, 2, 0], [3, 2, 1]], dtype=float)
    verts, faces = ribbon(pts, 0.4)
    assert verts.shape == (12, 3) and faces.shape == (6, 3) and faces.max() == 11
    quads = verts.reshape(3, 4, 3)
    for (a, b), q in zip(zip(pts[:-1], pts[1:], strict=True), quads, strict=True):
        d = (b - a) / np.linalg.norm(b - a)
        # the quad's two ends are centred on the segment's ends pushed out by half the width
        np.testing.assert_allclose((q[0] + q[1]) / 2, a - 0.2 * d, atol=1e-6)
        np.testing.assert_allclose((q[2] + q[3]) / 2, b + 0.2 * d, atol=1e-6)
        assert np.linalg.norm(q[1] - q[0]) == pytest.approx(0.4)
        assert abs(np.dot(q[1] - q[0], d)) < 1e-6
    # floor segments lie flat; the upright one faces x (spans y)
    assert np.ptp(quads[0][:, 2]) < 1e-6 and np.ptp(quads[1][:, 2]) < 1e-6
    assert np.ptp(quads[2][:, 1]) > 0.39 and np.ptp(quads[2][:, 0]) < 1e-6
    # both triangles of a quad cover it: each face's vertices are one quad's
    assert all(len({int(v) // 4 for v in f}) == 1 for f in faces)


def test_merged_path_and_framing():
    pts = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [2, 1, 0], [2, 2, 0], [1, 2, 0], [2, 2, 0]])
    got = merged_path(pts.astype(float))
    # corners, the step back and both ends stay; the points inside straight runs go
    assert got.tolist() == [[0, 0, 0], [2, 0, 0], [2, 2, 0], [1, 2, 0], [2, 2, 0]]
    # every point of the polyline lies on a merged segment
    for p in pts:
        d = [
            np.linalg.norm(np.cross(b - a, p - a)) + max(0, np.dot(p - a, p - b))
            for a, b in zip(got[:-1], got[1:], strict=True)
        ]
        assert min(d) < 1e-9
    lo, hi = np.array([-3.0, 2.0, 0.0]), np.array([17.0, 12.0, 3.0])
    pos, at = (np.asarray(v) for v in framing(lo, hi))
    assert at[:2] == pytest.approx([7.0, 7.0])
    # through a 75 degree (vertical, viser's default) camera on a canvas 0.9 as wide as high,
    # the floor's corners are all in the picture, and not all of them well inside it (the floor
    # fills the view)
    f = at - pos
    f /= np.linalg.norm(f)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    t = np.tan(np.radians(37.5))
    ndc = []
    for x in (lo[0], hi[0]):
        for y in (lo[1], hi[1]):
            v = np.array([x, y, 0.0]) - pos
            ndc.append((abs(v @ r / (v @ f) / (0.9 * t)), abs(v @ u / (v @ f) / t)))
    assert np.max(ndc) <= 1.0 + 1e-9
    assert np.max(ndc) > 0.95


def _picture_coordinates(pose, pts, fov_deg=75.0, aspect=0.9) -> np.ndarray:
    """|x| / half width and |y| / half height of ``pts`` in the camera's picture (1 = edge)."""
    pos, at = np.asarray(pose.position), np.asarray(pose.look_at)
    f = (at - pos) / np.linalg.norm(at - pos)
    r = np.cross(f, [0.0, 0.0, 1.0])
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    v = np.asarray(pts, dtype=float) - pos
    t = np.tan(np.radians(fov_deg) / 2)
    return np.stack([np.abs(v @ r / (v @ f)) / (aspect * t), np.abs(v @ u / (v @ f)) / t], axis=1)


@pytest.mark.parametrize("name", service.list_templates())
def test_framing_encloses_every_cell_of_a_design_on_the_floor(name):
    bounds = Bounds()
    cells = np.array(centred(service.load_template(name)[1], bounds), dtype=float)
    starts = np.array([[1.0, 1.0, 0.0], [bounds.nx - 2.0, 2.0, 0.0]])
    rect = assembly_floor(starts, cells, bounds)
    assert np.all(rect.lo <= cells.min(axis=0)) and np.all(rect.hi >= cells.max(axis=0) + 1)
    assert np.all(rect.lo[:2] <= starts.min(axis=0)[:2])
    pose = framing(rect.lo, rect.hi)
    # the floor square of every cell and of every start, all four corners, is in the picture
    squares = np.concatenate([cells, starts])[:, None, :] * [1, 1, 0] + np.array(
        [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]]
    )
    assert in_view(pose, squares.reshape(-1, 3))
    # the nearest such camera: the rectangle's corners touch the picture's edge
    corners = [[x, y, 0.0] for x in (rect.lo[0], rect.hi[0]) for y in (rect.lo[1], rect.hi[1])]
    assert _picture_coordinates(pose, corners).max() > 0.95


def test_framing_keeps_its_distance_from_a_small_floor():
    pose = framing(np.array([0.0, 0.0, 0.0]), np.array([1.0, 1.0, 0.0]))
    assert np.linalg.norm(np.subtract(pose.position, pose.look_at)) == pytest.approx(6.0)


def test_the_design_view_looks_at_the_middle_of_the_floor():
    bounds = Bounds()
    pose = design_view(bounds)
    assert pose.look_at == (bounds.nx / 2, bounds.ny / 2, 1.0)
    assert pose.position == (bounds.nx / 2 + 5.0, bounds.ny / 2 - 9.0, 7.5)
    # seen from the direction framing uses (the design view looks 1 cell above the floor)
    pos, at = framing(np.zeros(3), np.array([bounds.nx, bounds.ny, 0.0]))
    d = np.subtract(pose.position, pose.look_at) + [0.0, 0.0, 1.0]
    np.testing.assert_allclose(np.cross(d, np.subtract(pos, at)), 0.0, atol=1e-9)


def test_without_a_goal_the_assembly_floor_holds_the_design_floor():
    bounds = Bounds()
    rect = assembly_floor(np.array([[-4.0, 3.0, 0.0]]), None, bounds)
    assert rect.lo.tolist() == [-6.0, -2.0, -2.0]
    assert rect.hi.tolist() == [bounds.nx - 1 + 3.0, bounds.ny - 1 + 3.0, 3.0]


@pytest.mark.parametrize("step", [1, 5])
def test_lattice_lines_lie_on_the_110_mm_grid(step):
    lo, hi = np.array([-3.0, 2.0, 0.0]), np.array([17.0, 12.0, 3.0])
    segs = lattice_lines(lo, hi, 0.003, step)
    assert segs.shape == (len(range(-3, 18, step)) + len(range(2, 13, step)), 2, 3)
    metres = segs[..., :2].astype(np.float64) * PITCH_M
    # every end on a grid line (a multiple of 110 mm, of step cells from lo), the lines axis-
    # parallel, spanning the rectangle, at the given height
    on_grid = (metres - lo[:2] * PITCH_M) / (step * PITCH_M)
    np.testing.assert_allclose(on_grid, np.round(on_grid), atol=1e-9)
    x_lines, y_lines = segs[segs[:, 0, 0] == segs[:, 1, 0]], segs[segs[:, 0, 1] == segs[:, 1, 1]]
    assert len(x_lines) + len(y_lines) == len(segs)
    assert set(x_lines[:, :, 1].ravel()) == {2.0, 12.0}
    assert set(y_lines[:, :, 0].ravel()) == {-3.0, 17.0}
    assert np.all(segs[..., 2] == np.float32(0.003))


def test_floor_sockets_sit_in_the_middle_of_every_cell():
    pts = floor_sockets(4, 3)
    assert pts.shape == (12, 3) and pts.dtype == np.float32
    assert {(x - 0.5, y - 0.5) for x, y, _ in pts.tolist()} == {
        (i, j) for i in range(4) for j in range(3)
    }


def test_ribbons_have_4_vertices_and_2_faces_per_segment():
    rng = np.random.default_rng(3)
    for n in (2, 3, 9):
        pts = np.cumsum(rng.integers(-1, 2, size=(n, 3)).astype(float) + [3, 0, 0], axis=0)
        mesh = ribbon(pts, 0.3)
        assert mesh.vertices.shape == (4 * (n - 1), 3) and mesh.faces.shape == (2 * (n - 1), 3)
        assert mesh.vertices.dtype == np.float32 and mesh.faces.dtype == np.uint32


def test_centred_puts_a_design_in_the_middle_of_the_floor():
    bounds = Bounds()
    cells = [(0, 0, 0), (3, 0, 0), (3, 1, 2)]
    got = np.array(centred(cells, bounds))
    assert (got - np.array(cells))[:, 2].tolist() == [0, 0, 0]
    lo, hi = got.min(axis=0), got.max(axis=0)
    assert lo[0] + hi[0] + 1 in (bounds.nx - 1, bounds.nx, bounds.nx + 1)
    assert lo[1] + hi[1] + 1 in (bounds.ny - 1, bounds.ny, bounds.ny + 1)
    assert centred([], bounds) == []


def test_centring_offset_moves_the_mean_to_the_middle():
    bounds = Bounds()
    pos = np.array([[1.0, 2.0, 0.5], [3.0, 6.0, 1.5]])
    moved = pos + centring_offset(pos, bounds)
    assert moved[:, :2].mean(axis=0).tolist() == [bounds.nx / 2, bounds.ny / 2]
    assert moved[:, 2].tolist() == [0.5, 1.5]


@pytest.mark.parametrize(
    "module", ["studio/ui/view_geometry.py", "studio/core/session.py", "studio/playback/poses.py"]
)
def test_pure_modules_import_no_gui(module):
    """The geometry, the session and the poses import neither viser nor trimesh."""
    tree = ast.parse((ROOT / module).read_text())
    names = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    names += [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert not [n for n in names if n.split(".")[0] in ("viser", "trimesh")]


def test_no_panel_imports_the_app():
    for path in sorted((ROOT / "studio" / "ui").glob("*.py")):
        if path.name in ("app.py", "__init__.py"):
            continue
        tree = ast.parse(path.read_text())
        names = [n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
        names += [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
        assert "studio.ui.app" not in names, path.name


def test_outline_draws_creases_only():
    from studio.ui.view_geometry import outline

    assert len(outline([(0, 0, 0)])) == 12
    # a 2 x 1 x 1 bar: its 4 long edges in 2 unit pieces each, no line across its flat faces
    bar = outline([(0, 0, 0), (1, 0, 0)])
    assert len(bar) == 16
    assert not any((s[:, 0] == 1).all() for s in bar)
    # a 2 x 2 x 2 cube: 12 edges of 2 units; nothing inside
    cube = outline([(i, j, k) for i in range(2) for j in range(2) for k in range(2)])
    assert len(cube) == 24 and not any(((s > 0) & (s < 2)).all() for s in cube)
    # two cubes touching along an edge: that edge once
    assert len(outline([(0, 0, 0), (1, 1, 0)])) == 23
    assert outline([]).shape == (0, 2, 3)
