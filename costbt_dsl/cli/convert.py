"""``costbt convert FILE --to xml|yaml|cbt|btproj [-o OUT]``: one document in another syntax, nothing lost."""

from __future__ import annotations

import os
import sys
from enum import Enum
from typing import TYPE_CHECKING, Annotated

import typer

from costbt_dsl.cli.common import (
    OutputFileOption,
    check_path_option,
    document_inputs,
    read_document,
    usage_error,
    write_text,
)

if TYPE_CHECKING:
    from costbt_dsl.ir.document import Document

__all__ = ["Syntax", "convert"]


class Syntax(str, Enum):
    """The syntaxes ``convert`` writes."""

    xml = "xml"
    yaml = "yaml"
    cbt = "cbt"
    btproj = "btproj"


def _write_project(file: str, document: Document, output: str | None) -> None:
    """``--to btproj``: the project at ``output``, including FILE (XML) or an XML file written beside it."""
    from costbt_dsl.frontends.writers import write_xml
    from costbt_dsl.frontends.writers.btproj_writer import write_btproj
    from costbt_dsl.frontends.writers.xml_writer import as_v4_xml

    if output is None:
        usage_error("--to btproj needs -o PROJECT.btproj (the project includes its tree file by relative path)")
    inputs = document_inputs(file, document)
    folder = os.path.dirname(os.path.abspath(output))
    if document.source_syntax == "xml":
        trees = os.path.abspath(file)
    else:  # Groot2 reads XML only: the trees go to PROJECT.xml beside the project
        trees = os.path.splitext(os.path.abspath(output))[0] + ".xml"
        write_text(trees, write_xml(as_v4_xml(document)), inputs)
    include = os.path.relpath(trees, folder).replace(os.sep, "/")
    name = os.path.splitext(os.path.basename(output))[0] or "project"
    write_text(output, write_btproj(document, include, name), inputs)


def convert(
    file: Annotated[str, typer.Argument(help="The document to convert (.xml, .yaml, .yml, .cbt).", metavar="FILE")],
    to: Annotated[
        Syntax, typer.Option("--to", help="What to write: xml, yaml, cbt (the DSL) or btproj (a Groot2 project).")
    ],
    output: OutputFileOption = None,
) -> None:
    """Convert a behavior-tree document to another syntax (XML, YAML or the DSL) without losing anything.

    Trees, node models, includes (referenced, not inlined), tasks, the cost model, the weight schedule,
    comments and the order of attributes are kept. A file that cannot be read is reported as
    PATH:LINE:COL: error[CODE]: message lines and the command exits 1; warnings are printed and the
    conversion goes on. -o writes a regular file only (never a FIFO or a device), and never one of
    the files read (FILE or an included file): each refused as one located line, exit 1.

    XML output always says BTCPP_format="4" (except for a v3 XML file, which stays v3) and declares,
    in its TreeNodesModel, costbt's own node types the trees use and the declared ROS leaves, so
    BehaviorTree.CPP and Groot2 see no unknown node. Converting the output again gives the same bytes.

    --to btproj writes a Groot2 project (-o needed): it includes FILE when FILE is XML, else an XML
    copy written beside the project (PROJECT.xml), and holds the palette: the document's node
    models, costbt's node types and the declared ROS leaves (BT.CPP's built-ins are not repeated).

    Example:

        costbt convert trees/paper/experiment.xml --to yaml -o experiment.yaml

        costbt convert trees/paper/experiment.xml --to cbt -o experiment.cbt

        costbt convert trees/paper/experiment.yaml --to btproj -o groot/experiment.btproj
    """
    from costbt_dsl.frontends.writers import write_cbt, write_xml, write_yaml
    from costbt_dsl.frontends.writers.xml_writer import as_v4_xml

    check_path_option(output, "-o/--output")
    document = read_document(file)
    if to is Syntax.btproj:
        _write_project(file, document, output)
        return
    if to is Syntax.xml:
        text = write_xml(as_v4_xml(document))
    else:
        text = {Syntax.yaml: write_yaml, Syntax.cbt: write_cbt}[to](document)
    if output is None:
        sys.stdout.write(text)
        return
    write_text(output, text, document_inputs(file, document))
