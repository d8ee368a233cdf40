"""Check that a Recipe is buildable, seed by seed; used on import and by `roombots recipe --check`.

Each seed must be a real placement of the type (its cells, shape and foot face follow from its
configuration and foot rotation), no cell may be used twice, the foot must rest on the floor or
on the seed named as support (which comes earlier), and the named arrival must be usable when
the seed's turn comes (planner.recipes.arrivals, planner.recipes.order): its head on the floor or on an earlier
seed, its pose and fold-in cloud clear of earlier seeds, its pose reachable from open space.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from planner.geometry.configurations import config_table
from planner.geometry.kinematics import FOOT
from planner.geometry.lattice import ROTATIONS
from planner.geometry.metamodule import FOOT_FACE
from planner.geometry.shapes import SHAPES
from planner.recipes.arrivals import bits, seed_arrivals
from planner.recipes.errors import MAX_SPAN
from planner.recipes.placements import CellIndex
from planner.recipes.wayin import OpenSpace, WayIn

if TYPE_CHECKING:
    from planner.recipes.arrivals import Arrivals
    from planner.recipes.solver import Seed


@dataclass(frozen=True)
class Problem:
    field: str
    """Path of the offending field, e.g. "seeds[3].cells"."""
    seed: int | None
    message: str


def placement_problem(type_name: str, seed: Seed) -> tuple[str, str] | None:
    """(field, message) when a seed is not the placement its config and foot_rot give."""
    table = config_table(type_name)
    cells = np.asarray(seed.cells, dtype=np.int64)
    rot = ROTATIONS[seed.foot_rot]
    expect = table.cells[FOOT, seed.config] @ rot.T + cells[0]
    if not (expect == cells).all():
        return "cells", (
            f"cells {cells.tolist()} are not configuration {seed.config} with foot rotation "
            f"{seed.foot_rot} of {type_name} (that is {expect.tolist()})"
        )
    shape = SHAPES[int(table.shape[seed.config])]
    if seed.shape != shape:
        return "shape", f"shape is {seed.shape!r} but configuration {seed.config} is {shape!r}"
    face = rot @ FOOT_FACE
    if tuple(int(v) for v in face) != tuple(seed.foot_face):
        return "foot_face", f"foot_face {list(seed.foot_face)} should be {face.tolist()}"
    return None


def verify_seeds(
    type_name: str, seeds: Sequence[Seed], shape_cells: Iterable[Iterable[int]] | None = None
) -> list[Problem]:
    """Every problem of a recipe's seeds, first ones first (empty: buildable as ordered).

    ``shape_cells``, when given, must be exactly the cells the seeds cover.
    """
    problems = _placement_problems(type_name, seeds)
    if problems:
        return problems
    owner, problems = _owners(seeds)
    if problems:
        return problems
    all_cells = np.array(sorted(owner), dtype=np.int64)
    problems = _extent_problems(all_cells, owner, shape_cells)
    if problems:
        return problems
    return _build_problems(type_name, seeds, owner, all_cells)


def _placement_problems(type_name: str, seeds: Sequence[Seed]) -> list[Problem]:
    """Seeds out of order or not the placements their configurations give."""
    problems: list[Problem] = []
    for n, s in enumerate(seeds):
        if s.order != n:
            problems.append(
                Problem(
                    field=f"seeds[{n}].order", seed=n, message=f"order is {s.order}, expected {n}"
                )
            )
        bad = placement_problem(type_name, s)
        if bad:
            problems.append(Problem(field=f"seeds[{n}].{bad[0]}", seed=n, message=bad[1]))
    return problems


def _owners(seeds: Sequence[Seed]) -> tuple[dict[tuple[int, ...], int], list[Problem]]:
    """The seed holding each cell (the first, where two do), and the cells used twice."""
    problems: list[Problem] = []
    owner: dict[tuple[int, ...], int] = {}
    for n, s in enumerate(seeds):
        for c in s.cells:
            if c in owner:
                problems.append(
                    Problem(
                        field=f"seeds[{n}].cells",
                        seed=n,
                        message=f"cell {list(c)} is also in seed {owner[c]}",
                    )
                )
            owner.setdefault(tuple(c), n)
    return owner, problems


def _extent_problems(
    all_cells: np.ndarray,
    owner: dict[tuple[int, ...], int],
    shape_cells: Iterable[Iterable[int]] | None,
) -> list[Problem]:
    """Seeds spanning more than MAX_SPAN, or not covering exactly ``shape_cells``."""
    problems: list[Problem] = []
    span = all_cells.max(axis=0) - all_cells.min(axis=0) + 1
    if span.max() > MAX_SPAN:
        problems.append(
            Problem(
                field="seeds",
                seed=None,
                message=f"the seeds span {int(span.max())} cells; at most {MAX_SPAN} along each axis",
            )
        )
        return problems
    if shape_cells is not None:
        want = {tuple(int(v) for v in c) for c in shape_cells}
        missing = sorted(want - set(owner))
        extra = sorted(set(owner) - want)
        if missing:
            problems.append(
                Problem(
                    field="seeds",
                    seed=None,
                    message=f"cells of the shape no seed covers: {[list(c) for c in missing[:10]]}",
                )
            )
        if extra:
            problems.append(
                Problem(
                    field="seeds",
                    seed=None,
                    message=f"seed cells outside the shape: {[list(c) for c in extra[:10]]}",
                )
            )
    return problems


def _support_problem(n: int, s: Seed, owner: dict[tuple[int, ...], int]) -> Problem | None:
    """Seed ``n``'s foot not on the floor or on the earlier seed named as its support."""
    foot = np.array(s.foot, dtype=np.int64)
    face = np.array(s.foot_face, dtype=np.int64)
    rest_on = tuple(int(v) for v in foot + face)
    if s.support == -1:
        if not (foot[2] == 0 and tuple(face) == (0, 0, -1)):
            return Problem(
                field=f"seeds[{n}].support",
                seed=n,
                message="support -1 means the floor, but the foot is not on it",
            )
    elif not (0 <= s.support < n) or owner.get(rest_on) != s.support:
        holder = owner.get(rest_on)
        if holder is None or holder >= n:
            msg = f"the foot rests on {list(rest_on)}, which is not a cell of an earlier seed"
        else:
            msg = f"the foot rests on seed {holder}, not on seed {s.support}"
        return Problem(field=f"seeds[{n}].support", seed=n, message=msg)
    return None


