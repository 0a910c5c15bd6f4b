"""``timeline.png``: who did which task when (the paper's Figs. 6 and 13), as a Gantt chart.

One row per agent (the robot on top); a bar from the start of a task (its claim when there is no
start event) to its end, in the task's colour: solid when done, hatched and faded when abandoned,
hatched when still running at the end of the trace. Work that overlaps in time on one agent
(a worker who claimed two tasks) is drawn in lanes side by side within the agent's row. A small triangle marks a
claim made before the work started; the dash-dot line marks the worker's detection.
"""

from __future__ import annotations

from collections.abc import Sequence

from matplotlib.figure import Figure
from matplotlib.patches import Patch

from costbt_dsl.plot.style import DETECTION_STYLE, agent_label, new_figure, task_colors
from costbt_dsl.plot.trace_model import Trace, WorkInterval

__all__ = ["timeline_figure"]


def _lanes(intervals: Sequence[WorkInterval], end_time: float) -> list[tuple[int, int]]:
    """For each interval, its lane within its agent's row and that row's lane count (overlaps side by side)."""
    lane_ends: dict[str, list[float]] = {}
    lane_of: list[int] = []
    for w in intervals:  # sorted by start
        ends = lane_ends.setdefault(w.agent, [])
        end = w.end if w.end is not None else end_time
        free = next((i for i, e in enumerate(ends) if e <= w.start), None)
        if free is None:
            ends.append(end)
            free = len(ends) - 1
        else:
            ends[free] = end
        lane_of.append(free)
    return [(lane, len(lane_ends[w.agent])) for w, lane in zip(intervals, lane_of, strict=True)]


def timeline_figure(trace: Trace) -> Figure:
    """The Gantt chart of the run; works from ``task`` events or, without them, from the blackboard."""
    intervals = trace.intervals()
    agents = trace.agent_ids()
    colors = task_colors(list(trace.task_ids) or sorted({w.task for w in intervals}))
    fig = new_figure(9.0, 1.6 + 0.75 * len(agents))
    ax = fig.add_subplot()
    end_time = max([trace.end_time, *[w.end for w in intervals if w.end is not None]], default=0.0)
    rows = {a: i for i, a in enumerate(agents)}
    lanes = _lanes(intervals, end_time)
    for w, (lane, count) in zip(intervals, lanes, strict=True):
        height = 0.6 / count
        y = rows[w.agent] - 0.3 + height * (lane + 0.5)
        end = w.end if w.end is not None else end_time
        color = colors.get(w.task, "#888888")
        faded = w.outcome != "done"
        ax.barh(
            y,
            max(end - w.start, end_time * 0.004),
            left=w.start,
            height=height * 0.92,
            color=color,
            alpha=0.45 if faded else 0.95,
            hatch="///" if faded else None,
            edgecolor="black" if not faded else color,
            linewidth=0.6,
        )
        suffix = {"abandon": " (abandoned)", "running": " …"}.get(w.outcome, "")
        ax.text((w.start + end) / 2, y, w.task + suffix, ha="center", va="center", fontsize=8.5, clip_on=True)
        if w.claimed is not None and w.claimed < w.start:
            ax.plot([w.claimed], [y - height * 0.6], marker="v", color=color, markersize=6, linestyle="none")
    for t in trace.detections():
        ax.axvline(t, **DETECTION_STYLE)  # type: ignore[arg-type]
    ax.set_yticks(range(len(agents)), [agent_label(a) for a in agents])
    ax.set_ylim(len(agents) - 0.5, -0.5)
    span = max(end_time, 1e-9)
    ax.set_xlim(-0.01 * span, 1.02 * span)
    if not trace.tasks:
        for a in agents:
            if not any(w.agent == a for w in intervals):
                ax.text(
                    0.5 * span,
                    rows[a],
                    "no 'task' events in this trace",
                    ha="center",
                    va="center",
                    fontsize=8.5,
                    color="#777777",
                    style="italic",
                )
    ax.set_xlabel("time (s)")
    ax.grid(True, axis="x", color="#e3e3e3", linewidth=0.6)
    ax.set_axisbelow(True)
    ax.set_title("Who did which task when")
    handles = [
        Patch(facecolor="#aaaaaa", edgecolor="black", label="done"),
        Patch(facecolor="#aaaaaa", alpha=0.45, hatch="///", label="abandoned / running"),
    ]
    if any(w.claimed is not None and w.claimed < w.start for w in intervals):
        handles.append(
            ax.plot([], [], marker="v", color="#555555", linestyle="none", label="claimed (before start)")[0]  # type: ignore[arg-type]
        )
    if trace.detections():
        handles.append(ax.plot([], [], label="worker detected", **DETECTION_STYLE)[0])  # type: ignore[arg-type]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return fig
