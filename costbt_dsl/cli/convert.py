"""``costbt convert FILE --to xml|yaml|cbt [-o OUT]``: one document in another syntax, nothing lost."""

from __future__ import annotations

import os
import sys
from enum import Enum
from typing import Annotated

import typer

from costbt_dsl.cli.common import EXIT_FAILURE, OutputFormat, fail, print_diagnostics
from costbt_dsl.diagnostics import has_errors, sort_key


class Syntax(str, Enum):
    """The syntaxes ``convert`` writes."""

    xml = "xml"
    yaml = "yaml"
    cbt = "cbt"


def convert(
    file: Annotated[str, typer.Argument(help="The document to convert (.xml, .yaml, .yml, .cbt).", metavar="FILE")],
    to: Annotated[Syntax, typer.Option("--to", help="The syntax to write: xml, yaml or cbt (the DSL).")],
    output: Annotated[
        str | None, typer.Option("-o", "--output", help="Write here instead of to stdout.", metavar="OUT")
    ] = None,
) -> None:
    """Convert a behavior-tree document to another syntax (XML, YAML or the DSL) without losing anything.

    Trees, node models, includes (referenced, not inlined), tasks, the cost model, the weight schedule,
    comments and the order of attributes are kept. A file that cannot be read is reported as
    PATH:LINE:COL: error[CODE]: message lines and the command exits 1; warnings are printed and the
    conversion goes on.

    Example:

        costbt convert trees/paper/experiment.xml --to yaml -o experiment.yaml

        costbt convert trees/paper/experiment.xml --to cbt -o experiment.cbt
    """
    from costbt_dsl.frontends import load_document
    from costbt_dsl.frontends.writers import write_cbt, write_xml, write_yaml

    document, diagnostics = load_document(file)
    diagnostics = sorted(dict.fromkeys(diagnostics), key=sort_key)
    if document is None or has_errors(diagnostics):
        fail(diagnostics, OutputFormat.text)
    print_diagnostics(diagnostics, OutputFormat.text)
    writers = {Syntax.xml: write_xml, Syntax.yaml: write_yaml, Syntax.cbt: write_cbt}
    text = writers[to](document)
    if output is None:
        sys.stdout.write(text)
        return
    try:
        directory = os.path.dirname(output)
        if directory:
            os.makedirs(directory, exist_ok=True)
        with open(output, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
    except OSError as exc:
        sys.stderr.write(f"error: cannot write {output}: {exc.strerror or exc}\n")
        raise typer.Exit(EXIT_FAILURE) from None
