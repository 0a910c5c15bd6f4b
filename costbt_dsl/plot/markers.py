"""The moments cost plots mark: when the robot and the worker choose a task, when the worker is detected.

As in the paper's Figs. 4–8, 11 and 12: a dashed line where the robot (R) chooses its task, a
dotted one where the worker (H) does, a dash-dot line where the worker is detected.
"""

from __future__ import annotations

from dataclasses import dataclass

from matplotlib.axes import Axes
from matplotlib.lines import Line2D
from matplotlib.transforms import blended_transform_factory

from costbt_dsl.plot.style import DETECTION_STYLE, ROBOT_STYLE, WORKER_STYLE
from costbt_dsl.plot.trace_model import ROBOT, Trace

__all__ = ["Choice", "choices", "draw_choices", "legend_handles"]


@dataclass(frozen=True, slots=True)
class Choice:
    """An agent chose a task at ``time``; ``who`` is ``R`` (the robot) or ``H`` (a worker)."""

    time: float
    task: str
    who: str


def choices(trace: Trace) -> tuple[list[Choice], bool]:
    """The robot's and the workers' choices, and whether the robot's come from plan changes.

    The robot chooses a task when it starts it (``task`` event, phase ``start``); a trace without
    ``task`` events (dry-run) gives instead each change of the head of a cost-ordered node's plan.
    A worker chooses a task when they claim it.
    """
    out: list[Choice] = []
    from_plan = not trace.tasks
    if from_plan:
        head: dict[str, str | None] = {}
        for p in trace.plans:
            first = p.order[0] if p.order else None
            if first is not None and head.get(p.path) != first:
                out.append(Choice(p.time, first, "R"))
            head[p.path] = first
    else:
        out.extend(Choice(e.time, e.task, "R") for e in trace.tasks if e.agent == ROBOT and e.phase == "start")
    out.extend(Choice(e.time, e.task, "H") for e in trace.task_events() if e.agent != ROBOT and e.phase == "claim")
    out.sort(key=lambda c: (c.time, c.who, c.task))
    return out, from_plan


def draw_choices(ax: Axes, trace: Trace, colors: dict[str, str], labels: bool = True) -> bool:
    """Draw the choice and detection lines on ``ax``; labels (``R gear2``) above the axes when asked.

    Returns whether the robot's choices came from plan changes (see :func:`choices`).
    """
    found, from_plan = choices(trace)
    marks: list[tuple[float, str, str]] = []
    for c in found:
        style = ROBOT_STYLE if c.who == "R" else WORKER_STYLE
        color = colors.get(c.task, "#444444")
        ax.axvline(c.time, color=color, **style)  # type: ignore[arg-type]
        marks.append((c.time, f"{c.who} {c.task}", color))
    for t in trace.detections():
        ax.axvline(t, **DETECTION_STYLE)  # type: ignore[arg-type]
        marks.append((t, "detected", str(DETECTION_STYLE["color"])))
    if labels:
        _label_marks(ax, sorted(marks), max(trace.end_time, 1e-9) * 0.012)
    return from_plan


def _label_marks(ax: Axes, marks: list[tuple[float, str, str]], tolerance: float) -> None:
    """One rotated label above the axes per group of marks closer than ``tolerance`` in time."""
    where = blended_transform_factory(ax.transData, ax.transAxes)
    groups: list[list[tuple[float, str, str]]] = []
    for m in marks:
        if groups and m[0] - groups[-1][0][0] <= tolerance:
            groups[-1].append(m)
        else:
            groups.append([m])
    for g in groups:
        colors = {m[2] for m in g}
        color = g[0][2] if len(colors) == 1 else "#333333"
        text = ", ".join(dict.fromkeys(m[1] for m in g))
        ax.text(g[0][0], 1.01, text, transform=where, rotation=90, ha="center", va="bottom", fontsize=7.5, color=color)


def legend_handles(trace: Trace, from_plan: bool) -> list[Line2D]:
    """Legend entries for the line styles :func:`draw_choices` used."""
    found, _ = choices(trace)
    out: list[Line2D] = []
    if any(c.who == "R" for c in found):
        text = "R: robot's next task (plan)" if from_plan else "R: robot starts a task"
        out.append(Line2D([], [], color="#444444", label=text, **ROBOT_STYLE))  # type: ignore[arg-type]
    if any(c.who == "H" for c in found):
        out.append(Line2D([], [], color="#444444", label="H: worker claims a task", **WORKER_STYLE))  # type: ignore[arg-type]
    if trace.detections():
        out.append(Line2D([], [], label="worker detected", **DETECTION_STYLE))  # type: ignore[arg-type]
    return out
