"""``costbt diagram FILE [-o OUT.(svg|png|pdf|dot|mmd)] [--style S] [--collapse|--expand] [--ports]
[--trace T.jsonl --at TICK]``."""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Annotated

import typer

from costbt_dsl.cli.common import (
    EXIT_INVALID,
    AllowUnknownOption,
    NodesOption,
    check_output_file,
    check_path_option,
    document_inputs,
    fail,
    guarded,
    usage_error,
    write_text,
)
from costbt_dsl.cli.compile import load_tree_graph
from costbt_dsl.diagnostics import SourceSpan, error
from costbt_dsl.render.layout import COLLAPSE_THRESHOLD, Style

#: Output suffixes ``-o`` accepts.
SUFFIXES = (".svg", ".png", ".pdf", ".dot", ".mmd")


def diagram(
    file: Annotated[
        str, typer.Argument(help="The document to draw (.xml, .yaml, .cbt or .graph.json).", metavar="FILE")
    ],
    out: Annotated[
        str | None,
        typer.Option(
            "-o",
            "--output",
            help="Output file; its suffix picks the format (.svg .png .pdf .dot .mmd). Default: DOT on stdout.",
            metavar="OUT",
        ),
    ] = None,
    style: Annotated[
        str,
        typer.Option(
            "--style",
            help="textbook (the paper's symbols), groot (Groot2's coloured boxes) or pytrees (py_trees' dot look).",
            metavar="STYLE",
        ),
    ] = Style.textbook.value,
    collapse: Annotated[
        bool, typer.Option("--collapse", help="Draw each SubTree call as one node, without its tree.")
    ] = False,
    expand: Annotated[
        bool,
        typer.Option("--expand", help=f"Expand SubTrees even in a tree of more than {COLLAPSE_THRESHOLD} nodes."),
    ] = False,
    ports: Annotated[bool, typer.Option("--ports", help="List each node's ports (port: value).")] = False,
    trace: Annotated[
        str | None, typer.Option("--trace", help="A trace (costbt run --trace) to draw.", metavar="T.jsonl")
    ] = None,
    at: Annotated[
        int | None, typer.Option("--at", help="With --trace: draw the state after this root tick.", metavar="TICK")
    ] = None,
    allow_unknown: AllowUnknownOption = False,
    nodes: NodesOption = None,
) -> None:
    """Draw a tree. The textbook style uses the paper's notation: → sequence, ? fallback, ⇒ parallel,
    →$ SequenceCosts, R? reactive fallback, R→ reactive sequence, ↻ KeepRunningUntilSuccess;
    conditions as ellipses, actions as boxes, decorators as diamonds, SubTree calls as folders.
    SequenceCosts children are labelled with their task ids.

    With --trace T --at N each node shows its status after root tick N (its colour), how often it
    was ticked up to then (×N), and each task its cost C_i of that tick.

    SVG, PNG and PDF need graphviz's `dot` program; .dot and .mmd (Mermaid) are text. Trees of more
    than 1000 nodes are drawn with SubTrees collapsed unless --expand is given.

    Example:

        costbt diagram trees/paper/experiment.xml -o exp.svg --style groot --ports
    """
    from costbt_dsl.render.dot import RenderError, render_dot, to_dot
    from costbt_dsl.render.layout import should_collapse
    from costbt_dsl.render.mermaid import to_mermaid
    from costbt_dsl.render.overlay import read_overlay

    check_path_option(out, "-o/--output")
    check_path_option(trace, "--trace")
    suffix = Path(out).suffix.lower() if out is not None else ".dot"
    if suffix not in SUFFIXES:
        usage_error(f"cannot tell the format of '{out}': use one of {' '.join(SUFFIXES)}")
    if style not in Style.__members__:
        usage_error(f"unknown style '{style}': choose one of {', '.join(Style.__members__)}")
    if collapse and expand:
        usage_error("--collapse and --expand exclude each other")
    if (trace is None) != (at is None):
        usage_error("--trace and --at go together: --trace T.jsonl --at TICK")
    loaded, graph = load_tree_graph(file, allow_unknown, nodes, verb="draw")
    overlay = None
    if trace is not None and at is not None:
        path, tick = trace, at
        overlay = guarded(lambda: read_overlay(path, tick, graph))
    fold = should_collapse(graph, collapse, expand)
    render = to_mermaid if suffix == ".mmd" else to_dot
    text = render(graph, collapse=fold, style=Style(style), ports=ports, overlay=overlay)
    if out is None:
        sys.stdout.write(text)
        return
    inputs = document_inputs(file, loaded.document, trace, *(nodes or ()))
    if suffix in (".dot", ".mmd"):
        write_text(out, text, inputs)
    else:  # graphviz writes the file: check it first
        check_output_file(out, inputs)
        try:
            render_dot(text, suffix[1:], Path(out))
        except RenderError as exc:
            sys.stderr.write(f"{out}: error: {exc}\n")
            raise typer.Exit(EXIT_INVALID) from None
        except OSError as exc:
            fail([error("OUT001", f"cannot write the output: {exc.strerror or exc}", SourceSpan(out, 1, 1))])
    sys.stdout.write(f"{out}\n")


__all__ = ["diagram"]
