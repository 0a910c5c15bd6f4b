"""``costbt convert FILE --to xml|yaml|cbt [-o OUT]``: one document in another syntax, nothing lost."""

from __future__ import annotations

import sys
from enum import Enum
from typing import Annotated

import typer

from costbt_dsl.cli.common import OutputFileOption, check_path_option, document_inputs, read_document, write_text


class Syntax(str, Enum):
    """The syntaxes ``convert`` writes."""

    xml = "xml"
    yaml = "yaml"
    cbt = "cbt"


def convert(
    file: Annotated[str, typer.Argument(help="The document to convert (.xml, .yaml, .yml, .cbt).", metavar="FILE")],
    to: Annotated[Syntax, typer.Option("--to", help="The syntax to write: xml, yaml or cbt (the DSL).")],
    output: OutputFileOption = None,
) -> None:
    """Convert a behavior-tree document to another syntax (XML, YAML or the DSL) without losing anything.

    Trees, node models, includes (referenced, not inlined), tasks, the cost model, the weight schedule,
    comments and the order of attributes are kept. A file that cannot be read is reported as
    PATH:LINE:COL: error[CODE]: message lines and the command exits 1; warnings are printed and the
    conversion goes on. -o writes a regular file only (never a FIFO or a device), and never one of
    the files read (FILE or an included file): each refused as one located line, exit 1.

    Example:

        costbt convert trees/paper/experiment.xml --to yaml -o experiment.yaml

        costbt convert trees/paper/experiment.xml --to cbt -o experiment.cbt
    """
    from costbt_dsl.frontends.writers import write_cbt, write_xml, write_yaml

    check_path_option(output, "-o/--output")
    document = read_document(file)
    writers = {Syntax.xml: write_xml, Syntax.yaml: write_yaml, Syntax.cbt: write_cbt}
    text = writers[to](document)
    if output is None:
        sys.stdout.write(text)
        return
    write_text(output, text, document_inputs(file, document))
