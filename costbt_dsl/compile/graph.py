"""The executable tree graph: validated IR → a networkx :class:`~networkx.DiGraph`.

One graph node per tree-node *instance*: SubTrees are expanded as the runtime expands them, so a
tree used four times appears four times. Graph nodes are keyed by ``uid``, the 1-based creation
order the runtime gives its nodes (a pre-order walk, the SubTree node before the root of the tree
it calls), so ``graph.nodes[uid]`` and ``tree.nodes[uid - 1]`` describe the same node.

``costbt compile`` writes the graph as ``NAME.graph.json`` with
:func:`costbt_dsl.compile.graph_load.dump_graph`: :func:`to_node_link` (networkx's node-link format;
``schemas/graph.schema.json`` is the JSON Schema) plus the embedded document that makes the file
runnable (``docs/graph-json.md`` documents it all)::

    {
      "directed": true, "multigraph": false,
      "graph": {"format": "costbt-graph", "format_version": 1, "main_tree": "Fetch",
                "source": "trees/hello.xml", "document": {"$": "Document", …}},
      "nodes": [
        {"id": 1,                        # uid: creation order, 1-based (the node-link key)
         "type": "ReactiveSequence",     # the registered node ID (BT.CPP's ID attribute)
         "kind": "control",              # action | condition | control | decorator | subtree
         "name": "while_safe",           # the instance name (the ID, or the tree ID, when not written)
         "path": "while_safe",           # the runtime path (prefix/name, or name::uid when unnamed)
         "tree": "Fetch",                # the <BehaviorTree> the element is written in
         "subtree": null,                # SubTree nodes: the tree they call
         "ports": {},                    # port (and SubTree remapping) attributes, text as written
         "scripts": {},                  # _skipIf, _onFailure … as written
         "span": {"path": "trees/hello.xml", "line": 5, "column": 5, "end_line": 5, "end_column": 5}}
      ],
      "edges": [{"source": 1, "target": 2, "order": 0}]   # parent → child, order = child index
    }

The path rule is the runtime's (:mod:`costbt_dsl.compile.lower`): a node with a ``name`` is
``PREFIX + name``, one without is ``PREFIX + instance_name + "::" + uid``; the children of a SubTree
get the prefix ``SUBTREE_PATH + "/"``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import networkx as nx

from costbt_dsl.diagnostics import DiagnosticError, SourceSpan, error
from costbt_dsl.ir.catalogue import Catalogue
from costbt_dsl.ir.document import Document, Node, TreeDef

__all__ = [
    "FORMAT",
    "FORMAT_VERSION",
    "GraphNode",
    "build_graph",
    "children",
    "from_node_link",
    "graph_from_loaded",
    "roots",
    "to_node_link",
]

#: The ``format`` graph attribute of every costbt tree graph.
FORMAT = "costbt-graph"
#: The version of the graph schema; bumped on any incompatible change.
FORMAT_VERSION = 1
#: Deeper SubTree nesting than this is refused (the runtime's limit).
MAX_DEPTH = 256


@dataclass(frozen=True, slots=True)
class GraphNode:
    """The attributes of one graph node, as a typed view (``GraphNode.of(graph, uid)``).

    Attributes:
        uid: creation order, 1-based.
        type: the registered node ID.
        kind: action, condition, control, decorator or subtree.
        name: the instance name.
        path: the runtime path.
        tree: the tree the element is written in.
        subtree: for SubTree nodes, the tree they call; else None.
        ports: port attributes, text as written.
        scripts: pre/post-condition script attributes, text as written.
        span: the element's location.
    """

    uid: int
    type: str
    kind: str
    name: str
    path: str
    tree: str
    subtree: str | None
    ports: dict[str, str]
    scripts: dict[str, str]
    span: SourceSpan

    @classmethod
    def of(cls, graph: nx.DiGraph, uid: int) -> GraphNode:
        """The typed view of node ``uid`` of ``graph``."""
        a = graph.nodes[uid]
        s = a["span"]
        span = SourceSpan(s["path"], s["line"], s["column"], s.get("end_line", 0), s.get("end_column", 0))
        return cls(
            uid, a["type"], a["kind"], a["name"], a["path"], a["tree"], a["subtree"], a["ports"], a["scripts"], span
        )


def _fail(message: str, span: SourceSpan) -> DiagnosticError:
    return DiagnosticError([error("BLD001", message, span)])


def build_graph(trees: Mapping[str, TreeDef], main_tree: str, catalogue: Catalogue, *, source: str = "") -> nx.DiGraph:
    """The instance graph of ``main_tree``, SubTrees expanded.

    Args:
        trees: every tree definition by ID (``Document.tree_map()``).
        main_tree: the tree to expand.
        catalogue: the node specs (``Loaded.catalogue``: custom and permissive specs included).
        source: the source file, recorded as the ``source`` graph attribute.

    Returns:
        A DiGraph keyed by uid (see the module docstring for the attributes).

    Raises:
        DiagnosticError: the tree cannot be expanded (an undefined tree or node ID, a recursive
            SubTree): code ``BLD001``, located. The validator reports these first, so a loaded
            document that is ``ok`` never raises.
    """
    graph = nx.DiGraph(format=FORMAT, format_version=FORMAT_VERSION, main_tree=main_tree, source=source)
    tree = trees.get(main_tree)
    if tree is None or tree.root is None:
        raise _fail(f"tree '{main_tree}' is not defined", tree.span if tree else SourceSpan(source or "<input>", 1, 1))
    # An explicit stack (no recursion): (node, prefix, parent uid, child index, tree ID, SubTree stack).
    todo: list[tuple[Node, str, int | None, int, str, tuple[str, ...]]] = [
        (tree.root, "", None, 0, main_tree, (main_tree,))
    ]
    uid = 0
    while todo:
        node, prefix, parent, order, tree_id, stack = todo.pop()
        spec = catalogue.get(node.id)
        if spec is None:
            raise _fail(f"unknown node ID '{node.id}'", node.span)
        uid += 1
        name = node.instance_name
        path = prefix + node.name if node.name is not None else f"{prefix}{name}::{uid}"
        graph.add_node(
            uid,
            type=node.id,
            kind=spec.kind,
            name=name,
            path=path,
            tree=tree_id,
            subtree=node.subtree_id if spec.kind == "subtree" else None,
            ports={a.name: a.value for a in node.ports()},
            scripts={a.name: a.value for a in node.scripts()},
            span=node.span.to_json(),
        )
        if parent is not None:
            graph.add_edge(parent, uid, order=order)
        if spec.kind == "subtree":
            target = node.subtree_id or ""
            if target in stack:
                raise _fail(f"recursive subtree '{target}'", node.span)
            called = trees.get(target)
            if called is None or called.root is None:
                raise _fail(f"subtree '{target}' is not defined", node.span)
            inner = stack + (target,)
            if len(inner) > MAX_DEPTH:
                raise _fail(f"subtree nesting deeper than {MAX_DEPTH}", called.root.span)
            todo.append((called.root, path + "/", uid, 0, target, inner))
        else:
            for i in range(len(node.children) - 1, -1, -1):  # reversed: the first child is popped first
                todo.append((node.children[i], prefix, uid, i, tree_id, stack))
    return graph


def graph_from_loaded(document: Document, catalogue: Catalogue, main_tree: str) -> nx.DiGraph:
    """:func:`build_graph` for a loaded document (``Loaded.document``, ``.catalogue``, ``.main_tree``)."""
    return build_graph(document.tree_map(), main_tree, catalogue, source=document.path)


def children(graph: nx.DiGraph, uid: int) -> list[int]:
    """The children of ``uid`` in order (left to right)."""
    succ = graph.succ[uid]
    return sorted(succ, key=lambda c: succ[c]["order"])


def roots(graph: nx.DiGraph) -> list[int]:
    """The nodes without a parent (one for a tree graph)."""
    return sorted(n for n in graph.nodes if graph.in_degree(n) == 0)


def to_node_link(graph: nx.DiGraph) -> dict[str, Any]:
    """The graph as a JSON-ready node-link mapping (edges under ``"edges"``), nodes in uid order."""
    try:
        data: dict[str, Any] = nx.node_link_data(graph, edges="edges")
    except TypeError:  # networkx < 3.4 calls the keyword ``link``
        data = nx.node_link_data(graph, link="edges")  # type: ignore[call-arg]
    data["nodes"] = sorted(data["nodes"], key=lambda n: n["id"])
    data["edges"] = sorted(data["edges"], key=lambda e: (e["source"], e["order"]))
    return data


def from_node_link(data: Mapping[str, Any]) -> nx.DiGraph:
    """Read a mapping written by :func:`to_node_link` back into a DiGraph.

    Raises:
        ValueError: the mapping is not a costbt tree graph of a version this code reads.
    """
    attrs = data.get("graph", {})
    if attrs.get("format") != FORMAT or attrs.get("format_version") != FORMAT_VERSION:
        raise ValueError(
            f"not a {FORMAT} version {FORMAT_VERSION} graph "
            f"(format {attrs.get('format')!r}, version {attrs.get('format_version')!r})"
        )
    try:
        graph = nx.node_link_graph(dict(data), directed=True, multigraph=False, edges="edges")
    except TypeError:  # networkx < 3.4
        graph = nx.node_link_graph(dict(data), directed=True, multigraph=False, link="edges")  # type: ignore[call-arg]
    return graph
