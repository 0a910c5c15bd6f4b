"""The tree XML BehaviorTree.CPP 4.10's ``WriteTreeToXML(tree, true, true)`` writes, from a costbt document.

FileLogger2 (``.btlog``) and the Groot2 publisher embed this text; Groot2 reads node UIDs and
subtree instance paths from it. The rules (BT.CPP 4.10.0):

* **UIDs** from 1, depth first, parents before children, every subtree instance expanded in place:
  a SubTree node takes its UID, then the nodes of the tree it opens, then its next sibling. costbt's
  lowering numbers runtime nodes the same way (``RuntimeNode.uid``), so records keyed on a runtime
  node's ``uid`` colour the right element.
* **Instance names**: ``name`` unless it is absent or equals the node's ID (the subtree ID for a
  SubTree node); then ``{ID}::{uid}``. A node's full path is its subtree instance's path, ``/``, and
  its instance name (no prefix in the main tree).
* **Subtree instances**: the main tree first (path ``""``), then each instance when the walk reaches
  its SubTree node. An instance's path is the parent instance's path, ``/``, and the SubTree node's
  ``name`` if it has one (even when it equals the subtree ID), else ``{ID}::{uid}``.
* **Elements**: ``<ID name=… _uid=… ports… conditions…/>``, the compact form; a SubTree node is
  ``<SubTree ID=… _fullpath=… _uid=… remappings…/>`` with its contents in its own ``<BehaviorTree>``.
  Ports: inputs, then outputs, each in source order; then ``_failureIf _successIf _skipIf _while``
  and ``_onSuccess _onFailure _post _onHalted``; other attributes are dropped.
* **``<TreeNodesModel>``**: every node type of the catalogue (built-ins, costbt's own, the
  document's models), sorted by ID, each with its ports; empty without ``builtin_models``.
* **Printing** as tinyxml2 prints: four spaces per level, ``/>`` for empty elements, attribute values
  with the five entities escaped, text with ``& < >``; a newline after every element.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from costbt_dsl.ir.catalogue import Catalogue, NodeSpec
from costbt_dsl.ir.document import Node, TreeDef

__all__ = ["GrootNode", "GrootSubtree", "GrootTree", "groot_tree", "node_name", "tree_xml"]

_KIND_TAGS = {
    "action": "Action",
    "condition": "Condition",
    "control": "Control",
    "decorator": "Decorator",
    "subtree": "SubTree",
}
_DIRECTION_TAGS = {"input": "input_port", "output": "output_port", "inout": "inout_port"}
_CONDITION_ORDER = ("_failureIf", "_successIf", "_skipIf", "_while", "_onSuccess", "_onFailure", "_post", "_onHalted")
_INDENT = "    "


@dataclass(frozen=True)
class GrootNode:
    """One node instance as BT.CPP numbers it: ``uid``, registration ``id``, ``full_path``, its instance's position.

    ``path`` is the same node's path in costbt's trace, which keeps a written name even when it
    equals the ID (BT.CPP then says ``ID::uid``).
    """

    uid: int
    id: str
    full_path: str
    subtree: int
    path: str


@dataclass
class GrootSubtree:
    """One subtree instance (``Tree::subtrees``): the tree ``id``, its instance ``path``, its node UIDs in order."""

    id: str
    path: str
    uids: list[int] = field(default_factory=list)


@dataclass(frozen=True)
class GrootTree:
    """The XML and the numbering BT.CPP would give the same tree."""

    xml: str
    nodes: tuple[GrootNode, ...]
    subtrees: tuple[GrootSubtree, ...]

    def by_uid(self) -> dict[int, GrootNode]:
        """Every node by UID."""
        return {n.uid: n for n in self.nodes}


def node_name(node: Node, uid: int) -> str:
    """BT.CPP's instance name: ``name`` unless absent or equal to the ID (subtree ID for SubTree), else ``ID::uid``."""
    ident = node.subtree_id if node.subtree_id is not None else node.id
    if node.name is None or node.name == ident:
        return f"{ident}::{uid}"
    return node.name


def escape_attribute(text: str) -> str:
    """An attribute value as tinyxml2 prints it (``& < > " '`` as entities)."""
    return (
        text.replace("&", "&amp;")
        .replace("<", "&lt;")
        .replace(">", "&gt;")
        .replace('"', "&quot;")
        .replace("'", "&apos;")
    )


def escape_text(text: str) -> str:
    """Element text as tinyxml2 prints it (``& < >`` as entities, quotes as they are)."""
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def _attrs(pairs: list[tuple[str, str]]) -> str:
    return "".join(f' {k}="{escape_attribute(v)}"' for k, v in pairs)


