"""Cost plots for runs with many tasks: one heat map row per task instead of a line (or a panel) per task.

Past :data:`MAX_TASK_LINES` tasks, ``costs.png`` draws C_i as a heat map (tasks × time) and past
:data:`MAX_TASK_PANELS` tasks ``terms.png`` draws four heat maps, one per weighted term, instead of
one panel per task. The figure's size and the number of artists stay fixed whatever the task count,
so drawing is linear in the trace's size (a 200-task trace took minutes with a shared-axis panel
per task) and the picture stays readable: a row per task, the cost as colour, a blank cell where a
task has no cost (done, or not yet known).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.collections import QuadMesh

from costbt_dsl.plot.markers import choices
from costbt_dsl.plot.series import step_times, time_limits
from costbt_dsl.plot.style import DETECTION_STYLE
from costbt_dsl.plot.trace_model import CostSample, Trace

__all__ = ["MAX_TASK_LINES", "MAX_TASK_PANELS", "draw_heatmap"]

#: Up to this many tasks, ``costs.png`` draws a line per task (with a legend entry each).
MAX_TASK_LINES = 20
#: Up to this many tasks, ``terms.png`` draws a panel per task.
MAX_TASK_PANELS = 12
#: At most this many task names label the heat map's rows (every k-th row beyond).
_MAX_ROW_LABELS = 40


def draw_heatmap(
    ax: Axes, trace: Trace, tasks: Sequence[str], value: Callable[[CostSample, str], float], title: str
) -> QuadMesh:
    """Draw ``value(sample, task)`` of every cost sample as a heat map on ``ax``: a row per task, time across.

    Each sample's value holds until the next sample (as the step lines of the small plots do). The
    robot's choices are marked ▼ (its task's row, at the time), a worker's claims ▲, the worker's
    detection by the dash-dot line.
    """
    times = step_times(trace)
    grid = np.full((len(tasks), len(trace.costs)), np.nan)
    for j, sample in enumerate(trace.costs):
        for i, task in enumerate(tasks):
            v = value(sample, task)
            if not math.isnan(v):
                grid[i, j] = v
    mesh = ax.pcolormesh(times, np.arange(len(tasks) + 1) - 0.5, np.ma.masked_invalid(grid), cmap="viridis")
    row = {t: i for i, t in enumerate(tasks)}
    found, _ = choices(trace)
    for who, marker in (("R", "v"), ("H", "^")):
        marked = [(c.time, row[c.task]) for c in found if c.who == who and c.task in row]
        if marked:
            xs, ys = zip(*marked, strict=True)
            label = "R: robot starts/plans a task" if who == "R" else "H: worker claims a task"
            ax.plot(
                xs,
                ys,
                marker=marker,
                markersize=4,
                color="white",
                markeredgecolor="black",
                linestyle="none",
                label=label,
            )
    for t in trace.detections():
        ax.axvline(t, **DETECTION_STYLE)  # type: ignore[arg-type]
    step = max(1, math.ceil(len(tasks) / _MAX_ROW_LABELS))
    ax.set_yticks(range(0, len(tasks), step), [tasks[i] for i in range(0, len(tasks), step)], fontsize=7)
    ax.set_ylim(len(tasks) - 0.5, -0.5)
    ax.set_xlim(*time_limits(trace))
    ax.set_title(title, loc="left", fontweight="bold")
    return mesh
