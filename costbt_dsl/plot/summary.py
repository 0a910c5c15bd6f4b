"""The text summary ``costbt plot`` prints: per task who did it, start and done; makespan; per agent travel and idle."""

from __future__ import annotations

import math

from costbt_dsl.plot.style import agent_label
from costbt_dsl.plot.trace_model import Trace
from costbt_dsl.sweep.metrics import RunMetrics

__all__ = ["summary_json", "summary_table"]


def _fmt(value: float | None, unit: str = "") -> str:
    return "-" if value is None else f"{value:.2f}{unit}"


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    widths = [max(len(r[i]) for r in [header, *rows]) for i in range(len(header))]
    line = "  ".join(h.ljust(w) for h, w in zip(header, widths, strict=True)).rstrip()
    out = [line, "  ".join("-" * w for w in widths)]
    out.extend("  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in rows)
    return out


def summary_table(trace: Trace, metrics: RunMetrics) -> str:
    """A plain-text report of the run (ends with a newline)."""
    rows: list[list[str]] = []
    seen: set[str] = set()
    for w in metrics.intervals:
        seen.add(w.task)
        outcome = {"done": "done", "abandon": "abandoned", "running": "running"}[w.outcome]
        rows.append([w.task, agent_label(w.agent), _fmt(w.start), _fmt(w.end), outcome])
    missing = "not done" if trace.tasks else "unknown"
    rows.extend([t, "-", "-", "-", missing] for t in trace.task_ids if t not in seen)
    lines = [f"trace {trace.path}: tree '{trace.tree}', backend '{trace.backend}', {trace.ticks} tick(s)"]
    if not trace.tasks:
        lines.append(
            "note: the trace has no 'task' events: the workers' tasks come from the blackboard's "
            "task_claims and tasks_done, the robot's are unknown"
        )
    lines.append("")
    lines += _table(["task", "who", "start (s)", "end (s)", "outcome"], rows)
    lines.append("")
    agents = list(metrics.travel)
    lines += _table(
        ["agent", "travel (m)", "idle (s)"],
        [[agent_label(a), _fmt(metrics.travel[a]), _fmt(metrics.idle.get(a))] for a in agents],
    )
    lines.append("")
    lines.append(f"makespan: {_fmt(metrics.makespan, ' s')}")
    if metrics.ergonomic_load is None:
        lines.append("worker ergonomic load: - (needs the document: --tree FILE)")
    else:
        done = ", ".join(metrics.worker_tasks) or "no task"
        lines.append(f"worker ergonomic load: {metrics.ergonomic_load:.3f} (sum of WISHA lifting indices of {done})")
    return "\n".join(lines) + "\n"


def _finite(value: float | None) -> float | str | None:
    """JSON has no infinity: an infinite value becomes the string ``"inf"``."""
    return value if value is None or math.isfinite(value) else str(value)


def summary_json(trace: Trace, metrics: RunMetrics) -> dict[str, object]:
    """The same report as a JSON-ready mapping."""
    return {
        "trace": trace.path,
        "tree": trace.tree,
        "backend": trace.backend,
        "ticks": trace.ticks,
        "tasks": [
            {"task": w.task, "agent": w.agent, "start": w.start, "end": w.end, "outcome": w.outcome}
            for w in metrics.intervals
        ],
        "makespan": metrics.makespan,
        "travel": dict(metrics.travel),
        "idle": dict(metrics.idle),
        "ergonomic_load": _finite(metrics.ergonomic_load),
        "worker_tasks": list(metrics.worker_tasks),
        "robot_tasks": list(metrics.robot_tasks),
    }