class _Builder:
    """Walks the expanded tree once, numbering nodes and collecting one element list per instance."""

    def __init__(self, trees: Mapping[str, TreeDef], catalogue: Catalogue) -> None:
        self.trees = trees
        self.catalogue = catalogue
        self.nodes: list[GrootNode] = []
        self.subtrees: list[GrootSubtree] = []
        self.bodies: list[list[str]] = []

    def instance(self, tree_id: str, path: str, stack: tuple[str, ...] = ()) -> None:
        """Add the instance of ``tree_id`` at ``path`` (appended before its contents are walked)."""
        tree = self.trees.get(tree_id)
        if tree is None or tree.root is None:
            raise ValueError(f"tree '{tree_id}' is not defined")
        position = len(self.subtrees)
        self.subtrees.append(GrootSubtree(tree_id, path))
        body: list[str] = []
        self.bodies.append(body)
        self._node(tree.root, position, path, body, 2, (*stack, tree_id))

    def _node(self, node: Node, position: int, path: str, body: list[str], depth: int, stack: tuple[str, ...]) -> None:
        uid = len(self.nodes) + 1
        prefix = f"{path}/" if path else ""
        full_path = prefix + node_name(node, uid)
        ident = node.subtree_id if node.subtree_id is not None else node.id
        costbt_path = prefix + (node.name if node.name is not None else f"{ident}::{uid}")
        self.nodes.append(GrootNode(uid, node.id, full_path, position, costbt_path))
        self.subtrees[position].uids.append(uid)
        indent = _INDENT * depth
        spec = self.catalogue.get(node.id)
        if node.subtree_id is not None or (spec is not None and spec.kind == "subtree"):
            target = node.subtree_id or ""
            if target in stack:
                raise ValueError(f"recursive subtree '{target}'")
            inner = prefix + (node.name if node.name is not None else f"{target}::{uid}")
            pairs = [("ID", target), ("_fullpath", full_path), ("_uid", str(uid))]
            pairs += [(a.name, a.value) for a in node.ports()]
            pairs += _conditions(node)
            body.append(f"{indent}<SubTree{_attrs(pairs)}/>")
            self.instance(target, inner, stack)
            return
        name = node.name if node.name is not None else node.id  # the XML's name: as written, else the ID
        pairs = [("name", name), ("_uid", str(uid)), *_ports(node, spec), *_conditions(node)]
        if not node.children:
            body.append(f"{indent}<{node.id}{_attrs(pairs)}/>")
            return
        body.append(f"{indent}<{node.id}{_attrs(pairs)}>")
        for child in node.children:
            self._node(child, position, path, body, depth + 1, stack)
        body.append(f"{indent}</{node.id}>")


def _ports(node: Node, spec: NodeSpec | None) -> list[tuple[str, str]]:
    """The written ports: inputs (and inouts) first, then outputs, each group in source order."""
    inputs: list[tuple[str, str]] = []
    outputs: list[tuple[str, str]] = []
    for a in node.ports():
        port = spec.port(a.name) if spec is not None else None
        if port is None and spec is not None and not spec.free_ports and spec.ports:
            continue  # not a port of the type: BT.CPP does not keep it
        (outputs if port is not None and port.direction == "output" else inputs).append((a.name, a.value))
    return inputs + outputs


def _conditions(node: Node) -> list[tuple[str, str]]:
    """Pre- then post-conditions, in BT.CPP's fixed order."""
    written = {a.name: a.value for a in node.scripts()}
    return [(name, written[name]) for name in _CONDITION_ORDER if name in written]


def _models(catalogue: Catalogue) -> list[str]:
    """The ``<TreeNodesModel>`` entries of every type in the catalogue, sorted by ID."""
    lines: list[str] = []
    for ident in sorted(catalogue):
        spec = catalogue[ident]
        tag = _KIND_TAGS.get(spec.kind, "Action")
        head = f'{_INDENT * 2}<{tag} ID="{escape_attribute(ident)}"'
        if not spec.ports and not spec.metadata:
            lines.append(head + "/>")
            continue
        lines.append(head + ">")
        for p in spec.ports:
            ptag = _DIRECTION_TAGS.get(p.direction, "input_port")
            pairs = [("name", p.name)]
            if p.cpp_type:
                pairs.append(("type", p.cpp_type))
            if p.default is not None:
                pairs.append(("default", p.default))
            start = f"{_INDENT * 3}<{ptag}{_attrs(pairs)}"
            lines.append(f"{start}>{escape_text(p.doc)}</{ptag}>" if p.doc else start + "/>")
        if spec.metadata:  # a model's <MetadataFields>, one <Metadata key="value"/> per entry
            lines.append(f"{_INDENT * 3}<MetadataFields>")
            lines.extend(f"{_INDENT * 4}<Metadata{_attrs([(k, v)])}/>" for k, v in spec.metadata)
            lines.append(f"{_INDENT * 3}</MetadataFields>")
        lines.append(f"{_INDENT * 2}</{tag}>")
    return lines


def groot_tree(
    trees: Mapping[str, TreeDef], main_tree: str, catalogue: Catalogue, *, builtin_models: bool = True
) -> GrootTree:
    """The XML, UIDs, paths and subtree order BT.CPP 4.10 gives ``main_tree`` (see the module docstring).

    Raises:
        ValueError: a tree is missing or a subtree is recursive (a document costbt would not run).
    """
    b = _Builder(trees, catalogue)
    b.instance(main_tree, "")
    lines = ['<root BTCPP_format="4">']
    for sub, body in zip(b.subtrees, b.bodies, strict=True):
        pairs = [("ID", sub.id), ("_fullpath", sub.path)]
        lines.append(f"{_INDENT}<BehaviorTree{_attrs(pairs)}>")
        lines.extend(body)
        lines.append(f"{_INDENT}</BehaviorTree>")
    models = _models(catalogue) if builtin_models else []
    if models:
        lines.append(f"{_INDENT}<TreeNodesModel>")
        lines.extend(models)
        lines.append(f"{_INDENT}</TreeNodesModel>")
    else:
        lines.append(f"{_INDENT}<TreeNodesModel/>")
    lines.append("</root>")
    return GrootTree("\n".join(lines) + "\n", tuple(b.nodes), tuple(b.subtrees))


def tree_xml(trees: Mapping[str, TreeDef], main_tree: str, catalogue: Catalogue, *, builtin_models: bool = True) -> str:
    """Only the XML of :func:`groot_tree`."""
    return groot_tree(trees, main_tree, catalogue, builtin_models=builtin_models).xml
