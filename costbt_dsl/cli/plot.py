"""``costbt plot TRACE -o DIR [--tree FILE] [--image-format png|svg]``: a trace's plots and a summary table."""

from __future__ import annotations

import json
import os
import sys
from typing import Annotated

import typer

from costbt_dsl.cli.common import (
    OutputFormat,
    check_output_file,
    check_path_option,
    document_inputs,
    fail,
    guarded,
    print_diagnostics,
)
from costbt_dsl.diagnostics import has_errors, render_concise, sort_key
from costbt_dsl.ir.document import Document


def load_tasks_document(path: str, fmt: OutputFormat) -> Document:
    """The document at ``path``, for its tasks; its errors are printed and exit 1 (warnings are not shown).

    Unknown node IDs are accepted: only the document's tasks are used.
    """
    from costbt_dsl.loader import load

    loaded = load(path, allow_unknown=True)
    errors = sorted((d for d in loaded.diagnostics if d.is_error), key=sort_key)
    if has_errors(errors) or loaded.document is None:
        fail(errors, fmt)
    return loaded.document


def plot(
    trace: Annotated[str, typer.Argument(help="A JSON Lines trace (costbt run --trace).", metavar="TRACE")],
    out: Annotated[str, typer.Option("-o", "--out", help="Folder for the plots (created if needed).")],
    tree: Annotated[
        str | None, typer.Option("--tree", help="The run's document: task positions and the ergonomic load.")
    ] = None,
    image_format: Annotated[str, typer.Option("--image-format", help="png (default) or svg.")] = "png",
    fmt: Annotated[OutputFormat, typer.Option("--format", help="text or json (the summary).")] = OutputFormat.text,
) -> None:
    """Plot a run: costs.png, terms.png, timeline.png, cell.png; print who did what, makespan, travel, idle time.

    A plot whose data the trace lacks (no costs events, say) is skipped with a warning. Exit 0 ok,
    1 an unreadable or malformed trace or document.

    Example:

        costbt plot out/experiment.jsonl -o out/plots --tree trees/paper/experiment.xml
    """
    from costbt_dsl.plot.style import IMAGE_FORMATS
    from costbt_dsl.plot.summary import summary_json, summary_table
    from costbt_dsl.plot.trace_model import read_trace
    from costbt_dsl.plot.write import PLOT_NAMES, plot_trace
    from costbt_dsl.sweep.metrics import run_metrics

    check_path_option(out, "-o/--out", "a folder name")
    check_path_option(tree, "--tree")
    document = load_tasks_document(tree, fmt) if tree else None
    inputs = document_inputs(trace, document, tree)
    # never a FIFO, a device or an input (matplotlib would wait on a FIFO); an unknown format is PLOT003
    for name in PLOT_NAMES if image_format in IMAGE_FORMATS else ():
        check_output_file(os.path.join(out, f"{name}.{image_format}"), inputs)
    parsed = guarded(lambda: read_trace(trace), fmt)
    written, warnings = guarded(lambda: plot_trace(parsed, out, document, image_format), fmt)
    metrics = run_metrics(parsed, document.task_list() if document is not None else None)
    if fmt is OutputFormat.json:
        report = summary_json(parsed, metrics)
        report["plots"] = written
        report["warnings"] = [render_concise(w) for w in warnings]
        sys.stdout.write(json.dumps(report, indent=2) + "\n")
        return
    print_diagnostics(warnings, fmt)
    sys.stdout.write(summary_table(parsed, metrics))
    sys.stdout.write("".join(f"wrote {p}\n" for p in written))
