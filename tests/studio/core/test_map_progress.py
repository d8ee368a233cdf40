"""The assembly job's progress while the build order's approach maps are searched."""

from __future__ import annotations


class _Ctx:
    def __init__(self) -> None:
        self.reports: list[tuple[float, str]] = []

    def progress(self, fraction: float, message: str = "", data=None) -> None:
        self.reports.append((fraction, message))


def test_map_progress_reports_a_fraction_and_the_time_left():
    from studio.core.job_kinds import MapProgress

    ctx = _Ctx()
    watch = MapProgress(4, ctx)  # type: ignore[arg-type]
    watch.searched(2.0)
    watch.searched(4.0)
    assert ctx.reports[0] == (
        0.25,
        "finding a build order: 1 approach maps searched in 2 s, about 6 s left",
    )
    assert ctx.reports[1][0] == 0.5 and ctx.reports[1][1].endswith("about 6 s left")
    for _ in range(4):
        watch.searched(1.0)
    assert ctx.reports[-1][0] == 1.0 and ctx.reports[-1][1].endswith("about 0 s left")
