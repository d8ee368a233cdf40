"""Several pieces of furniture built at once: one recipe per piece joined into a room's recipe
whose seeds keep their piece (Recipe.groups), and each metamodule's home piece."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from planner.control.roles import Plan, Role
from planner.navigation.moves import MetamoduleState
from planner.recipes.solver import Recipe


def translated(recipe: Recipe, offset: Sequence[int]) -> Recipe:
    """``recipe`` moved by ``offset`` (i, j, k) cells: the same seeds, configurations and
    orientations, in other cells."""
    d = tuple(int(v) for v in offset)

    def move(c: tuple[int, int, int]) -> tuple[int, int, int]:
        return (c[0] + d[0], c[1] + d[1], c[2] + d[2])

    seeds = tuple(
        dataclasses.replace(
            s, cells=(move(s.cells[0]), move(s.cells[1]), move(s.cells[2]), move(s.cells[3]))
        )
        for s in recipe.seeds
    )
    return dataclasses.replace(recipe, seeds=seeds)


def joined(recipes: Sequence[Recipe], name: str = "room") -> Recipe:
    """One recipe of every piece's seeds, piece after piece, each piece in its own order
    (``groups``: the piece of each seed). The pieces' recipes must share a type."""
    if not recipes:
        raise ValueError("a room needs at least one piece")
    types = {r.type_name for r in recipes}
    if len(types) != 1:
        raise ValueError(f"the pieces of a room must share a metamodule type, got {sorted(types)}")
    seeds, groups, offset = [], [], 0
    for g, r in enumerate(recipes):
        for s in r.seeds:
            support = s.support + offset if s.support >= 0 else -1
            seeds.append(dataclasses.replace(s, order=s.order + offset, support=support))
            groups.append(g)
        offset += len(r.seeds)
    return Recipe(
        name=name,
        type_name=recipes[0].type_name,
        pitch_m=recipes[0].pitch_m,
        seeds=tuple(seeds),
        solve_time_s=sum(r.solve_time_s for r in recipes),
        groups=tuple(groups),
    )


def home_pieces(recipes: Sequence[Recipe], starts: Sequence[MetamoduleState]) -> list[int | None]:
    """Each start's home piece: every piece gets its seeds' count of starts, so that the sum
    of the squared distances from the starts to their pieces' middles is least (an assignment
    problem; the rest, spares, get None). A metamodule builds its home piece first, so that
    the pieces go up at the same time. The least sum of squares, not a greedy choice piece by
    piece, which in a long room leaves the pieces served last the starts far away, and the
    room waits for those walks."""
    from scipy.optimize import linear_sum_assignment

    feet = np.array([s.cell for s in starts], dtype=float).reshape(-1, 3)
    middles = np.array([np.mean([c for s in r.seeds for c in s.cells], axis=0) for r in recipes])
    piece_of_column = np.repeat(np.arange(len(recipes)), [len(r.seeds) for r in recipes])
    if len(piece_of_column) > len(starts):
        raise ValueError(f"{len(piece_of_column)} seeds, only {len(starts)} starts")
    cost = ((feet[:, None, :] - middles[piece_of_column][None, :, :]) ** 2).sum(axis=2)
    rows, cols = linear_sum_assignment(cost)
    home: list[int | None] = [None] * len(starts)
    for i, c in zip(rows.tolist(), cols.tolist(), strict=True):
        home[i] = int(piece_of_column[c])
    return home


def room_plan(recipes: Sequence[Recipe], starts: Sequence[MetamoduleState]) -> Plan:
    """The roles of a room's assembly: a home piece for each metamodule (spares none), and its
    place in the piece's queue, nearest the piece first."""
    homes = home_pieces(recipes, starts)
    queue = [0] * len(starts)
    for g, r in enumerate(recipes):
        middle = np.mean([c for s in r.seeds for c in s.cells], axis=0)
        mine = [i for i, h in enumerate(homes) if h == g]
        d = [float(np.linalg.norm(np.asarray(starts[i].cell, dtype=float) - middle)) for i in mine]
        for place, k in enumerate(np.argsort(d, kind="stable").tolist()):
            queue[mine[k]] = place
    return Plan(roles=tuple(Role(home=h, queue=q) for h, q in zip(homes, queue, strict=True)))


__all__ = ["home_pieces", "joined", "room_plan", "translated"]
