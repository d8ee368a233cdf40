"""An independent checker of seeding recipes, for the tests.

It re-derives everything from the kinematic core (configuration table, rotations, cloud table)
with plain Python sets, sharing no code with planner.recipes.solver* or planner.recipes.cover*: the solver's
output is only trusted when this accepts it.
"""

from __future__ import annotations

import functools
from collections import deque

import numpy as np
import pytest

from planner.geometry.clouds import cloud_table
from planner.geometry.configurations import config_table
from planner.geometry.kinematics import FOOT
from planner.geometry.lattice import ROTATIONS

pytestmark = pytest.mark.usefixtures("cloud_tables")

REACHABLE = {
    "PER": {"I", "L", "U", "3D-S"},
    "PAR": {"I", "L", "S", "3D-S"},
    "SRS": {"I", "L", "S", "U", "3D-S"},
    "SRZ": {"I", "L", "S", "U", "3D-S"},
}
FACES = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]


def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def path_shape(cells) -> str:
    """Shape name of a 4-cell path, from the definitions in docs/conventions.md, "Shapes"."""
    d = [tuple(np.subtract(cells[i + 1], cells[i])) for i in range(3)]
    assert all(sum(abs(x) for x in s) == 1 for s in d), f"not a path: {cells}"
    axes = {next(i for i in range(3) if s[i]) for s in d}
    if d[0] == d[1] == d[2]:
        return "I"
    if len(axes) == 3:
        return "3D-S"
    if d[0] == d[1] or d[1] == d[2]:
        return "L"
    if d[0] == d[2]:
        return "S"
    assert d[0] == tuple(-x for x in d[2]), f"path folds back: {cells}"
    return "U"


def _connected_to_floor(cells: set) -> bool:
    seen = {c for c in cells if c[2] == 0}
    queue = deque(seen)
    while queue:
        c = queue.popleft()
        for f in FACES:
            n = _add(c, f)
            if n in cells and n not in seen:
                seen.add(n)
                queue.append(n)
    return seen == cells


def _open_space(placed: set, lo, hi) -> np.ndarray:
    """Bool grid over the box [lo, hi]: free cells reachable from its sides or top."""
    dims = tuple(hi[i] - lo[i] + 1 for i in range(3))
    free = np.ones(dims, dtype=bool)
    for c in placed:
        free[c[0] - lo[0], c[1] - lo[1], c[2] - lo[2]] = False
    seen = np.zeros(dims, dtype=bool)
    seen[[0, -1]] = True
    seen[:, [0, -1]] = True
    seen[:, :, -1] = True
    seen &= free
    while True:  # grow through free cells, one face step per round, until nothing changes
        grown = seen.copy()
        for axis in range(3):
            grown |= np.roll(seen, 1, axis) & _not_first(dims, axis)
            grown |= np.roll(seen, -1, axis) & _not_last(dims, axis)
        grown &= free
        if (grown == seen).all():
            return seen
        seen = grown


def _not_first(dims, axis) -> np.ndarray:
    m = np.ones(dims, dtype=bool)
    np.moveaxis(m, axis, 0)[0] = False
    return m


def _not_last(dims, axis) -> np.ndarray:
    m = np.ones(dims, dtype=bool)
    np.moveaxis(m, axis, 0)[-1] = False
    return m


def check_recipe(recipe, shape_cells) -> None:
    """Raise AssertionError naming the first broken rule; return None when the recipe is good."""
    t = recipe.type_name
    table = config_table(t)
    clouds = cloud_table(t)
    want = {tuple(int(v) for v in c) for c in shape_cells}
    covered = [c for s in recipe.seeds for c in s.cells]
    assert len(covered) == len(set(covered)), "a cell is used by two seeds"
    assert set(covered) == want, "the seeds do not cover the shape exactly"
    lo = tuple(min(c[i] for c in want) - 4 for i in range(3))
    lo = (lo[0], lo[1], 0)
    hi = tuple(max(c[i] for c in want) + 4 for i in range(3))
    placed: set = set()
    owner: dict = {}
    for n, s in enumerate(recipe.seeds):
        assert s.order == n
        cells = [tuple(c) for c in s.cells]
        shape = path_shape(cells)
        assert shape == s.shape, f"seed {n}: shape {s.shape} but its cells are {shape}"
        assert shape in REACHABLE[t], f"seed {n}: {t} cannot take shape {shape}"
        rot = ROTATIONS[s.foot_rot]
        foot = np.array(cells[0])
        expect = [tuple(int(v) for v in rot @ c + foot) for c in table.cells[FOOT, s.config]]
        assert expect == cells, f"seed {n}: cells are not its configuration's"
        face = tuple(int(v) for v in rot @ np.array([-1, 0, 0]))
        assert face == tuple(s.foot_face), f"seed {n}: foot face"
        rest = _add(cells[0], face)
        if s.support == -1:
            assert cells[0][2] == 0 and face == (0, 0, -1), f"seed {n}: not on the floor"
        else:
            assert owner.get(rest) == s.support < n, f"seed {n}: foot not on seed {s.support}"
        # fold-in from the arrival configuration
        a = s.arrival
        a_cells = [tuple(int(v) for v in rot @ c + foot) for c in table.cells[FOOT, a]]
        assert all(c[2] >= 0 for c in a_cells), f"seed {n}: arrival below the floor"
        assert not set(a_cells) & placed, f"seed {n}: arrival pose overlaps earlier seeds"
        head_face = tuple(int(v) for v in rot @ table.free_face[FOOT, a])
        on = _add(a_cells[3], head_face)
        floor = a_cells[3][2] == 0 and head_face == (0, 0, -1)
        assert floor or on in placed, f"seed {n}: arriving head is on no connector"
        if a != s.config:
            assert not clouds.self_collides(FOOT, a, s.config), f"seed {n}: fold hits itself"
            cloud = {
                tuple(int(v) for v in rot @ c + foot)
                for c in clouds.cloud_offsets(FOOT, a, s.config)
            }
            assert all(c[2] >= 0 for c in cloud), f"seed {n}: fold goes below the floor"
            assert not cloud & placed, f"seed {n}: fold-in crosses earlier seeds"
        out_of_box = any(not all(lo[i] <= c[i] <= hi[i] for i in range(3)) for c in a_cells)
        if not out_of_box:
            free = _open_space(placed, lo, hi)
            reach = any(free[c[0] - lo[0], c[1] - lo[1], c[2] - lo[2]] for c in a_cells)
            assert reach, f"seed {n}: arrival sealed off"
        placed |= set(cells)
        for c in cells:
            owner[c] = n
        assert _connected_to_floor(placed), f"stage {n}: not connected to the floor"


