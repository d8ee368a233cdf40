"""The studio's voxel editing model: edits, undo/redo, symmetry, box fill, picking by ray."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from studio.core.editor import Bounds, EditError, Symmetry, VoxelEditor, box_cells, pick, size_cm


def test_add_remove_and_count_and_size():
    ed = VoxelEditor()
    assert ed.add([(1, 1, 0), (2, 1, 0)])
    assert ed.count == 2
    assert ed.size_cm() == (22.0, 11.0, 11.0)
    assert not ed.add([(1, 1, 0)])  # no change, no undo step
    assert ed.remove([(1, 1, 0)])
    assert ed.cells == {(2, 1, 0)}
    assert ed.summary() == "1 cell, 11 x 11 x 11 cm"


def test_bad_edits_change_nothing():
    ed = VoxelEditor([(0, 0, 0)])
    rev = ed.revision
    with pytest.raises(EditError, match="outside the floor"):
        ed.add([(1, 1, 0), (0, 0, -1)])
    with pytest.raises(EditError, match="3 integer"):
        ed.add([(1, 2)])
    assert ed.cells == {(0, 0, 0)}
    assert ed.revision == rev and not ed.can_undo


def test_unlimited_undo_redo():
    ed = VoxelEditor()
    for i in range(300):
        ed.add([(i % 20, i // 20, 0)])
    assert ed.count == 300
    for _ in range(300):
        assert ed.undo()
    assert ed.count == 0 and not ed.undo()
    for _ in range(300):
        assert ed.redo()
    assert ed.count == 300 and not ed.redo()
    ed.undo()
    ed.add([(5, 5, 5)])  # a new edit drops the redo branch
    assert not ed.can_redo


def test_box_fill_and_clear():
    ed = VoxelEditor()
    ed.box((3, 1, 0), (1, 2, 1))
    assert ed.cells == box_cells((1, 1, 0), (3, 2, 1))
    assert ed.count == 12
    ed.box((2, 1, 0), (2, 2, 1), remove=True)
    assert ed.count == 8
    ed.clear()
    assert ed.count == 0
    ed.undo()
    assert ed.count == 8


def test_symmetry_even_and_odd():
    ed = VoxelEditor()
    ed.set_symmetry(Symmetry(axis=0, centre=5, parity="even"))
    ed.add([(4, 2, 0)])
    assert ed.cells == {(4, 2, 0), (5, 2, 0)}
    ed.add([(2, 2, 1)])
    assert (7, 2, 1) in ed.cells
    ed.set_symmetry(Symmetry(axis=1, centre=5, parity="odd"))
    ed.clear()
    ed.add([(0, 5, 0)])
    assert ed.cells == {(0, 5, 0)}  # on the plane: its own image
    ed.add([(0, 3, 0)])
    assert ed.cells == {(0, 5, 0), (0, 3, 0), (0, 7, 0)}
    ed.remove([(0, 7, 0)])
    assert ed.cells == {(0, 5, 0)}
    with pytest.raises(EditError):
        Symmetry(axis=2, centre=0)


def test_symmetry_image_outside_floor_is_refused():
    ed = VoxelEditor(bounds=Bounds(10, 10, 5))
    ed.set_symmetry(Symmetry(axis=0, centre=2, parity="even"))
    with pytest.raises(EditError, match="outside"):
        ed.add([(8, 0, 0)])  # image at -5
    assert ed.count == 0


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 9), st.integers(0, 9), st.integers(0, 4)), max_size=30))
def test_undo_restores_every_state(cells):
    ed = VoxelEditor(bounds=Bounds(10, 10, 5))
    states = [ed.cells]
    for n, c in enumerate(cells):
        changed = ed.remove([c]) if n % 3 == 2 else ed.add([c])
        if changed:
            states.append(ed.cells)
    for s in reversed(states[:-1]):
        assert ed.undo()
        assert ed.cells == s
    assert not ed.undo()


def test_size_cm_empty():
    assert size_cm([]) == (0.0, 0.0, 0.0)


def test_pick_floor_from_above():
    b = Bounds()
    hit = pick((3.5, 4.5, 10.0), (0, 0, -1), [], b)
    assert hit is not None and hit.on_floor
    assert hit.cell == (3, 4, -1) and hit.normal == (0, 0, 1)
    assert hit.adjacent == (3, 4, 0)


def test_pick_voxel_top_and_side():
    b = Bounds()
    cells = [(3, 4, 0), (3, 4, 1)]
    top = pick((3.5, 4.5, 10.0), (0, 0, -1), cells, b)
    assert top.cell == (3, 4, 1) and top.adjacent == (3, 4, 2)
    side = pick((-5.0, 4.5, 1.5), (1, 0, 0), cells, b)
    assert side.cell == (3, 4, 1) and side.normal == (-1, 0, 0) and side.adjacent == (2, 4, 1)
    slanted = pick((10.2, 4.3, 6.0), (-1, 0.02, -0.8), cells, b)
    assert slanted is not None and slanted.cell in {(3, 4, 0), (3, 4, 1), (slanted.cell[0], 4, -1)}


def test_pick_misses():
    b = Bounds()
    assert pick((3.5, 4.5, 10.0), (0, 0, 1), [], b) is None  # looking up
    assert pick((-5, -5, 5), (-1, 0, 0), [], b) is None  # looking away
    assert pick((0, 0, 0), (0, 0, 0), [], b) is None
