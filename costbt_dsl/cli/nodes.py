"""``costbt nodes [--format table|xml|json]``: the node catalogue (``xml`` is a Groot2 palette)."""

from __future__ import annotations

import json
import sys
from enum import Enum
from typing import Annotated

import typer

from costbt_dsl.cli.common import NodesOption, load_backend, make_factory, print_diagnostics
from costbt_dsl.ir.document import Document
from costbt_dsl.ir.palette import catalogue_json, palette_xml


class NodesFormat(str, Enum):
    """Output formats of ``costbt nodes``."""

    table = "table"
    xml = "xml"
    json = "json"


def _port_text(spec_ports: object) -> str:
    parts = []
    for p in spec_ports:  # type: ignore[attr-defined]
        d = "" if p.default is None else f"={p.default}"
        arrow = {"input": "", "output": "out ", "inout": "inout "}[p.direction]
        parts.append(f"{arrow}{p.name}:{p.type}{d}")
    return ", ".join(parts)


def _document(path: str) -> Document:
    """The document at ``path``, read by its front end; on errors print them and exit 1."""
    from costbt_dsl.diagnostics import has_errors
    from costbt_dsl.frontends import load_document

    document, diagnostics = load_document(path)
    print_diagnostics(diagnostics)
    if document is None or has_errors(diagnostics):
        raise typer.Exit(1)
    return document


def nodes(
    file: Annotated[
        str | None,
        typer.Argument(
            help="Also list this document's node types: its TreeNodesModel entries and declared ROS leaves.",
            metavar="[FILE]",
        ),
    ] = None,
    fmt: Annotated[NodesFormat, typer.Option("--format", help="table, xml (TreeNodesModel) or json.")] = (
        NodesFormat.table
    ),
    node_packages: NodesOption = None,
    backend: Annotated[
        str | None, typer.Option("--backend", help="Also list this backend's leaves (and which implementation wins).")
    ] = None,
) -> None:
    """Print every node type costbt knows, with its kind, origin, implementation and ports.

    The implementation column says who implements each type: built-in, python, a node package's
    name, or a backend. Where a package and the backend both implement an ID, the backend's is used
    and a NODE004 warning names the package's. With FILE, the document's own node types are listed
    too: its <TreeNodesModel> entries (implementation: model) and the ROS leaves it declares
    (implementation: ros action, ros service, ros publisher, ros subscriber; run by the ros2 backend).

    Example:

        costbt nodes --format xml > palette.xml   # import into Groot2 as a palette
        costbt nodes --nodes my_nodes.py --backend sim
        costbt nodes examples/ros2/declared_leaves.cbt
    """
    from costbt_dsl.backend import backend_factory

    factory = make_factory(node_packages)
    if backend is not None:
        factory = backend_factory(load_backend(backend), factory)
    print_diagnostics(factory.diagnostics)
    cat = factory.catalogue
    declared: dict[str, str] = {}
    if file is not None:
        document = _document(file)
        leaves = document.ros_leaf_list()
        models = document.model_list()
        declared.update((m.id, "model") for m in models if m.kind != "subtree" and m.id not in cat)
        declared.update((leaf.id, f"ros {leaf.kind}") for leaf in leaves if leaf.id not in cat)
        cat = cat.with_document(models, leaves)

    def implementation(node_id: str) -> str:
        if node_id in declared:
            return declared[node_id]
        reg = factory.registration(node_id)
        return reg.origin if reg is not None else "built-in"

    if fmt is NodesFormat.xml:
        sys.stdout.write(palette_xml(cat.values()))
    elif fmt is NodesFormat.json:
        rows = catalogue_json(cat)
        for row in rows:
            node_id = str(row["id"])
            row["implementation"] = implementation(node_id)
            reg = factory.registration(node_id)
            row["source"] = str(reg.source) if reg is not None and reg.source is not None else None
        sys.stdout.write(json.dumps(rows, indent=2) + "\n")
    else:
        width = max(len(k) for k in cat)
        impl = {k: implementation(k) for k in cat}
        iw = max(len(v) for v in impl.values())
        for k in sorted(cat):
            s = cat[k]
            sys.stdout.write(f"{k:<{width}}  {s.kind:<9}  {s.origin:<7}  {impl[k]:<{iw}}  {_port_text(s.ports)}\n")
