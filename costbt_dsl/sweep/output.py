"""A sweep's outputs: ``sweep.csv`` (one row per point, in point order) and ``sweep.png``.

``sweep.png`` plots makespan against the worker's ergonomic load (both to be small), one dot per
run coloured by the first swept weight (``×n`` beside a dot: n runs with the same figures), with
the Pareto front (the runs no other run beats on both) drawn in red and labelled with their
weights. Numbers in the CSV have six decimals, so the
same sweep gives the same bytes.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence

from matplotlib.figure import Figure

from costbt_dsl.plot.style import new_figure
from costbt_dsl.sweep.grid import GridAxis
from costbt_dsl.sweep.runner import PointResult

__all__ = ["CSV_FIGURES", "csv_text", "front_groups", "group_label", "pareto_front", "sweep_figure"]

#: The measured columns, after the point's weights and seed.
CSV_FIGURES: tuple[str, ...] = (
    "status",
    "ticks",
    "makespan",
    "ergonomic_load",
    "robot_travel",
    "worker_travel",
    "robot_idle",
    "worker_idle",
    "robot_tasks",
    "worker_tasks",
    "replans",
    "error",
)


def _num(value: float | None) -> str:
    if value is None:
        return ""
    return f"{value:.6f}" if math.isfinite(value) else str(value)


def csv_text(axes: Sequence[GridAxis], results: Sequence[PointResult]) -> str:
    """The CSV: ``point``, one column per swept weight, ``seed``, then :data:`CSV_FIGURES`."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(["point", *(a.name for a in axes), "seed", *CSV_FIGURES])
    for r in results:
        weights = dict(r.point.weights)
        writer.writerow(
            [
                r.point.index,
                *(f"{weights[a.name]:g}" for a in axes),
                r.point.seed,
                r.status,
                r.ticks,
                _num(r.makespan),
                _num(r.ergonomic_load),
                _num(r.robot_travel),
                _num(r.worker_travel),
                _num(r.robot_idle),
                _num(r.worker_idle),
                ";".join(r.robot_tasks),
                ";".join(r.worker_tasks),
                "" if r.replans is None else r.replans,
                r.error or "",
            ]
        )
    return out.getvalue()


def _measured(results: Sequence[PointResult]) -> list[PointResult]:
    return [
        r
        for r in results
        if r.makespan is not None and r.ergonomic_load is not None and math.isfinite(r.ergonomic_load)
    ]


def _figures(r: PointResult) -> tuple[float, float]:
    """(makespan, ergonomic load) of a measured run (see :func:`_measured`)."""
    return (r.makespan or 0.0, r.ergonomic_load or 0.0)


def pareto_front(results: Sequence[PointResult]) -> list[PointResult]:
    """The runs no other run beats on both makespan and ergonomic load (each ≤, one <), by makespan."""
    runs = _measured(results)
    front: list[PointResult] = []
    for r in runs:
        assert r.makespan is not None and r.ergonomic_load is not None
        dominated = any(
            o.makespan is not None
            and o.ergonomic_load is not None
            and o.makespan <= r.makespan
            and o.ergonomic_load <= r.ergonomic_load
            and (o.makespan < r.makespan or o.ergonomic_load < r.ergonomic_load)
            for o in runs
        )
        if not dominated:
            front.append(r)
    front.sort(key=lambda r: (r.makespan, r.ergonomic_load, r.point.index))
    return front


def front_groups(front: Sequence[PointResult]) -> list[list[PointResult]]:
    """The Pareto front's runs grouped by equal figures (makespan, load), in front order."""
    groups: dict[tuple[float, float], list[PointResult]] = {}
    for r in front:
        x, y = _figures(r)
        groups.setdefault((round(x, 6), round(y, 6)), []).append(r)
    return list(groups.values())


def group_label(group: Sequence[PointResult]) -> str:
    """The weights of a group of runs: ``xi=0.6`` when shared, ``eta 0–1`` (the range) when not; the run count."""
    parts: list[str] = []
    for k, v in group[0].point.weights:
        values = [dict(r.point.weights)[k] for r in group]
        parts.append(f"{k}={v:g}" if all(x == v for x in values) else f"{k} {min(values):g}–{max(values):g}")
    seeds = sorted({r.point.seed for r in group})
    if len(seeds) == 1:
        parts.append(f"seed={seeds[0]}")
    text = " ".join(parts) if parts else "the document's weights"
    return text if len(group) == 1 else f"{text} ({len(group)} runs)"


def sweep_figure(axes: Sequence[GridAxis], results: Sequence[PointResult], title: str) -> Figure | None:
    """The scatter with its Pareto front, or None when no run has both figures."""
    runs = _measured(results)
    if not runs:
        return None
    fig = new_figure(8.4, 5.4)
    ax = fig.add_subplot()
    xs = [_figures(r)[0] for r in runs]
    ys = [_figures(r)[1] for r in runs]
    if axes:
        first = axes[0].name
        shade = [dict(r.point.weights)[first] for r in runs]
        dots = ax.scatter(xs, ys, c=shade, cmap="viridis", s=36, edgecolors="white", linewidths=0.5, zorder=2)
        fig.colorbar(dots, ax=ax, label=f"{first} (first swept weight)")
    else:
        ax.scatter(xs, ys, s=36, color="#1f77b4", zorder=2)
    front = pareto_front(runs)
    on_front = {(round(_figures(r)[0], 6), round(_figures(r)[1], 6)) for r in front}
    stacked: dict[tuple[float, float], int] = {}
    for x, y in zip(xs, ys, strict=True):
        key = (round(x, 6), round(y, 6))
        stacked[key] = stacked.get(key, 0) + 1
    for (x, y), count in sorted(stacked.items()):
        if count > 1 and (x, y) not in on_front:
            ax.annotate(f"×{count}", (x, y), xytext=(8, -12), textcoords="offset points", fontsize=7.5, color="#555555")
    fx = [_figures(r)[0] for r in front]
    fy = [_figures(r)[1] for r in front]
    ax.plot(fx, fy, drawstyle="steps-post", color="#d62728", linewidth=1.4, zorder=3, label="Pareto front (circled)")
    ax.scatter(fx, fy, s=90, facecolors="none", edgecolors="#d62728", linewidths=1.6, zorder=4)
    middle = (min(xs) + max(xs)) / 2
    for group in front_groups(front)[:10]:
        x, y = _figures(group[0])
        right = x > middle
        ax.annotate(
            group_label(group),
            (x, y),
            xytext=(-8 if right else 8, 7),
            textcoords="offset points",
            ha="right" if right else "left",
            fontsize=8,
        )
    ax.set_xlabel("makespan (s)")
    ax.set_ylabel("worker's ergonomic load (sum of WISHA lifting indices)")
    ax.grid(True, color="#e3e3e3", linewidth=0.6)
    ax.margins(0.08)
    fig.legend(loc="outside lower center", frameon=False)
    ax.set_title(f"{title}: {len(results)} run(s), {len(front)} on the Pareto front")
    return fig
