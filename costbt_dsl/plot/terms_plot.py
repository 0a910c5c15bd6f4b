"""``terms.png``: the per-term breakdown of each task's cost, one small plot per task.

The trace's ``terms`` are the normalized, **unweighted** H, R, E, T (each divided by its largest
value over the remaining tasks); this plot multiplies each by the weight of that tick, so the four
lines η·H, ρ·R, ξ·E, υ·T add up to C_i (drawn wide and grey behind them). The paper's Figs. 7 and 8 show the
same contributions. Past :data:`~costbt_dsl.plot.heatmap.MAX_TASK_PANELS` tasks a panel per task is
unreadable (and took minutes to lay out): the figure has instead one heat map per weighted term,
a row per task.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from costbt_dsl.plot.heatmap import MAX_TASK_PANELS, draw_heatmap
from costbt_dsl.plot.markers import draw_choices, legend_handles
from costbt_dsl.plot.series import extend, step_times, time_limits
from costbt_dsl.plot.style import new_figure
from costbt_dsl.plot.trace_model import CostSample, Trace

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
    if len(tasks) > MAX_TASK_PANELS:
        return _terms_heatmaps(trace, tasks)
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


def _weighted(term: str, weight: str) -> Callable[[CostSample, str], float]:
    def value(c: CostSample, task: str) -> float:
        values = c.terms.get(term, {})
        return c.weights.get(weight, 0.0) * values[task] if task in values else math.nan

    return value


def _terms_heatmaps(trace: Trace, tasks: list[str]) -> Figure:
    """:func:`terms_figure` for many tasks: a heat map per weighted term, a row per task, one colour scale."""
    fig = new_figure(11.0, 8.0)
    axes = fig.subplots(2, 2, sharex=True, sharey=True, squeeze=False)
    meshes = [
        draw_heatmap(ax, trace, tasks, _weighted(term, weight), label)
        for ax, (term, weight, label, _color) in zip(axes.flat, TERM_LINES, strict=True)
    ]
    values: list[np.ndarray] = [np.ma.asarray(m.get_array()).compressed() for m in meshes]
    top = max((float(v.max()) for v in values if v.size), default=1.0)
    for m in meshes:
        m.set_clim(0.0, top if top > 0 else 1.0)
    for ax in axes[-1]:
        ax.set_xlabel("time (s)")
    fig.colorbar(meshes[0], ax=axes, label="weight × normalized term (blank: done)")
    handles = [h for h in axes.flat[0].get_lines() if not str(h.get_label()).startswith("_")]
    if handles:
        fig.legend(handles=handles, loc="outside lower center", ncols=3, frameon=False)
    fig.suptitle(f"Cost breakdown of {len(tasks)} tasks: weighted normalized terms (the trace's terms are unweighted)")
    return fig
