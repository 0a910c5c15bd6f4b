"""``costbt validate FILE… [--allow-unknown]``: check documents, report every problem located."""

from __future__ import annotations

import sys
from typing import TYPE_CHECKING, Annotated

import typer

from costbt_dsl.cli.common import (
    AllowUnknownOption,
    InterfacesOption,
    NodesOption,
    OutputFormat,
    exit_for,
    make_factory,
    print_diagnostics,
)
from costbt_dsl.diagnostics import Diagnostic, SourceSpan, sort_key, warning

if TYPE_CHECKING:
    from costbt_dsl.loader import Loaded


def validate(
    files: Annotated[list[str], typer.Argument(help="Documents to check (.xml).", metavar="FILE...")],
    allow_unknown: AllowUnknownOption = False,
    nodes: NodesOption = None,
    fmt: Annotated[OutputFormat, typer.Option("--format", help="text, full (with source and caret) or json.")] = (
        OutputFormat.text
    ),
    interfaces: InterfacesOption = None,
) -> None:
    """Validate behavior-tree documents; print one line per problem as PATH:LINE:COL: error[CODE]: message.

    A valid document that defines no tree (node models only: a Groot2 palette) is ok with a BLD001
    warning: run, compile and diagram need a tree. The ROS leaves a document declares are checked
    against their interface types when the ros2 backend is installed; --interfaces adds folders of
    interface packages to those the document names.

    Example:

        costbt validate trees/hello.xml --allow-unknown
        costbt validate my_tree.xml --nodes my_nodes.py
        costbt validate nav.cbt --interfaces ~/ros2_ws/src/my_interfaces
    """
    factory = make_factory(nodes, fmt)
    all_diags = list(factory.diagnostics)
    for path in files:
        loaded = factory.load(path, allow_unknown=allow_unknown, interfaces=tuple(interfaces or ()))
        diags = sorted([*loaded.diagnostics, *_no_tree(path, loaded)], key=sort_key)
        all_diags.extend(diags)
        if fmt is not OutputFormat.json:
            print_diagnostics(diags, fmt)
            if loaded.ok:
                main = f", main tree '{loaded.main_tree}'" if loaded.main_tree else ""
                sys.stdout.write(f"{path}: ok{main}\n")
    if fmt is OutputFormat.json:
        print_diagnostics(all_diags, fmt)
    raise typer.Exit(exit_for(all_diags))


def _no_tree(path: str, loaded: Loaded) -> list[Diagnostic]:
    """BLD001 (a warning) for a valid document without a tree (nor in its includes): it said "ok", then nothing ran."""
    if not loaded.ok or loaded.document is None or loaded.document.tree_map():
        return []
    message = "the document defines no tree: nothing to run, compile or draw (node models alone are a palette)"
    return [warning("BLD001", message, SourceSpan(path, 1, 1))]
