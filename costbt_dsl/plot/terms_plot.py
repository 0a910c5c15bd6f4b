"""``terms.png``: the per-term breakdown of each task's cost, one small plot per task.

The trace's ``terms`` are the normalized, **unweighted** H, R, E, T (each divided by its largest
value over the remaining tasks); this plot multiplies each by the weight of that tick, so the four
lines η·H, ρ·R, ξ·E, υ·T add up to C_i (drawn wide and grey behind them). The paper's Figs. 7 and 8 show the
same contributions.
"""

from __future__ import annotations

import math

from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from costbt_dsl.plot.markers import draw_choices, legend_handles
from costbt_dsl.plot.series import extend, step_times, time_limits
from costbt_dsl.plot.style import new_figure
from costbt_dsl.plot.trace_model import Trace

__all__ = ["TERM_LINES", "terms_figure"]

#: (term, weight name, label, colour) of each line.
TERM_LINES: tuple[tuple[str, str, str, str], ...] = (
    ("H", "eta", "η·H (near the worker)", "#d62728"),
    ("R", "rho", "ρ·R (far from the robot)", "#1f77b4"),
    ("E", "xi", "ξ·E (safe lift for the worker)", "#2ca02c"),
    ("T", "upsilon", "υ·T (slow for the robot)", "#9467bd"),
)


def terms_figure(trace: Trace) -> Figure:
    """One panel per task: the weighted terms and C_i over time; needs ``costs`` events."""
    tasks = list(trace.task_ids)
    cols = 2 if len(tasks) > 1 else 1
    rows = max(1, math.ceil(len(tasks) / cols))
    fig = new_figure(9.0, 1.0 + 2.3 * rows)
    axes = fig.subplots(rows, cols, sharex=True, sharey=True, squeeze=False)
    times = step_times(trace)
    grey = {t: "#888888" for t in tasks}
    from_plan = False
    for i, ax in enumerate(axes.flat):
        if i >= len(tasks):
            ax.set_visible(False)
            continue
        task = tasks[i]
        total = extend([c.costs.get(task, math.nan) for c in trace.costs])
        ax.plot(
            times, total, drawstyle="steps-post", color="black", linewidth=3.0, alpha=0.22, label="$C_i$ (their sum)"
        )
        for term, weight, label, color in TERM_LINES:
            values = extend(
                [
                    c.weights.get(weight, 0.0) * c.terms[term][task] if task in c.terms.get(term, {}) else math.nan
                    for c in trace.costs
                ]
            )
            ax.plot(times, values, drawstyle="steps-post", color=color, linewidth=1.6, label=label)
        from_plan = draw_choices(ax, trace, grey, labels=False)
        ax.set_title(task, loc="left", fontweight="bold")
        ax.grid(True, color="#e3e3e3", linewidth=0.6)
        ax.set_xlim(*time_limits(trace))
        if i % cols == 0:
            ax.set_ylabel("weight × normalized term")
        if i >= len(tasks) - cols:
            ax.set_xlabel("time (s)")
    ax0 = axes.flat[0]
    ax0.set_ylim(bottom=0.0)
    handles = [h for h in ax0.get_lines() if not str(h.get_label()).startswith("_")]
    styles: list[Line2D] = legend_handles(trace, from_plan)
    fig.legend(handles=[*handles, *styles], loc="outside lower center", ncols=4, frameon=False)
    fig.suptitle("Cost breakdown per task: weighted normalized terms (the trace's terms are unweighted)")
    return fig
