"""A taker backs off (docs/assembly.md, "A taker backs off"): how long its fold into its taken
seed has been blocked, and the poses it gave a seed up from."""

from __future__ import annotations

from planner.control.messages import Move, Wait
from planner.control.params import ControllerParams
from planner.control.strategy import Strategy


class FoldWatch:
    """One taker's watch on its blocked fold."""

    def __init__(self, params: ControllerParams, strategy: Strategy) -> None:
        self.params, self.strategy = params, strategy
        self.since: float | None = None
        """Since when its fold into its taken seed has been blocked (s)."""
        self.gave_up: set[tuple] = set()
        """(seed, pose and configuration) it gave a seed up from: it does not take the seed
        there again."""

    def too_long(self, fold: Move | Wait, now: float) -> bool:
        """Whether the fold it just tried (a Wait: blocked) has been blocked for
        ControllerParams.fold_blocked_s: then it gives the seed up (ours only: the paper's
        takers wait). One of those in the way can stand where no step takes it out of the
        fold's cells but through the taker's (bench -> sofa seed 41)."""
        if isinstance(fold, Move):
            self.since = None
            return False
        if self.since is None:
            self.since = now
        limit = self.params.fold_blocked_s
        if self.strategy.backs_off and limit is not None and now - self.since > limit:
            self.since = None
            return True
        return False
