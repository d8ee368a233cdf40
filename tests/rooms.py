"""Shapes the tests share: a row of cube stools (Table I's goal), a small room of furniture."""

from __future__ import annotations


def stool_row(n_stools: int) -> list[tuple[int, int, int]]:
    """Cube stools (Table I's goal, 4 x 2 x 2 cells) in a row along x, 4 cells apart."""
    return [
        (cx * 8 + i, j, k)
        for cx in range(n_stools)
        for i in range(4)
        for j in range(2)
        for k in range(2)
    ]
