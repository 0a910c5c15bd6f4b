"""``costbt schema (--xsd|--json-schema) [FILE] [-o OUT]``: the schemas, generic or with a document's models."""

from __future__ import annotations

import os
import sys
from typing import Annotated

import typer

from costbt_dsl.cli.common import EXIT_FAILURE, OutputFormat, fail, print_diagnostics, usage_error
from costbt_dsl.diagnostics import has_errors, sort_key
from costbt_dsl.ir.document import Document


def _document(path: str) -> Document:
    """The document at ``path``; a file that cannot be read prints its diagnostics and exits 1."""
    from costbt_dsl.frontends import load_document

    document, diagnostics = load_document(path)
    diagnostics = sorted(dict.fromkeys(diagnostics), key=sort_key)
    if document is None or has_errors(diagnostics):
        fail(diagnostics, OutputFormat.text)
    print_diagnostics(diagnostics, OutputFormat.text)
    return document


def _write(path: str, text: str) -> None:
    try:
        directory = os.path.dirname(path)
        if directory:
            os.makedirs(directory, exist_ok=True)
        with open(path, "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
    except OSError as exc:
        sys.stderr.write(f"error: cannot write {path}: {exc.strerror or exc}\n")
        raise typer.Exit(EXIT_FAILURE) from None


def schema(
    file: Annotated[
        str | None,
        typer.Argument(help="A document whose node models the schema includes (.xml, .yaml).", metavar="FILE"),
    ] = None,
    xsd: Annotated[bool, typer.Option("--xsd", help="Write the XSD of BT.CPP v4 XML.")] = False,
    json_schema: Annotated[
        bool, typer.Option("--json-schema", help="Write the JSON Schema (draft-07) of the YAML syntax.")
    ] = False,
    output: Annotated[
        str | None, typer.Option("-o", "--output", help="Write here instead of to stdout.", metavar="OUT")
    ] = None,
) -> None:
    """Print the XSD (XML) or the JSON Schema (YAML) of costbt documents, generated from the node catalogue.

    Without FILE the schema is the generic one committed in schemas/ (built-in nodes; any other node ID
    is accepted with free ports). With FILE it also declares the node models of that document and of
    the files it includes, with their ports. The XSD imports the schema of costbt's extension elements
    from costbt-xml-1.xsd beside it: with -o that file is written next to OUT; the generic copy is
    schemas/costbt-xml-1.xsd.

    Example:

        costbt schema --json-schema -o costbt-document.schema.json
        costbt schema --xsd trees/paper/experiment.xml -o out/experiment.xsd
    """
    from costbt_dsl.schema.json_schema import document_json_schema, render_json_schema
    from costbt_dsl.schema.json_schema import json_schema as generic_json_schema
    from costbt_dsl.schema.xsd import btcpp_xsd, document_xsd, render_xsd
    from costbt_dsl.schema.xsd_costbt import COSTBT_XSD_FILE, costbt_xsd

    if xsd == json_schema:
        usage_error("give exactly one of --xsd and --json-schema")
    if output is not None and xsd and os.path.basename(output) == COSTBT_XSD_FILE:
        usage_error(f"{COSTBT_XSD_FILE} is the name of the extension schema written beside OUT; choose another")
    document = _document(file) if file is not None else None
    if json_schema:
        data = generic_json_schema() if document is None else document_json_schema(document)
        text = render_json_schema(data)
    else:
        text = render_xsd(btcpp_xsd() if document is None else document_xsd(document))
    if output is None:
        sys.stdout.write(text)
        return
    _write(output, text)
    if xsd:
        _write(os.path.join(os.path.dirname(output), COSTBT_XSD_FILE), render_xsd(costbt_xsd()))
