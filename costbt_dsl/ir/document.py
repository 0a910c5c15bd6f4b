"""The one intermediate representation behind every syntax.

Front ends (XML, and later YAML and the DSL) build these frozen dataclasses; nothing after the
front ends sees XML elements or parse trees. Every object carries the :class:`SourceSpan` it
came from so that validators and the runtime can point at the user's text.

Attributes of a node are kept exactly as written, in source order (:class:`Attribute`); the
classification into ports, pre/post-condition scripts and editor metadata follows
BehaviorTree.CPP's rules (``reference/btcpp-v4-semantics.md`` §A.5) and is computed by
:meth:`Node.ports`, :meth:`Node.scripts` and :meth:`Node.meta`.
"""

from __future__ import annotations

import re
from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Literal

from costbt_dsl.diagnostics import SourceSpan
from costbt_dsl.ir.ros import RosLeaf, RosSettings
from costbt_dsl.ir.tasks import CostModel, Task, WeightSchedule

#: Pre/post-condition attributes, in the order BT.CPP evaluates the pre-conditions.
PRE_CONDITIONS: tuple[str, ...] = ("_failureIf", "_successIf", "_skipIf", "_while")
POST_CONDITIONS: tuple[str, ...] = ("_onSuccess", "_onFailure", "_onHalted", "_post")
SCRIPT_ATTRIBUTES: frozenset[str] = frozenset(PRE_CONDITIONS + POST_CONDITIONS)
AUTOREMAP = "_autoremap"

#: How a node element was written in XML: ``<Sequence>`` (compact) or ``<Control ID="Sequence">``.
NodeSyntax = Literal["compact", "explicit"]
#: The wrapper tags of the explicit syntax.
EXPLICIT_TAGS: tuple[str, ...] = ("Action", "Condition", "Control", "Decorator", "SubTree")

Kind = Literal["action", "condition", "control", "decorator", "subtree"]
PortDirection = Literal["input", "output", "inout"]


_FORBIDDEN_NAME_CHARS = frozenset(" \t\r\n<>&\"'/\\:*?|.")
#: A character BT.CPP forbids in names: one of :data:`_FORBIDDEN_NAME_CHARS` or a control character.
_FORBIDDEN_NAME_CHAR = re.compile(r"[\x00-\x1f <>&\"'/\\:*?|.]")

# Names repeat a lot (a tree uses a few IDs and port names thousands of times): the rules are cached
# per string. The caches are bounded, so a file full of distinct names cannot grow them without limit.
_NAME_CACHE_SIZE = 4096


@lru_cache(maxsize=_NAME_CACHE_SIZE)
def is_port_name(name: str) -> bool:
    """BT.CPP's port-name rule: starts with an ASCII letter and has no forbidden character."""
    if not name or not ("a" <= name[0].lower() <= "z"):
        return False
    return _FORBIDDEN_NAME_CHAR.search(name) is None


@lru_cache(maxsize=_NAME_CACHE_SIZE)
def is_model_name(name: str) -> bool:
    """BT.CPP 4.8.4+ rule for tree and model IDs (non-empty, not ``Root``, no forbidden character)."""
    if not name or name in ("Root", "root"):
        return False
    return _FORBIDDEN_NAME_CHAR.search(name) is None


@dataclass(frozen=True, slots=True)
class Attribute:
    """One attribute exactly as written: name, raw value and where it is."""

    name: str
    value: str
    span: SourceSpan


@dataclass(frozen=True, slots=True)
class Node:
    """One node element of a tree.

    Attributes:
        id: the registered node ID (``Sequence``, ``MyAction``; ``SubTree`` for subtree calls).
        name: the instance name (``name`` attribute) or None when absent (BT.CPP then uses the ID).
        attributes: every other attribute (ports, scripts, metadata), in source order.
        children: child nodes, in order.
        span: the element's start tag.
        syntax: compact or explicit element syntax.
        tag: the element name as written (``Sequence``, or ``Action``/``Condition``/... when explicit).
        subtree_id: for SubTree nodes, the referenced tree ID.
        comments_before: comments between the previous sibling (or the parent's start tag) and this node.
        comments_inside: comments after the last child, before the end tag.
    """

    id: str
    name: str | None
    attributes: tuple[Attribute, ...]
    children: tuple[Node, ...]
    span: SourceSpan
    syntax: NodeSyntax = "compact"
    tag: str = ""
    subtree_id: str | None = None
    comments_before: tuple[str, ...] = ()
    comments_inside: tuple[str, ...] = ()

    @property
    def instance_name(self) -> str:
        """The name BT.CPP shows for this node: ``name`` if given, else the ID (the tree ID for SubTree)."""
        if self.name is not None:
            return self.name
        return self.subtree_id if self.subtree_id is not None else self.id

    def attribute(self, name: str) -> Attribute | None:
        """The attribute named ``name``, if written."""
        for a in self.attributes:
            if a.name == name:
                return a
        return None

    def ports(self) -> tuple[Attribute, ...]:
        """Attributes that are port assignments (or, for SubTree, remappings)."""
        if not self.attributes:
            return ()
        return tuple([a for a in self.attributes if is_port_name(a.name)])

    def scripts(self) -> tuple[Attribute, ...]:
        """Pre/post-condition script attributes (``_skipIf`` …), in source order."""
        if not self.attributes:
            return ()
        return tuple([a for a in self.attributes if a.name in SCRIPT_ATTRIBUTES])

    def meta(self) -> tuple[Attribute, ...]:
        """Non-port attributes that execution ignores (``_description``, ``_uid``, invalid names …)."""
        if not self.attributes:
            return ()
        return tuple(
            a
            for a in self.attributes
            if not is_port_name(a.name) and a.name not in SCRIPT_ATTRIBUTES and a.name != AUTOREMAP
        )


