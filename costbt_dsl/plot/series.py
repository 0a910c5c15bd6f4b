"""Cost samples as step series: each evaluation's value holds until the next one (and one period after the last)."""

from __future__ import annotations

from collections.abc import Sequence

from costbt_dsl.plot.trace_model import Trace

__all__ = ["extend", "step_times", "time_limits"]


def step_times(trace: Trace) -> list[float]:
    """The times of the ``costs`` events plus one more, a period after the last, where the last step ends."""
    times = [c.time for c in trace.costs]
    if not times:
        return []
    period = times[-1] - times[-2] if len(times) > 1 else 1.0
    return [*times, max(times[-1] + (period if period > 0 else 1.0), trace.end_time)]


def extend(values: Sequence[float]) -> list[float]:
    """``values`` with the last repeated, to pair with :func:`step_times`."""
    return [*values, values[-1]] if values else []


def time_limits(trace: Trace) -> tuple[float, float]:
    """The x range of a time plot: a small margin before 0 (so a line at 0 shows) to the end of the run."""
    times = step_times(trace)
    end = max(trace.end_time, times[-1] if times else 0.0, 1e-9)
    return (-0.01 * end, end)
