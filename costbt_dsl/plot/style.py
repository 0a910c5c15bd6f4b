"""What every plot shares: colours per task and agent, line styles, and deterministic saving.

Figures are built with :class:`matplotlib.figure.Figure` directly (no pyplot, so no global figure
manager and no display); :func:`save_figure` renders them with Agg (PNG) or the SVG backend with
fixed metadata and ``svg.hashsalt``, so the same trace gives the same bytes.
"""

from __future__ import annotations

from collections.abc import Sequence
from contextlib import AbstractContextManager
from typing import Any

import matplotlib
from matplotlib.figure import Figure

__all__ = [
    "DETECTION_STYLE",
    "IMAGE_FORMATS",
    "ROBOT_STYLE",
    "WORKER_STYLE",
    "agent_color",
    "agent_label",
    "new_figure",
    "plot_style",
    "save_figure",
    "task_colors",
]

#: Output formats :func:`save_figure` writes.
IMAGE_FORMATS: tuple[str, ...] = ("png", "svg")
#: The robot chooses / starts a task (the paper's dashed "R" lines).
ROBOT_STYLE = {"linestyle": (0, (6, 3)), "linewidth": 1.2}
#: The worker chooses a task (the paper's dotted "H" lines).
WORKER_STYLE = {"linestyle": (0, (1, 2)), "linewidth": 1.6}
#: The worker is detected (the paper's magenta dash-dot line).
DETECTION_STYLE = {"color": "#d62aa8", "linestyle": "-.", "linewidth": 1.6}

_TASK_PALETTE = (
    "#1f77b4",
    "#ff7f0e",
    "#2ca02c",
    "#d62728",
    "#9467bd",
    "#8c564b",
    "#17becf",
    "#bcbd22",
    "#7f7f7f",
    "#e377c2",
)
_ROBOT_COLOR = "#1b3a6b"
_WORKER_PALETTE = ("#e8710a", "#2e9c4f", "#a03cc0", "#b5651d")
_DPI = 110
_RC: dict[Any, Any] = {
    "svg.hashsalt": "costbt",
    "svg.fonttype": "path",
    "font.size": 9.5,
    "axes.titlesize": 10.5,
    "axes.labelsize": 9.5,
    "legend.fontsize": 8.5,
}


def task_colors(task_ids: Sequence[str]) -> dict[str, str]:
    """A distinct colour per task, in task order (the palette repeats after ten)."""
    return {t: _TASK_PALETTE[i % len(_TASK_PALETTE)] for i, t in enumerate(task_ids)}


def agent_color(agent: str, workers: Sequence[str]) -> str:
    """The robot's colour, or the worker's by its position among ``workers``."""
    if agent not in workers:
        return _ROBOT_COLOR
    return _WORKER_PALETTE[list(workers).index(agent) % len(_WORKER_PALETTE)]


def plot_style() -> AbstractContextManager[None]:
    """The rc settings of every costbt plot; build and save figures inside it (text reads them when made)."""
    return matplotlib.rc_context(_RC)


def agent_label(agent: str) -> str:
    """How plots and tables name an agent: ``robot``, ``worker``/``human`` as is, other ids as ``worker 'id'``."""
    if agent in ("robot", "worker", "human"):
        return agent
    return f"worker '{agent}'"


def new_figure(width: float, height: float) -> Figure:
    """A figure of ``width`` × ``height`` inches with constrained layout, outside pyplot."""
    return Figure(figsize=(width, height), layout="constrained", dpi=_DPI)


def save_figure(fig: Figure, path: str, image_format: str = "png") -> None:
    """Write ``fig`` to ``path`` as PNG or SVG with no date or software stamp (same figure → same bytes).

    Raises:
        ValueError: an unknown format.
        OSError: the file cannot be written.
    """
    if image_format not in IMAGE_FORMATS:
        raise ValueError(f"unknown image format {image_format!r} (expected {', '.join(IMAGE_FORMATS)})")
    metadata: dict[str, str | None] = {"Software": None} if image_format == "png" else {"Date": None, "Creator": None}
    with matplotlib.rc_context(_RC):
        fig.savefig(path, format=image_format, dpi=_DPI, metadata=metadata)
