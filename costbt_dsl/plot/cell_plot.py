"""``cell.png``: a top view (x, y) of the cell: the tasks' objects, the box, both agents' paths.

Task positions come from the document when it is given, else from where an agent first picked
each object up (``agent`` events; marked "from the trace"). The box is where agents put objects
down. Each path starts at a circle and ends at a square. Tasks at the same (x, y) (levels of
one shelf) are drawn side by side with one label listing them and their heights.
"""

from __future__ import annotations

from collections.abc import Mapping

from matplotlib.figure import Figure
from matplotlib.transforms import offset_copy

from costbt_dsl.plot.style import agent_color, agent_label, new_figure, task_colors
from costbt_dsl.plot.trace_model import ROBOT, Trace

__all__ = ["cell_figure", "has_cell_data"]

Position = tuple[float, float, float]


def has_cell_data(trace: Trace, task_positions: Mapping[str, Position] | None) -> bool:
    """Whether there is anything to draw: a path or a task position."""
    return bool(trace.paths() or task_positions or trace.task_positions())


def cell_figure(trace: Trace, task_positions: Mapping[str, Position] | None = None) -> Figure:
    """The top view; ``task_positions`` (task id → position) from the document, if known."""
    inferred = not task_positions
    positions = dict(task_positions) if task_positions else trace.task_positions()
    colors = task_colors(list(dict.fromkeys([*trace.task_ids, *positions])))
    paths = trace.paths()
    workers = [a for a in trace.agent_ids() if a != ROBOT]
    fig = new_figure(7.6, 6.0)
    ax = fig.add_subplot()
    spots: dict[tuple[float, float], list[str]] = {}
    for task, (x, y, _z) in positions.items():
        spots.setdefault((round(x, 2), round(y, 2)), []).append(task)
    for tasks_here in spots.values():
        # tasks stacked at one (x, y) (a shelf's levels): markers side by side, one label listing them
        for i, task in enumerate(tasks_here):
            x, y, _z = positions[task]
            shift = offset_copy(ax.transData, fig=fig, x=(i - (len(tasks_here) - 1) / 2) * 13, units="points")
            ax.plot(
                [x],
                [y],
                marker="s",
                markersize=11,
                color=colors[task],
                markeredgecolor="black",
                linestyle="none",
                transform=shift,
            )
        x, y, _z = positions[tasks_here[0]]
        text = "\n".join(t if inferred else f"{t} z={positions[t][2]:.2f} m" for t in tasks_here)
        ax.annotate(
            text,
            (x, y),
            xytext=(8 + 6.5 * (len(tasks_here) - 1), 6),
            textcoords="offset points",
            fontsize=8.5,
            color="#222222",
        )
    drops = sorted({(round(p[0], 2), round(p[1], 2)) for p in trace.drop_positions()})
    for i, (x, y) in enumerate(drops):
        ax.plot(
            [x],
            [y],
            marker="*",
            markersize=16,
            color="#999999",
            linestyle="none",
            zorder=1,
            label="box" if i == 0 else None,
        )
    for agent, points in paths.items():
        color = agent_color(agent, workers)
        name = agent_label(agent)
        xs = [p[1][0] for p in points]
        ys = [p[1][1] for p in points]
        style = "-" if agent == ROBOT else "--"
        ax.plot(xs, ys, style, color=color, linewidth=1.8, alpha=0.85, label=f"{name} path")
        ax.plot(xs[:1], ys[:1], marker="o", markersize=8, color=color, linestyle="none")
        ax.plot(xs[-1:], ys[-1:], marker="s", markersize=7, color=color, markerfacecolor="white", linestyle="none")
    ax.plot([], [], marker="o", color="#555555", linestyle="none", label="path start")
    ax.plot([], [], marker="s", color="#555555", markerfacecolor="white", linestyle="none", label="path end")
    ax.plot([], [], marker="s", color="#bbbbbb", markeredgecolor="black", linestyle="none", label="task object")
    ax.set_aspect("equal", adjustable="datalim")
    ax.margins(0.15)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True, color="#e3e3e3", linewidth=0.6)
    where = " (task positions from the trace)" if inferred and positions else ""
    ax.set_title(f"Top view of the cell{where}")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return fig
