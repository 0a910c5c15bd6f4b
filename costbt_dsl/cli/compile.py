"""``costbt compile FILE [-o DIR] [--emit graph,dot,svg,png,mermaid,xml,yaml,cbt,nodes,xsd] [--allow-unknown]``.

Writes the executable tree graph ``NAME.graph.json`` (``docs/graph-json.md``; JSON Schema:
``schemas/graph.schema.json``) and, on request, diagrams, the document in XML or YAML and its
Groot2 palette and XSD, each as ``DIR/NAME.<ext>``. FILE may itself be a ``.graph.json``.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from costbt_dsl.cli.common import (
    EXIT_INVALID,
    AllowUnknownOption,
    InterfacesOption,
    NodesOption,
    check_output_file,
    check_path_option,
    document_inputs,
    fail,
    guarded,
    make_factory,
    print_diagnostics,
    usage_error,
    write_text,
)
from costbt_dsl.diagnostics import SourceSpan, error

if TYPE_CHECKING:
    import networkx as nx

    from costbt_dsl.loader import Loaded

#: What ``--emit`` accepts → the file suffix it writes.
EMITS: dict[str, str] = {
    "graph": ".graph.json",
    "dot": ".dot",
    "svg": ".svg",
    "png": ".png",
    "mermaid": ".mmd",
    "xml": ".xml",
    "yaml": ".yaml",
    "cbt": ".cbt",
    "nodes": ".nodes.xml",
    "xsd": ".xsd",
}


def load_tree_graph(
    path: str,
    allow_unknown: bool = False,
    nodes: list[str] | None = None,
    verb: str = "compile",
    interfaces: Sequence[str] = (),
) -> tuple[Loaded, nx.DiGraph]:
    """Load and validate ``path`` (node types: the built-ins, installed packages and ``nodes``) and build
    its tree graph; on errors print them and exit 1.

    Warnings are printed to stderr and do not stop the command. ``verb`` says what the command
    does with the tree ("compile", "draw"), for a document that defines none (BLD001). ``interfaces``
    are ``--interfaces`` folders for the type checks of declared ROS leaves.
    """
    from costbt_dsl.compile.graph import graph_from_loaded

    factory = make_factory(nodes)
    loaded = factory.load(path, allow_unknown=allow_unknown, interfaces=interfaces)
    print_diagnostics([*factory.diagnostics, *loaded.diagnostics])
    if not loaded.ok or loaded.document is None or loaded.main_tree is None:
        if loaded.ok:  # nothing to draw: no error was reported, so say why (located, with its code)
            fail([error("BLD001", f"no main tree to {verb}: the document defines no tree", SourceSpan(path, 1, 1))])
        raise typer.Exit(EXIT_INVALID)
    doc, main = loaded.document, loaded.main_tree
    graph = guarded(lambda: graph_from_loaded(doc, loaded.catalogue, main))
    return loaded, graph


def parse_emit(text: str) -> list[str]:
    """The ``--emit`` list, deduplicated in order; an unknown or planned output is a usage error."""
    wanted = list(dict.fromkeys(x.strip().lower() for x in text.split(",") if x.strip()))
    if not wanted:
        usage_error("--emit needs at least one of " + ",".join(EMITS))
    for w in wanted:
        if w not in EMITS:
            usage_error(f"unknown --emit output '{w}'; choose from {','.join(EMITS)}")
    return wanted


def palette_text(loaded: Loaded) -> str:
    """The document's Groot2 palette: its custom node models, SubTree models and costbt's own nodes."""
    from costbt_dsl.ir.catalogue import spec_from_model
    from costbt_dsl.ir.palette import palette_xml

    specs = {s.id: s for s in loaded.catalogue.values() if s.origin != "builtin"}
    if loaded.document is not None:
        for m in loaded.document.model_list():
            if m.kind == "subtree":
                specs.setdefault(m.id, spec_from_model(m))
    return palette_xml(specs.values())


def compile_cmd(
    file: Annotated[
        str, typer.Argument(help="The document to compile (.xml, .yaml, .cbt or .graph.json).", metavar="FILE")
    ],
    out: Annotated[
        str, typer.Option("-o", "--output", help="Directory for the outputs (created if missing).", metavar="DIR")
    ] = ".",
    emit: Annotated[
        str, typer.Option("--emit", help="Comma-separated outputs: " + ",".join(EMITS) + ".", metavar="LIST")
    ] = "graph",
    allow_unknown: AllowUnknownOption = False,
    nodes: NodesOption = None,
    interfaces: InterfacesOption = None,
) -> None:
    """Compile a document into its executable tree graph (NAME.graph.json) and, on request, more.

    Each output is DIR/NAME.EXT with NAME the file's stem: graph → .graph.json (networkx node-link,
    runnable with `costbt run`), dot → .dot, svg → .svg, png → .png (through graphviz's `dot`),
    mermaid → .mmd, xml → .xml, yaml → .yaml, cbt → .cbt (the DSL), nodes → .nodes.xml (a Groot2
    palette), xsd → .xsd (the schema of the document's XML, with costbt-xml-1.xsd, the extension
    schema it imports, beside it). The written paths are printed, one per line. An output is a
    regular file only (a FIFO or a device there is refused), and never replaces FILE, a file it
    includes or a --nodes file. --interfaces adds folders of ROS interface packages for the type
    checks of the ROS leaves the document declares (as for `costbt validate`).

    Example:

        costbt compile trees/hello.xml -o out --emit graph,dot,svg,mermaid
    """
    from costbt_dsl.compile.graph_load import dump_graph
    from costbt_dsl.frontends.writers import write_cbt, write_xml, write_yaml
    from costbt_dsl.frontends.writers.xml_writer import as_v4_xml
    from costbt_dsl.render.dot import RenderError, render_dot, to_dot
    from costbt_dsl.render.mermaid import to_mermaid
    from costbt_dsl.schema.xsd import document_xsd, render_xsd
    from costbt_dsl.schema.xsd_costbt import COSTBT_XSD_FILE, costbt_xsd

    check_path_option(out, "-o/--output", "a directory name")
    out_dir = Path(out)
    wanted = parse_emit(emit)
    loaded, graph = load_tree_graph(file, allow_unknown, nodes, interfaces=tuple(interfaces or ()))
    document = loaded.document
    assert document is not None  # load_tree_graph exits otherwise
    inputs = document_inputs(file, document, *(nodes or ()))
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        message = f"cannot create the output directory: {exc.strerror or exc}"
        fail([error("OUT001", message, SourceSpan(str(out_dir), 1, 1))])
    stem = Path(file).name.split(".")[0] or "tree"
    dot_text: str | None = None
    for what in wanted:
        companion: Path | None = None  # a second file an output needs beside it
        target = out_dir / (stem + EMITS[what])
        text: str | None = None
        if what == "graph":
            text = json.dumps(dump_graph(graph, document), indent=1, ensure_ascii=False) + "\n"
        elif what == "xml":
            text = write_xml(as_v4_xml(document))
        elif what == "yaml":
            text = write_yaml(document)
        elif what == "cbt":
            text = write_cbt(document)
        elif what == "xsd":
            text = render_xsd(document_xsd(document, loaded.catalogue))
            companion = out_dir / COSTBT_XSD_FILE
        elif what == "mermaid":
            text = to_mermaid(graph)
        elif what == "nodes":
            text = palette_text(loaded)
        else:
            dot_text = dot_text if dot_text is not None else to_dot(graph)
            text = dot_text if what == "dot" else None
        if text is not None:
            write_text(str(target), text, inputs)
        else:  # graphviz writes the file: check it first
            check_output_file(str(target), inputs)
            try:
                render_dot(dot_text or "", what, target)
            except RenderError as exc:
                sys.stderr.write(f"{target}: error: {exc}\n")
                raise typer.Exit(EXIT_INVALID) from None
            except OSError as exc:
                fail(
                    [error("OUT001", f"cannot write the output: {exc.strerror or exc}", SourceSpan(str(target), 1, 1))]
                )
        if companion is not None:
            write_text(str(companion), render_xsd(costbt_xsd()), inputs)
        sys.stdout.write(f"{target}\n")
        if companion is not None:
            sys.stdout.write(f"{companion}\n")


__all__ = ["EMITS", "compile_cmd", "load_tree_graph", "palette_text", "parse_emit"]
