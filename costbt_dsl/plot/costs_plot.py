"""``costs.png``: each task's cost C_i over time, with the agents' choices and the detection marked.

The paper's Figs. 4–8, 11 and 12. A task's line ends when the task is done (done tasks get no cost).
Past :data:`~costbt_dsl.plot.heatmap.MAX_TASK_LINES` tasks the lines (and their legend) would be
unreadable and slow to lay out: C_i is drawn as a heat map instead, one row per task.
"""

from __future__ import annotations

import math

from matplotlib.figure import Figure

from costbt_dsl.plot.heatmap import MAX_TASK_LINES, draw_heatmap
from costbt_dsl.plot.markers import draw_choices, legend_handles
from costbt_dsl.plot.series import extend, step_times, time_limits
from costbt_dsl.plot.style import new_figure, task_colors
from costbt_dsl.plot.trace_model import Trace

__all__ = ["costs_figure", "weights_caption"]


def weights_caption(trace: Trace) -> str:
    """The weight settings of the run, in order, e.g. ``ρ=1 → η=0.51 ρ=0.49 ξ=0.6``."""
    names = (("eta", "η"), ("rho", "ρ"), ("xi", "ξ"), ("upsilon", "υ"))
    seen: list[str] = []
    for c in trace.costs:
        text = " ".join(f"{sym}={c.weights[k]:g}" for k, sym in names if c.weights.get(k, 0.0) != 0.0) or "all 0"
        if not seen or seen[-1] != text:
            seen.append(text)
    return " → ".join(seen)


def costs_figure(trace: Trace) -> Figure:
    """C_i of every task over time (steps at each evaluation); needs ``costs`` events."""
    tasks = list(trace.task_ids)
    if len(tasks) > MAX_TASK_LINES:
        return _costs_heatmap(trace, tasks)
    colors = task_colors(tasks)
    fig = new_figure(9.0, 4.6)
    ax = fig.add_subplot()
    times = step_times(trace)
    for task in tasks:
        values = extend([c.costs.get(task, math.nan) for c in trace.costs])
        ax.plot(times, values, drawstyle="steps-post", color=colors[task], linewidth=2.0, label=task)
    from_plan = draw_choices(ax, trace, colors)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("cost $C_i$ = η·H + ρ·R + ξ·E + υ·T")
    fig.suptitle(f"Task costs over time ({trace.tree or 'tree'}; weights {weights_caption(trace)})")
    ax.grid(True, color="#dddddd", linewidth=0.6)
    ax.set_xlim(*time_limits(trace))
    ax.set_ylim(bottom=0.0)
    task_legend = ax.legend(title="task", loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    ax.add_artist(task_legend)
    handles = legend_handles(trace, from_plan)
    if handles:
        ax.legend(handles=handles, loc="lower left", bbox_to_anchor=(1.01, 0.0), borderaxespad=0.0)
    return fig


def _costs_heatmap(trace: Trace, tasks: list[str]) -> Figure:
    """:func:`costs_figure` for many tasks: C_i as a heat map, a row per task."""
    fig = new_figure(9.0, 6.0)
    ax = fig.add_subplot()
    mesh = draw_heatmap(ax, trace, tasks, lambda c, task: c.costs.get(task, math.nan), f"{len(tasks)} tasks")
    fig.colorbar(mesh, ax=ax, label="cost $C_i$ = η·H + ρ·R + ξ·E + υ·T (blank: done)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("task")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.12), ncols=3, frameon=False)
    fig.suptitle(f"Task costs over time ({trace.tree or 'tree'}; weights {weights_caption(trace)})")
    return fig
