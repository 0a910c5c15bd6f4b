"""Plots of a run trace: costs over time, per-term breakdown, task timeline, top view of the cell.

:func:`write_plots` (in :mod:`costbt_dsl.plot.write`, re-exported here) is what ``costbt plot`` and
``costbt run --plots DIR`` call; :mod:`.trace_model` reads a trace into typed events. matplotlib is
imported only when a plot is made.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from costbt_dsl.plot.write import write_plots

__all__ = ["write_plots"]


def __getattr__(name: str) -> Any:
    """``write_plots`` on first use, so that reading traces does not import matplotlib."""
    if name == "write_plots":
        from costbt_dsl.plot.write import write_plots

        return write_plots
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
