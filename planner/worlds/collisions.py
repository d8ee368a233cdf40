"""How Table I counts collisions, the same way in every mode (docs/assembly.md, "Counting
collisions").

The world records a bump each time a starting transition's cloud meets a cell another
metamodule holds or sweeps, and stops that transition; the mover then retries, often the same
move into the same neighbour, bump after bump. The paper counts collisions between
metamodules: two metamodules whose clouds overlap in time are one collision of that pair, however
many retries it took them to get apart. So a run's collisions are the pairs of metamodules that
bumped at least once (with 4 metamodules, at most 6: the paper's Table I has at most 5).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any


def colliding_pairs(log: Iterable[Mapping[str, Any]]) -> list[tuple[int, int]]:
    """The pairs (lower id first, sorted) of metamodules that bumped into each other, from a
    world's ``collision_log`` (entries with ``metamodules``: [mover, the one it met])."""
    pairs: set[tuple[int, int]] = set()
    for entry in log:
        ids: Sequence[int] = entry["metamodules"]
        if len(ids) != 2 or ids[0] == ids[1]:
            raise ValueError(f"a collision is between two metamodules, got {list(ids)}")
        a, b = sorted(int(i) for i in ids)
        pairs.add((a, b))
    return sorted(pairs)


def pair_collisions(log: Iterable[Mapping[str, Any]]) -> int:
    """Table I's collision count: the number of pairs that collided (colliding_pairs)."""
    return len(colliding_pairs(log))


__all__ = ["colliding_pairs", "pair_collisions"]
