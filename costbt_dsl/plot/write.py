"""Write every plot of a trace into a folder: :func:`write_plots` (``costbt plot``, ``costbt run --plots``).

Files: ``costs``, ``terms`` (both need ``costs`` events), ``timeline`` (needs task work, from
``task`` events or the blackboard's claims), ``cell`` (needs a path or task positions), each
``.png`` (or ``.svg``). A plot without its data is skipped with a ``PLOT001`` warning; the others
are written. Same trace → same bytes.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Mapping

from matplotlib.figure import Figure

from costbt_dsl.diagnostics import Diagnostic, DiagnosticError, SourceSpan, error, render_concise, warning
from costbt_dsl.ir.document import Document
from costbt_dsl.plot.cell_plot import cell_figure, has_cell_data
from costbt_dsl.plot.costs_plot import costs_figure
from costbt_dsl.plot.style import IMAGE_FORMATS, plot_style, save_figure
from costbt_dsl.plot.terms_plot import terms_figure
from costbt_dsl.plot.timeline_plot import timeline_figure
from costbt_dsl.plot.trace_model import Trace, read_trace

__all__ = ["CODES", "PLOT_NAMES", "plot_trace", "write_plots"]

CODES: dict[str, str] = {
    "PLOT001": "a plot is skipped because the trace lacks its data (warning)",
    "PLOT002": "the plot folder or a plot file cannot be written",
    "PLOT003": "unknown image format",
}

#: The plots, in the order they are written.
PLOT_NAMES: tuple[str, ...] = ("costs", "terms", "timeline", "cell")

Position = tuple[float, float, float]


def _task_positions(document: Document | None) -> dict[str, Position] | None:
    if document is None:
        return None
    return {t.id: t.position for t in document.task_list()} or None


def plot_trace(
    trace: Trace, out_dir: str, document: Document | None = None, image_format: str = "png"
) -> tuple[list[str], list[Diagnostic]]:
    """Write the plots of ``trace`` into ``out_dir`` (created if needed).

    Returns:
        The files written, in :data:`PLOT_NAMES` order, and the warnings for skipped plots.

    Raises:
        DiagnosticError: the folder or a file cannot be written (``PLOT002``), an unknown format (``PLOT003``).
    """
    here = SourceSpan(trace.path, 1, 1)
    if image_format not in IMAGE_FORMATS:
        raise DiagnosticError(
            [error("PLOT003", f"unknown image format '{image_format}' (expected {', '.join(IMAGE_FORMATS)})", here)]
        )
    positions = _task_positions(document)
    builders: Mapping[str, tuple[Callable[[], Figure], str | None]] = {
        "costs": (lambda: costs_figure(trace), None if trace.costs else "the trace has no 'costs' events"),
        "terms": (lambda: terms_figure(trace), None if trace.costs else "the trace has no 'costs' events"),
        "timeline": (
            lambda: timeline_figure(trace),
            None if trace.intervals() else "the trace records no agent working on a task",
        ),
        "cell": (
            lambda: cell_figure(trace, positions),
            None if has_cell_data(trace, positions) else "the trace has no agent positions and no task positions",
        ),
    }
    try:
        os.makedirs(out_dir, exist_ok=True)
    except OSError as exc:
        raise DiagnosticError(
            [error("PLOT002", f"cannot create the plot folder '{out_dir}': {exc.strerror or exc}", here)]
        ) from None
    written: list[str] = []
    warnings: list[Diagnostic] = []
    with plot_style():
        for name in PLOT_NAMES:
            build, missing = builders[name]
            if missing is not None:
                warnings.append(warning("PLOT001", f"{name}.{image_format} not written: {missing}", here))
                continue
            target = os.path.join(out_dir, f"{name}.{image_format}")
            try:
                save_figure(build(), target, image_format)
            except OSError as exc:
                raise DiagnosticError(
                    [error("PLOT002", f"cannot write '{target}': {exc.strerror or exc}", here)]
                ) from None
            written.append(target)
    return written, warnings


def write_plots(
    trace_path: str,
    out_dir: str,
    document: Document | None = None,
    image_format: str = "png",
    warn: Callable[[Diagnostic], None] | None = None,
) -> list[str]:
    """Read the trace at ``trace_path`` and write its plots into ``out_dir``; the files written.

    Args:
        trace_path: a JSON Lines trace (SPEC.md §7).
        out_dir: the folder (created if needed).
        document: the run's document, for the task positions of ``cell`` (else inferred from the trace).
        image_format: ``png`` or ``svg``.
        warn: receives each warning (a skipped plot); default: one line on stderr.

    Raises:
        DiagnosticError: the trace cannot be read or is malformed (``TRACE00x``), or a plot cannot be
            written (``PLOT00x``); one located diagnostic per problem.
    """
    trace = read_trace(trace_path)
    written, warnings = plot_trace(trace, out_dir, document, image_format)
    for w in warnings:
        if warn is not None:
            warn(w)
        else:
            sys.stderr.write(render_concise(w) + "\n")
    return written
