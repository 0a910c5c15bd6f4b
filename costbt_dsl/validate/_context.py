"""What every validator module needs: the document's trees, catalogues and its nodes, walked once.

:func:`make_context` computes, once per validation, the catalogue the checks read (built-ins, the
document's ``<TreeNodesModel>`` entries and, with ``allow_unknown``, a permissive spec for every
unknown ID), every tree by ID, the SubTree port models, and every tree's nodes in document order
(:class:`TreeWalk`), which all checks share instead of walking the trees again. The walks never
recurse, so a deep tree built by any front end cannot exhaust Python's stack; nor does :func:`walk`.
"""

from __future__ import annotations

from collections.abc import Collection, Iterator
from dataclasses import dataclass

from costbt_dsl.diagnostics import SourceSpan
from costbt_dsl.ir.catalogue import Catalogue, NodeSpec
from costbt_dsl.ir.document import Document, Node, PortModel, TreeDef, subtree_nodes
from costbt_dsl.validate.unknown import unknown_uses


@dataclass(frozen=True, slots=True)
class TreeWalk:
    """One tree's nodes, walked once.

    Attributes:
        tree: the tree definition.
        nodes: its nodes in document order (pre-order); empty when the tree has no root.
        depth: how deeply its nodes nest (the root node is at depth 1; 0 for an empty tree).
        calls: its SubTree calls that name a tree (``subtree_id`` set), in document order.
    """

    tree: TreeDef
    nodes: list[Node]
    depth: int
    calls: list[Node]


def tree_walk(tree: TreeDef) -> TreeWalk:
    """Walk ``tree`` once (see :class:`TreeWalk`)."""
    if tree.root is None:
        return TreeWalk(tree, [], 0, [])
    nodes, depth = subtree_nodes(tree.root)
    calls = [n for n in nodes if n.id == "SubTree" and n.subtree_id]
    return TreeWalk(tree, nodes, depth, calls)


@dataclass(frozen=True)
class Context:
    """The inputs of one validation.

    Attributes:
        document: the top-level document.
        documents: it and every included document, includes first.
        known: built-ins plus the document's node models (what BT.CPP would have registered).
        catalogue: ``known`` plus permissive specs for unknown IDs when ``allow_unknown``.
        permissive: the IDs that got a permissive spec.
        silent: the permissive IDs that the caller named as known leaves (no BT104 warning).
        allow_unknown: whether unknown IDs are accepted.
        trees: every tree by ID (a later definition replaces an earlier one, as in BT.CPP).
        subtree_models: for each ``<SubTree ID>`` model, its ports by name (several models merge).
        walks: every tree definition of every document (duplicates included) with its nodes, in
            load order.
        specs: ``catalogue`` as a plain dict (the checks look every node's ID up in it).
        known_specs: ``known`` as a plain dict.
        given: the catalogue validation was asked to check against (built-ins, registered types),
            before the document's own models and declared ROS leaves.
    """

    document: Document
    documents: tuple[Document, ...]
    known: Catalogue
    catalogue: Catalogue
    permissive: frozenset[str]
    silent: frozenset[str]
    allow_unknown: bool
    trees: dict[str, TreeDef]
    subtree_models: dict[str, dict[str, PortModel]]
    walks: tuple[TreeWalk, ...]
    specs: dict[str, NodeSpec]
    known_specs: dict[str, NodeSpec]
    given: Catalogue | None = None

    def all_trees(self) -> Iterator[TreeDef]:
        """Every tree definition of every document (duplicates included), in load order."""
        for doc in self.documents:
            yield from doc.trees

    def all_nodes(self) -> Iterator[tuple[TreeDef, Node, Node | None, int]]:
        """Every node of every tree as (tree, node, parent, depth); the root node has depth 1."""
        for tree in self.all_trees():
            if tree.root is not None:
                for node, parent, depth in walk(tree.root):
                    yield tree, node, parent, depth

    def nodes(self) -> Iterator[Node]:
        """Every node of every tree, in the order of :meth:`all_nodes`."""
        for w in self.walks:
            yield from w.nodes


def walk(root: Node) -> Iterator[tuple[Node, Node | None, int]]:
    """The nodes under ``root`` in document order (pre-order) as (node, parent, depth)."""
    stack: list[tuple[Node, Node | None, int]] = [(root, None, 1)]
    while stack:
        node, parent, depth = stack.pop()
        yield node, parent, depth
        for child in reversed(node.children):
            stack.append((child, node, depth + 1))


def make_context(
    document: Document, catalogue: Catalogue, allow_unknown: bool, known_leaves: Collection[str] = ()
) -> Context:
    """Compute the :class:`Context` of validating ``document`` against ``catalogue``.

    The document's declared ROS leaves and its node models are added to ``catalogue``
    (:meth:`~costbt_dsl.ir.catalogue.Catalogue.with_document`).
    """
    documents = tuple(document.all_documents())
    walks = tuple(tree_walk(tree) for doc in documents for tree in doc.trees)
    models = document.model_list()
    trees = document.tree_map()
    # A declared leaf with a tree's ID is not a node type (check_ros reports it, ROS404, once).
    leaves = [leaf for leaf in document.ros_leaf_list() if leaf.id not in trees]
    known = catalogue.with_document(models, leaves)
    known_specs = dict(known.items())
    uses = unknown_uses((n for w in walks for n in w.nodes), trees, known_specs)
    silent = uses.named(known_leaves) if known_leaves else set()
    permissive = uses.permissive_specs(known, None if allow_unknown else silent)
    subtree_models: dict[str, dict[str, PortModel]] = {}
    for model in models:
        if model.kind == "subtree":
            ports = subtree_models.setdefault(model.id, {})
            for port in model.ports:
                ports[port.name] = port
    full = known.with_specs(permissive)
    return Context(
        document=document,
        documents=documents,
        known=known,
        catalogue=full,
        permissive=frozenset(s.id for s in permissive),
        silent=frozenset(silent),
        allow_unknown=allow_unknown,
        trees=trees,
        subtree_models=subtree_models,
        walks=walks,
        specs=dict(full.items()),
        known_specs=known_specs,
        given=catalogue,
    )


def where(span: SourceSpan) -> str:
    """``path:line:col`` of a span, for messages that refer to another place."""
    return f"{span.path}:{span.line}:{span.column}"


__all__ = ["Context", "TreeWalk", "make_context", "tree_walk", "walk", "where"]