@functools.cache
def _placement_shapes(type_name: str) -> frozenset:
    """Distinct (cell offsets from the foot, foot face) over all configurations and rotations."""
    table = config_table(type_name)
    out = set()
    for rot in ROTATIONS:
        face = tuple(int(v) for v in rot @ np.array([-1, 0, 0]))
        rotated = np.einsum("ij,cnj->cni", rot, table.cells[FOOT])
        for cells in {tuple(map(tuple, c.tolist())) for c in rotated}:
            out.add((cells, face))
    return frozenset(out)


def supported_cover_exists(type_name: str, shape_cells) -> bool:
    """Brute force, for small shapes: is there an exact cover by placements of the type whose
    feet rest on the floor or on other cells, with support that does not loop? (No ordering.)"""
    want = {tuple(int(v) for v in c) for c in shape_cells}
    places = set()
    for foot in want:
        for offsets, face in _placement_shapes(type_name):
            cells = tuple(_add(foot, o) for o in offsets)
            rest = _add(foot, face)
            on_floor = foot[2] == 0 and face == (0, 0, -1)
            if set(cells) <= want and (on_floor or (rest in want and rest not in cells)):
                places.add((cells, None if on_floor else rest))
    by_cell: dict = {}
    for p in places:
        for c in p[0]:
            by_cell.setdefault(c, []).append(p)

    def loop_free(chosen) -> bool:
        owner = {c: i for i, p in enumerate(chosen) for c in p[0]}
        for i in range(len(chosen)):
            seen, j = set(), i
            while chosen[j][1] is not None:
                if j in seen:
                    return False
                seen.add(j)
                j = owner[chosen[j][1]]
        return True

    def search(free: set, chosen: list) -> bool:
        if not free:
            return loop_free(chosen)
        cell = min(free)
        for p in by_cell.get(cell, []):
            if set(p[0]) <= free:
                chosen.append(p)
                if search(free - set(p[0]), chosen):
                    return True
                chosen.pop()
        return False

    return search(set(want), [])


# ------------------------------------------------------------------ the checker can fail


def _cube_recipe():
    from planner.io.templates import load_template
    from planner.recipes.solver import solve_recipe

    _, cells = load_template("cube16")
    return solve_recipe(cells, "SRZ"), cells


def test_checker_accepts_a_solved_recipe():
    recipe, cells = _cube_recipe()
    check_recipe(recipe, cells)


def test_checker_rejects_tampered_recipes():
    import dataclasses

    import pytest

    recipe, cells = _cube_recipe()
    seeds = list(recipe.seeds)

    def with_seed(n, **kw):
        s = list(seeds)
        s[n] = dataclasses.replace(s[n], **kw)
        return dataclasses.replace(recipe, seeds=tuple(s))

    bad = [
        dataclasses.replace(recipe, seeds=tuple(reversed(seeds))),  # order numbers wrong
        dataclasses.replace(recipe, seeds=tuple(seeds[:-1])),  # shape not covered
        with_seed(0, foot_rot=(seeds[0].foot_rot + 1) % 24),
        with_seed(1, support=-1 if seeds[1].support != -1 else 0),
        with_seed(0, shape="I" if seeds[0].shape != "I" else "L"),
    ]
    for r in bad:
        with pytest.raises(AssertionError):
            check_recipe(r, cells)
    # the stage rule: a seed floating above the floor is caught
    with pytest.raises(AssertionError):
        check_recipe(recipe, [(c[0], c[1], c[2] + 1) for c in cells])
