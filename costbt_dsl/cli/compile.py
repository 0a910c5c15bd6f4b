"""``costbt compile FILE [-o DIR] [--emit graph,dot,svg,png,mermaid,xml,yaml,cbt,nodes,xsd] [--allow-unknown]``.

Writes the executable tree graph ``NAME.graph.json`` (``docs/graph-json.md``; JSON Schema:
``schemas/graph.schema.json``) and, on request, diagrams, the document in XML or YAML and its
Groot2 palette and XSD, each as ``DIR/NAME.<ext>``. FILE may itself be a ``.graph.json``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from costbt_dsl.cli.common import (
    EXIT_INVALID,
    AllowUnknownOption,
    NodesOption,
    fail,
    guarded,
    make_factory,
    print_diagnostics,
    usage_error,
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
    path: str, allow_unknown: bool = False, nodes: list[str] | None = None
) -> tuple[Loaded, nx.DiGraph]:
    """Load and validate ``path`` (node types: the built-ins, installed packages and ``nodes``) and build
    its tree graph; on errors print them and exit 1.

    Warnings are printed to stderr and do not stop the command.
    """
    from costbt_dsl.compile.graph import graph_from_loaded

    factory = make_factory(nodes)
    loaded = factory.load(path, allow_unknown=allow_unknown)
    print_diagnostics([*factory.diagnostics, *loaded.diagnostics])
    if not loaded.ok or loaded.document is None or loaded.main_tree is None:
        if loaded.ok:  # nothing to draw: no error was reported, so say why (located, with its code)
            fail([error("BLD001", "no main tree to compile: the document defines no tree", SourceSpan(path, 1, 1))])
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
    out_dir: Annotated[
        Path, typer.Option("-o", "--output", help="Directory for the outputs (created if missing).", metavar="DIR")
    ] = Path("."),
    emit: Annotated[
        str, typer.Option("--emit", help="Comma-separated outputs: " + ",".join(EMITS) + ".", metavar="LIST")
    ] = "graph",
    allow_unknown: AllowUnknownOption = False,
    nodes: NodesOption = None,
) -> None:
    """Compile a document into its executable tree graph (NAME.graph.json) and, on request, more.

    Each output is DIR/NAME.EXT with NAME the file's stem: graph → .graph.json (networkx node-link,
    runnable with `costbt run`), dot → .dot, svg → .svg, png → .png (through graphviz's `dot`),
    mermaid → .mmd, xml → .xml, yaml → .yaml, cbt → .cbt (the DSL), nodes → .nodes.xml (a Groot2
    palette), xsd → .xsd (the schema of the document's XML, with costbt-xml-1.xsd, the extension
    schema it imports, beside it). The written paths are printed, one per line. An output never
    replaces FILE itself.

    Example:

        costbt compile trees/hello.xml -o out --emit graph,dot,svg,mermaid
    """
    from costbt_dsl.compile.graph_load import dump_graph
    from costbt_dsl.frontends.writers import write_cbt, write_xml, write_yaml
    from costbt_dsl.render.dot import RenderError, render_dot, to_dot
    from costbt_dsl.render.mermaid import to_mermaid
    from costbt_dsl.schema.xsd import document_xsd, render_xsd
    from costbt_dsl.schema.xsd_costbt import COSTBT_XSD_FILE, costbt_xsd

    wanted = parse_emit(emit)
    loaded, graph = load_tree_graph(file, allow_unknown, nodes)
    document = loaded.document
    assert document is not None  # load_tree_graph exits otherwise
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        sys.stderr.write(f"{out_dir}: error: cannot create the output directory: {exc.strerror or exc}\n")
        raise typer.Exit(EXIT_INVALID) from None
    stem = Path(file).name.split(".")[0] or "tree"
    dot_text: str | None = None
    for what in wanted:
        companion: Path | None = None  # a second file an output needs beside it
        target = out_dir / (stem + EMITS[what])
        if target.resolve() == Path(file).resolve():
            sys.stderr.write(f"{target}: error: --emit {what} would overwrite the input; use another -o DIR\n")
            raise typer.Exit(EXIT_INVALID)
        try:
            if what == "graph":
                data = dump_graph(graph, document)
                target.write_text(json.dumps(data, indent=1, ensure_ascii=False) + "\n", "utf-8")
            elif what == "xml":
                target.write_text(write_xml(document), "utf-8")
            elif what == "yaml":
                target.write_text(write_yaml(document), "utf-8")
            elif what == "cbt":
                target.write_text(write_cbt(document), "utf-8")
            elif what == "xsd":
                target.write_text(render_xsd(document_xsd(document, loaded.catalogue)), "utf-8")
                companion = out_dir / COSTBT_XSD_FILE
                companion.write_text(render_xsd(costbt_xsd()), "utf-8")
            elif what == "mermaid":
                target.write_text(to_mermaid(graph), "utf-8")
            elif what == "nodes":
                target.write_text(palette_text(loaded), "utf-8")
            else:
                dot_text = dot_text if dot_text is not None else to_dot(graph)
                if what == "dot":
                    target.write_text(dot_text, "utf-8")
                else:
                    render_dot(dot_text, what, target)
        except RenderError as exc:
            sys.stderr.write(f"{target}: error: {exc}\n")
            raise typer.Exit(EXIT_INVALID) from None
        except OSError as exc:
            sys.stderr.write(f"{target}: error: cannot write: {exc.strerror or exc}\n")
            raise typer.Exit(EXIT_INVALID) from None
        sys.stdout.write(f"{target}\n")
        if companion is not None:
            sys.stdout.write(f"{companion}\n")


__all__ = ["EMITS", "compile_cmd", "load_tree_graph", "palette_text", "parse_emit"]
