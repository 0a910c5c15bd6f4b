"""``costbt schema (--xsd|--json-schema) [FILE] [-o OUT]``: the schemas, generic or with a document's models."""

from __future__ import annotations

import os
import sys
from typing import Annotated

import typer

from costbt_dsl.cli.common import (
    NodesOption,
    OutputFileOption,
    check_path_option,
    document_inputs,
    make_factory,
    read_document,
    usage_error,
    write_text,
)


def schema(
    file: Annotated[
        str | None,
        typer.Argument(help="A document whose node models the schema includes (.xml, .yaml).", metavar="FILE"),
    ] = None,
    xsd: Annotated[bool, typer.Option("--xsd", help="Write the XSD of BT.CPP v4 XML.")] = False,
    json_schema: Annotated[
        bool, typer.Option("--json-schema", help="Write the JSON Schema (draft-07) of the YAML syntax.")
    ] = False,
    output: OutputFileOption = None,
    nodes: NodesOption = None,
) -> None:
    """Print the XSD (XML) or the JSON Schema (YAML) of costbt documents, generated from the node catalogue.

    Without FILE the schema is the generic one committed in schemas/ (built-in nodes; any other node ID
    is accepted with free ports). With FILE it also declares the node models of that document and of
    the files it includes, with their ports. The XSD imports the schema of costbt's extension elements
    from costbt-xml-1.xsd beside it: with -o that file is written next to OUT; the generic copy is
    schemas/costbt-xml-1.xsd. Node types registered by node packages (installed ones, --nodes) are
    declared too, with the ports their Python code declares.

    Example:

        costbt schema --json-schema -o costbt-document.schema.json
        costbt schema --xsd trees/paper/experiment.xml -o out/experiment.xsd
    """
    from costbt_dsl.schema.json_schema import document_json_schema, render_json_schema
    from costbt_dsl.schema.json_schema import json_schema as generic_json_schema
    from costbt_dsl.schema.xsd import btcpp_xsd, document_xsd, render_xsd
    from costbt_dsl.schema.xsd_costbt import COSTBT_XSD_FILE, costbt_xsd

    check_path_option(output, "-o/--output")
    if xsd == json_schema:
        usage_error("give exactly one of --xsd and --json-schema")
    if output is not None and xsd and os.path.basename(output) == COSTBT_XSD_FILE:
        usage_error(f"{COSTBT_XSD_FILE} is the name of the extension schema written beside OUT; choose another")
    factory = make_factory(nodes)
    base = factory.catalogue if factory.registrations else None
    document = read_document(file) if file is not None else None
    if json_schema:
        data = generic_json_schema(base) if document is None else document_json_schema(document, base)
        text = render_json_schema(data)
    else:
        text = render_xsd(btcpp_xsd(base) if document is None else document_xsd(document, base))
    if output is None:
        sys.stdout.write(text)
        return
    inputs = document_inputs(file, document, *(nodes or ()))
    write_text(output, text, inputs)
    if xsd:
        write_text(os.path.join(os.path.dirname(output), COSTBT_XSD_FILE), render_xsd(costbt_xsd()), inputs)
