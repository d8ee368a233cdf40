"""Metamodules waiting in a Wait(wake=True), for the worlds' event loops.

A sleeping metamodule has one pending decide event carrying a token; news of a seed (taken,
filled, or a request to make way into it) replaces it by an earlier one with a new token, and
the old event goes stale. Every world keeps one (planner.worlds.base.EventWorld.asleep).
"""

from __future__ import annotations

import itertools

from planner.control.messages import Left, MakeWay, Message, SeedFilled, SeedTaken


class Sleepers:
    """Tokens of the pending decide events of sleeping metamodules."""

    def __init__(self, seq: itertools.count) -> None:
        self.seq = seq
        """The world's event counter (tokens are drawn from it, as event numbers are)."""
        self.token: dict[int, int] = {}

    def sleep(self, i: int) -> int:
        """Metamodule ``i`` waits until its decide event or a seed's news: that event's token."""
        self.token[i] = next(self.seq)
        return self.token[i]

    def wake(self, j: int, msg: Message) -> int | None:
        """A message reached ``j``: the token of an earlier decide event to schedule when it
        is a seed's news for a sleeping metamodule, else None."""
        if j in self.token and isinstance(msg, (SeedTaken, SeedFilled, MakeWay, Left)):
            return self.sleep(j)
        return None

    def current(self, i: int, token: int | None) -> bool:
        """Whether a decide event is current (not one a wake-up replaced); a current token
        ends the sleep."""
        if token is None:
            return True
        if self.token.get(i) != token:
            return False
        del self.token[i]
        return True