def _build_problems(
    type_name: str, seeds: Sequence[Seed], owner: dict[tuple[int, ...], int], all_cells: np.ndarray
) -> list[Problem]:
    """The first seed, in order, that is not supported or whose arrival cannot be used with
    the seeds before it in place."""
    index = CellIndex(all_cells)
    space = OpenSpace(all_cells)
    placed = np.zeros(len(all_cells), dtype=bool)
    placed_mask = 0
    for n, s in enumerate(seeds):
        unsupported = _support_problem(n, s, owner)
        if unsupported is not None:
            return [unsupported]
        foot = np.array(s.foot, dtype=np.int64)
        own = index.lookup(np.array(s.cells))
        arr = seed_arrivals(type_name, foot, s.foot_rot, s.config, own, index)
        if s.arrival not in arr.config:
            return [
                Problem(
                    field=f"seeds[{n}].arrival",
                    seed=n,
                    message=f"configuration {s.arrival} cannot arrive and fold into this "
                    "seed (head off any connector, or it hits itself)",
                )
            ]
        why = _arrival_problem(arr, arr.config.index(s.arrival), placed_mask, WayIn(space, placed))
        if why is not None:
            return [Problem(field=f"seeds[{n}].arrival", seed=n, message=why)]
        placed[own] = True
        placed_mask |= bits(own)
    return []


def _arrival_problem(arr: Arrivals, i: int, placed_mask: int, way_in: WayIn) -> str | None:
    """Why arrival ``i`` of ``arr`` cannot be used with the ``placed_mask`` cells in place
    (None: it can)."""
    if arr.blocked[i] & placed_mask:
        return "folding in from the arrival pose crosses earlier seeds"
    if arr.need[i] & placed_mask != arr.need[i]:
        return "the arrival pose's head rests on a cell not yet placed"
    if not way_in.reachable(arr.cells[i]):
        return "the arrival pose is sealed off from open space"
    return None


def with_arrivals(type_name: str, seeds: Sequence[Seed]) -> tuple[Seed, ...]:
    """``seeds`` (a buildable order) with each arrival that does not pass verify_seeds in this
    order (its head on a cell placed later, its fold crossing an earlier seed, or sealed off)
    replaced by the first usable arrival that does; the others kept. After a reorder
    (planner.recipes.build_order) the solver's arrivals were chosen for another order."""
    cells = np.array(sorted(c for s in seeds for c in s.cells), dtype=np.int64)
    index = CellIndex(cells)
    space = OpenSpace(cells)
    placed = np.zeros(len(cells), dtype=bool)
    placed_mask = 0
    out = []
    for s in seeds:
        own = index.lookup(np.array(s.cells))
        arr = seed_arrivals(type_name, np.array(s.foot), s.foot_rot, s.config, own, index)
        way_in = WayIn(space, placed)
        here = arr.config.index(s.arrival) if s.arrival in arr.config else None
        if here is None or _arrival_problem(arr, here, placed_mask, way_in) is not None:
            usable = (
                i
                for i in range(len(arr.config))
                if _arrival_problem(arr, i, placed_mask, way_in) is None
            )
            pick = next(usable, None)
            if pick is not None:
                s = dataclasses.replace(s, arrival=int(arr.config[pick]))
        out.append(s)
        placed[own] = True
        placed_mask |= bits(own)
    return tuple(out)
