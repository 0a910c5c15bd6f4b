"""``costbt validate FILE… [--allow-unknown]``: check documents, report every problem located."""

from __future__ import annotations

import sys
from typing import Annotated

import typer

from costbt_dsl.cli.common import (
    AllowUnknownOption,
    NodesOption,
    OutputFormat,
    exit_for,
    make_factory,
    print_diagnostics,
)
from costbt_dsl.diagnostics import sort_key


def validate(
    files: Annotated[list[str], typer.Argument(help="Documents to check (.xml).", metavar="FILE...")],
    allow_unknown: AllowUnknownOption = False,
    nodes: NodesOption = None,
    fmt: Annotated[OutputFormat, typer.Option("--format", help="text, full (with source and caret) or json.")] = (
        OutputFormat.text
    ),
) -> None:
    """Validate behavior-tree documents; print one line per problem as PATH:LINE:COL: error[CODE]: message.

    Example:

        costbt validate trees/hello.xml --allow-unknown
        costbt validate my_tree.xml --nodes my_nodes.py
    """
    factory = make_factory(nodes, fmt)
    all_diags = list(factory.diagnostics)
    for path in files:
        loaded = factory.load(path, allow_unknown=allow_unknown)
        diags = sorted(loaded.diagnostics, key=sort_key)
        all_diags.extend(diags)
        if fmt is not OutputFormat.json:
            print_diagnostics(diags, fmt)
            if loaded.ok:
                main = f", main tree '{loaded.main_tree}'" if loaded.main_tree else ""
                sys.stdout.write(f"{path}: ok{main}\n")
    if fmt is OutputFormat.json:
        print_diagnostics(all_diags, fmt)
    raise typer.Exit(exit_for(all_diags))
