"""The player runs one loop at a time: a stale loop exits at its next tick."""

from __future__ import annotations

import threading
import time
from collections import Counter

from studio.playback.player import Player

FPS = 100.0


def _counting_player() -> tuple[Player, Counter[int]]:
    """A player whose ticks count, per loop thread, how often they ran."""
    ticks: Counter[int] = Counter()

    def new_loop():
        def tick(_dt: float) -> bool:
            ticks[threading.get_ident()] += 1
            return True

        return tick

    return Player(new_loop, FPS), ticks


def _ticking_threads(ticks: Counter[int], seconds: float) -> Counter[int]:
    """The ticks of each thread during the next ``seconds``."""
    before = Counter(ticks)
    time.sleep(seconds)
    return Counter({k: v - before[k] for k, v in ticks.items() if v > before[k]})


def test_stop_play_stop_play_leaves_one_loop():
    player, ticks = _counting_player()
    try:
        for _ in range(3):
            player.start()
            player.stop()
        player.start()
        player.stop()
        player.start()
        assert player.playing
        window = _ticking_threads(ticks, 0.3)
        assert len(window) == 1 and player.live_loops == 1
        # one loop's ticks: about FPS a second, not two loops' 2 FPS
        assert sum(window.values()) <= 1.5 * FPS * 0.3
    finally:
        player.stop()
    assert player.live_loops == 0 and not player.playing


def test_pause_play_quickly_leaves_one_loop():
    """Pause does not wait for the loop: the loop asleep when Play comes again is stale and
    exits at its next tick instead of playing on beside the new one."""
    player, ticks = _counting_player()
    try:
        for _ in range(5):
            player.start()
            player.pause()
        player.start()
        time.sleep(0.1)  # every stale loop reaches its next tick
        window = _ticking_threads(ticks, 0.3)
        assert len(window) == 1 and player.live_loops == 1
        assert player.generation == 6  # each Play started a loop of its own
    finally:
        player.stop()
    assert player.live_loops == 0


def test_a_loop_busy_in_its_tick_exits_after_it():
    """A stop that gives up waiting leaves the loop in its tick; the next Play's loop runs, the
    old one exits when its tick returns, without another tick."""
    release = threading.Event()
    ticks: Counter[int] = Counter()
    first = [True]

    def new_loop():
        slow = first[0]
        first[0] = False

        def tick(_dt: float) -> bool:
            ticks[threading.get_ident()] += 1
            if slow:
                release.wait(5)
            return True

        return tick

    player = Player(new_loop, FPS)
    try:
        player.start()
        time.sleep(0.05)
        player.stop(timeout_s=0.05)
        assert player.live_loops == 1  # still in its tick
        player.start()
        time.sleep(0.1)
        assert player.live_loops == 2
        release.set()
        time.sleep(0.1)
        assert player.live_loops == 1
        slow_thread = min(ticks, key=lambda k: ticks[k])
        assert ticks[slow_thread] == 1 and len(ticks) == 2
    finally:
        release.set()
        player.stop()


def test_play_while_playing_starts_no_second_loop():
    player, ticks = _counting_player()
    try:
        assert player.start()
        generation = player.generation
        assert not player.start()
        assert player.generation == generation and player.live_loops == 1
        assert len(_ticking_threads(ticks, 0.1)) == 1
    finally:
        player.stop()


def test_the_end_of_a_run_stops_and_play_starts_again():
    n = [0]

    def new_loop():
        def tick(_dt: float) -> bool:
            n[0] += 1
            return n[0] % 5 != 0  # the run ends at every fifth tick

        return tick

    player = Player(new_loop, FPS)
    for run in (1, 2):
        assert player.start()
        deadline = time.monotonic() + 5
        while player.live_loops and time.monotonic() < deadline:
            time.sleep(0.01)
        assert not player.playing and player.live_loops == 0 and n[0] == 5 * run