def subtree_nodes(root: Node) -> tuple[list[Node], int]:
    """Every node under ``root`` (``root`` first) in document order, and how deeply they nest.

    The depth counts ``root`` as 1. The walk keeps its own stack, so no tree is too deep for it.
    """
    out = [root]
    append = out.append
    stack: list[Iterator[Node]] = []
    it = iter(root.children)
    deepest = 2 if root.children else 1
    while True:
        for child in it:
            append(child)
            if child.children:
                stack.append(it)
                it = iter(child.children)
                if len(stack) + 2 > deepest:
                    deepest = len(stack) + 2
                break
        else:
            if not stack:
                return out, deepest
            it = stack.pop()


@dataclass(frozen=True, slots=True)
class TreeDef:
    """A ``<BehaviorTree>``: an ID and one root node.

    ``root`` is None only when the source had no child element (the front end reports it).
    ``implicit_id`` is True when the ID was not written and BT.CPP's ``BehaviorTree_N`` name was used.
    """

    id: str
    root: Node | None
    span: SourceSpan
    attributes: tuple[Attribute, ...] = ()
    implicit_id: bool = False
    comments_before: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class PortModel:
    """A port declared in a ``<TreeNodesModel>`` entry."""

    name: str
    direction: PortDirection
    type: str | None
    default: str | None
    description: str
    span: SourceSpan


@dataclass(frozen=True, slots=True)
class NodeModel:
    """A ``<TreeNodesModel>`` entry: a custom node type (or a SubTree's ports) declared for editors."""

    kind: Kind
    id: str
    ports: tuple[PortModel, ...]
    span: SourceSpan
    editable: bool = False
    metadata: tuple[tuple[str, str], ...] = ()
    attributes: tuple[Attribute, ...] = ()
    comments_before: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Include:
    """An ``<include path=…>``; ``document`` is the loaded file (None if it could not be loaded)."""

    path: str
    span: SourceSpan
    ros_pkg: str | None = None
    resolved_path: str | None = None
    document: Document | None = None
    comments_before: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class Document:
    """One source file: its trees, node models and includes.

    Attributes:
        path: the file's path as given.
        format_version: the ``BTCPP_format`` value, or None when absent (v3).
        main_tree: the ``main_tree_to_execute`` attribute, or None.
        trees: the ``<BehaviorTree>`` elements, in order.
        models: the ``<TreeNodesModel>`` entries, in order.
        includes: the ``<include>`` elements, in order, each with its loaded document.
        span: the root element.
        attributes: other attributes of ``<root>``, in order.
        main_tree_span: where ``main_tree_to_execute`` is written, or None.
        comments_before: comments before the document's root: before ``<root>`` in XML (after the XML
            declaration), before the ``root`` header of a ``.cbt`` file, the top-level ``comments`` of YAML.
        comments_before_models: comments directly before ``<TreeNodesModel>`` (Groot writes one).
        comments_end: comments after the last child of ``<root>``.
        source_syntax: which front end built it (``xml``).
        tasks: the paper's tasks (costbt extension), in order.
        cost_model: which cost terms, ε and ergonomics method (costbt extension), if given.
        schedule: the weight schedule (costbt extension), if given.
        ros_leaves: the ROS leaves declared in the document (costbt extension, :mod:`costbt_dsl.ir.ros`).
        ros_settings: where the document's ROS interface files are and which distribution, if given.
    """

    path: str
    format_version: str | None
    main_tree: str | None
    trees: tuple[TreeDef, ...]
    models: tuple[NodeModel, ...]
    includes: tuple[Include, ...]
    span: SourceSpan
    attributes: tuple[Attribute, ...] = ()
    main_tree_span: SourceSpan | None = None
    comments_before: tuple[str, ...] = ()
    comments_before_models: tuple[str, ...] = ()
    comments_end: tuple[str, ...] = ()
    source_syntax: str = "xml"
    has_models_element: bool = field(default=False)
    tasks: tuple[Task, ...] = ()
    cost_model: CostModel | None = None
    schedule: WeightSchedule | None = None
    ros_leaves: tuple[RosLeaf, ...] = ()
    ros_settings: RosSettings | None = None

    def all_documents(self) -> list[Document]:
        """This document and every included document, depth first, includes before their includer."""
        seen: set[int] = set()
        out: list[Document] = []

        def visit(doc: Document) -> None:
            if id(doc) in seen:
                return
            seen.add(id(doc))
            for inc in doc.includes:
                if inc.document is not None:
                    visit(inc.document)
            out.append(doc)

        visit(self)
        return out

    def tree_map(self) -> dict[str, TreeDef]:
        """Every tree by ID; included trees first, so a later definition overwrites (as BT.CPP does)."""
        trees: dict[str, TreeDef] = {}
        for doc in self.all_documents():
            for t in doc.trees:
                trees[t.id] = t
        return trees

    def task_list(self) -> list[Task]:
        """Every task of this document and its includes (included first)."""
        return [t for doc in self.all_documents() for t in doc.tasks]

    def ros_leaf_list(self) -> list[RosLeaf]:
        """Every declared ROS leaf of this document and its includes (included first)."""
        return [leaf for doc in self.all_documents() for leaf in doc.ros_leaves]

    def model_list(self) -> list[NodeModel]:
        """Every node model of this document and its includes."""
        return [m for doc in self.all_documents() for m in doc.models]
