"""A tqdm bar over the approach maps a command searches (a cold cache), with its estimate."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator


@contextlib.contextmanager
def map_bar(seeds: int, desc: str = "approach maps") -> Iterator[None]:
    """While inside, one tick per approach map searched, out of about one per seed (a reorder
    or another cover searches more: the bar then grows its total). Nothing is drawn when every
    map comes from the cache."""
    from tqdm import tqdm

    from planner.navigation.seeds import watch_map_searches

    bar = None

    def tick(seconds: float) -> None:
        nonlocal bar
        if bar is None:
            bar = tqdm(total=max(seeds, 1), desc=desc, file=sys.stderr, leave=False)
        if bar.n >= bar.total:
            bar.total = bar.n + 1
        bar.update(1)

    try:
        with watch_map_searches(tick):
            yield
    finally:
        if bar is not None:
            bar.close()
