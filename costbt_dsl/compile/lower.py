"""Lowering: validated IR → runtime node objects.

The runtime never parses: ports are compiled into :class:`~costbt_dsl.runtime.node.Port` objects
(literal values converted once, ``{key}`` references declared on the right blackboard as BT.CPP
does at construction), scripts are compiled, SubTree instances get their own blackboards with the
remapping of their element (reference §A.6, §A.7). Built-in node classes come from
:mod:`costbt_dsl.runtime.registry`; everything else from the backend's leaf factory.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass, field
from typing import Protocol

from costbt_dsl.diagnostics import SourceSpan
from costbt_dsl.frontends._construct import paused_gc
from costbt_dsl.ir.catalogue import Catalogue, NodeSpec, PortSpec
from costbt_dsl.ir.document import AUTOREMAP, SCRIPT_ATTRIBUTES, Node, NodeModel, TreeDef
from costbt_dsl.runtime.blackboard import EMPTY, Blackboard
from costbt_dsl.runtime.convert import ConversionError, convert, parse_bool, typed_literal
from costbt_dsl.runtime.node import (
    CompiledScript,
    NodeRuntimeError,
    Port,
    RuntimeNode,
    TreeContext,
    install_conditions,
)

MAX_DEPTH = 256
_REF_RE = re.compile(r"\A\s*\{\s*([^{}]*?)\s*\}\s*\Z")


def blackboard_key(text: str, port_name: str) -> str | None:
    """The key of a ``{key}`` reference (``{=}`` and ``=`` name the port itself), or None for literals."""
    if text.strip() == "=":
        return port_name
    m = _REF_RE.match(text)
    if m is None:
        return None
    key = m.group(1)
    return port_name if key == "=" else key


class LeafFactory(Protocol):
    """What a backend supplies: runtime nodes for the leaf types it implements."""

    def __call__(
        self,
        spec: NodeSpec,
        ctx: TreeContext,
        name: str,
        path: str,
        bb: Blackboard,
        ports: dict[str, Port],
        span: SourceSpan,
    ) -> RuntimeNode | None:
        """Return a node for ``spec`` (None when the backend does not implement it)."""
        ...


#: Leaf runtime classes by node ID; each is built as ``cls(ctx, name, node_id, path, bb, ports, (), span)``.
LeafClasses = Mapping[str, type[RuntimeNode]]


ScriptCompiler = Callable[[str], CompiledScript]


@dataclass
class LoweringResult:
    """The root of the built tree and every node in creation order (uids are 1-based positions)."""

    root: RuntimeNode
    nodes: list[RuntimeNode] = field(default_factory=list)


def setup_failure(node_id: str, exc: BaseException) -> str:
    """The message for a node whose ``setup()`` raised ``exc``, with the user's file and line."""
    from costbt_dsl.runtime.user_code import user_frame

    where = user_frame(exc.__traceback__)
    at = f" (at {where.path}:{where.line})" if where is not None else ""
    return f"'{node_id}' could not be set up: {type(exc).__name__}: {exc}{at}"


class LoweringError(Exception):
    """The IR cannot be lowered (should have been caught by the validator); carries the span."""

    def __init__(self, message: str, span: SourceSpan | None) -> None:
        super().__init__(message)
        self.message = message
        self.span = span


def class_leaf_factory(classes: LeafClasses, services: Mapping[str, object] | None = None) -> LeafFactory:
    """A leaf factory that builds ``classes[spec.id]`` and declines every other ID (returns None).

    ``services`` are put into ``ctx.services`` before a leaf is built, so that its ``setup()`` finds
    them. A :class:`~costbt_dsl.runtime.node.NodeRuntimeError` raised while building a leaf (a
    required port is missing) becomes a :class:`LoweringError` at the node's span (``BLD001``).
    """
    shared = dict(services or {})

    def factory(
        spec: NodeSpec,
        ctx: TreeContext,
        name: str,
        path: str,
        bb: Blackboard,
        ports: dict[str, Port],
        span: SourceSpan,
    ) -> RuntimeNode | None:
        cls = classes.get(spec.id)
        if cls is None:
            return None
        if shared:
            ctx.services.update(shared)
        try:
            return cls(ctx, name, spec.id, path, bb, ports, (), span)
        except NodeRuntimeError as exc:
            raise LoweringError(exc.message, span) from None

    return factory


class Lowering:
    """Builds runtime nodes for one tree instance graph.

    Args:
        trees: every tree definition by ID.
        catalogue: node specs (built-in, costbt, custom, permissive).
        classes: node ID → runtime class for built-in and costbt nodes.
        leaf_factory: the backend's factory for every other ID.
        ctx: the tree context shared by all nodes.
        compile_script: compiles a script source.
        subtree_models: ``<TreeNodesModel>`` SubTree entries by tree ID (port defaults).
        leaf_first: instance names or IDs of leaves that ``leaf_factory`` builds even when a class is
            registered for their ID (a dry-run script's leaves stand in for a user's nodes).
    """

    def __init__(
        self,
        trees: Mapping[str, TreeDef],
        catalogue: Catalogue,
        classes: Mapping[str, type[RuntimeNode]],
        leaf_factory: LeafFactory,
        ctx: TreeContext,
        compile_script: ScriptCompiler,
        subtree_models: Mapping[str, NodeModel] | None = None,
        leaf_first: Collection[str] = (),
    ) -> None:
        self.trees = trees
        self.catalogue = catalogue
        self.classes = classes
        self.leaf_factory = leaf_factory
        self.ctx = ctx
        self.compile_script = compile_script
        self.subtree_models = dict(subtree_models or {})
        self.nodes: list[RuntimeNode] = []
        # Looked up once per node: plain dicts (a Catalogue is a Mapping, whose get() is slower).
        self._specs: dict[str, NodeSpec] = dict(catalogue.items())
        self._classes: dict[str, type[RuntimeNode]] = dict(classes.items())
        self._leaf_first = frozenset(leaf_first)

    def build(self, tree_id: str) -> LoweringResult:
        """Build the tree ``tree_id`` on the context's root blackboard."""
        tree = self.trees.get(tree_id)
        if tree is None or tree.root is None:
            raise LoweringError(f"tree '{tree_id}' is not defined", None)
        with paused_gc():  # see costbt_dsl.frontends._construct: a node's worth of objects per node
            root = self._node(tree.root, self.ctx.root_blackboard, "", (tree_id,))
        return LoweringResult(root, self.nodes)

    # -------------------------------------------------------------------------------------
    def _node(self, node: Node, bb: Blackboard, prefix: str, stack: tuple[str, ...]) -> RuntimeNode:
        # The hot path (one call per node instance): the per-node work is kept to what depends on
        # the node; nodes without attributes skip the port and script compilation entirely. The
        # nesting limit is checked where ``stack`` grows, in _subtree.
        spec = self._specs.get(node.id)
        if spec is None:
            raise LoweringError(f"unknown node ID '{node.id}'", node.span)
        nodes = self.nodes
        uid = len(nodes) + 1
        nodes.append(None)  # type: ignore[arg-type]  # reserve the uid in creation order
        name = node.name
        if name is not None:
            path = prefix + name
        else:
            name = node.subtree_id if node.subtree_id is not None else node.id  # Node.instance_name
            path = f"{prefix}{name}::{uid}"
        if spec.kind == "subtree":
            rt = self._subtree(node, spec, bb, path, name, stack)
        else:
            ports = self._ports(node, spec, bb) if node.attributes or spec.ports else {}
            cls = self._classes.get(spec.id)
            if cls is not None and self._leaf_first and spec.origin == "custom" and not node.children:
                if name in self._leaf_first or spec.id in self._leaf_first:
                    cls = None
            if cls is not None:
                children = [self._node(c, bb, prefix, stack) for c in node.children] if node.children else []
                try:
                    rt = cls(self.ctx, name, spec.id, path, bb, ports, children, node.span)
                except NodeRuntimeError as exc:
                    raise LoweringError(exc.message, node.span) from None
                except Exception as exc:  # a user's setup() raised: located in their code
                    raise LoweringError(setup_failure(spec.id, exc), node.span) from exc
            else:
                if node.children:
                    raise LoweringError(f"'{spec.id}' has no implementation that takes children", node.span)
                made = self.leaf_factory(spec, self.ctx, name, path, bb, ports, node.span)
                if made is None:
                    raise LoweringError(
                        f"no implementation for node type '{spec.id}': register one in Python (Factory.register), "
                        "load a node package (--nodes), or run on a backend that provides it",
                        node.span,
                    )
                rt = made
        rt.uid = uid
        rt.span = node.span
        nodes[uid - 1] = rt
        if node.attributes:
            self._scripts(node, rt)
        return rt

    def _scripts(self, node: Node, rt: RuntimeNode) -> None:
        scripts: dict[str, CompiledScript] = {}
        for a in node.attributes:
            if a.name in SCRIPT_ATTRIBUTES:
                try:
                    scripts[a.name] = self.compile_script(a.value)
                except ValueError as exc:
                    raise LoweringError(f"{a.name}: {exc}", a.span) from None
        if scripts:
            install_conditions(rt, scripts)

    def _ports(self, node: Node, spec: NodeSpec, bb: Blackboard) -> dict[str, Port]:
        attributes = node.ports()
        written = {a.name: a for a in attributes}
        ports: dict[str, Port] = {}
        specs: list[PortSpec] = list(spec.ports)
        known = {p.name for p in specs}
        for a in attributes:
            if a.name not in known:  # permissive nodes: every attribute is an untyped port
                specs.append(PortSpec(a.name, "inout", "any", None))
        for p in specs:
            attr = written.get(p.name)
            text = attr.value if attr is not None else p.default
            ports[p.name] = self._port(p, text, bb, attr.span if attr is not None else node.span)
        return ports

    def _port(self, p: PortSpec, text: str | None, bb: Blackboard, span: SourceSpan) -> Port:
        if text is None:
            return Port(p.name, p.type, bb)
        key = blackboard_key(text, p.name)
        if key is not None:
            if key:
                bb.declare(key, p.type)
            return Port(p.name, p.type, bb, key=key, text=text)
        try:
            value = convert(text, p.type)
        except ConversionError as exc:
            raise LoweringError(f"port '{p.name}': {exc}", span) from None
        return Port(p.name, p.type, bb, value=value, text=text)

    def _subtree(
        self, node: Node, spec: NodeSpec, bb: Blackboard, path: str, name: str, stack: tuple[str, ...]
    ) -> RuntimeNode:
        target = node.subtree_id or ""
        if target in stack:
            raise LoweringError(f"recursive subtree '{target}'", node.span)
        tree = self.trees.get(target)
        if tree is None or tree.root is None:
            raise LoweringError(f"subtree '{target}' is not defined", node.span)
        auto_attr = node.attribute(AUTOREMAP)
        autoremap = False
        if auto_attr is not None:
            try:
                autoremap = parse_bool(auto_attr.value)
            except ConversionError as exc:
                raise LoweringError(f"_autoremap: {exc}", auto_attr.span) from None
        remapping: dict[str, str] = {}
        literals: dict[str, object] = {}
        written = {a.name: a.value for a in node.ports()}
        model = self.subtree_models.get(target)
        if model is not None and not autoremap:
            for mp in model.ports:
                if mp.name not in written and mp.default is not None:
                    written[mp.name] = mp.default
        for internal, value in written.items():
            key = blackboard_key(value, internal)
            if key is not None:
                if key:
                    remapping[internal] = key
            else:
                literals[internal] = typed_literal(value)
        child_bb = bb.child(remapping, autoremap)
        for k, v in literals.items():
            child_bb.set(k, v)
        from costbt_dsl.runtime.subtree import SubTreeNode

        inner = stack + (target,)
        if len(inner) > MAX_DEPTH:
            raise LoweringError(f"subtree nesting deeper than {MAX_DEPTH}", tree.root.span)
        root = self._node(tree.root, child_bb, path + "/", inner)
        return SubTreeNode(self.ctx, name, "SubTree", path, bb, {}, [root], node.span, target)


def lower(
    trees: Mapping[str, TreeDef],
    main_tree: str,
    catalogue: Catalogue,
    leaf_factory: LeafFactory,
    ctx: TreeContext,
    compile_script: ScriptCompiler,
    subtree_models: Mapping[str, NodeModel] | None = None,
    classes: Mapping[str, type[RuntimeNode]] | None = None,
    leaf_first: Collection[str] = (),
) -> LoweringResult:
    """Build the runtime nodes of ``main_tree`` (see :class:`Lowering`).

    ``classes`` defaults to the built-in nodes' classes; a factory passes those plus its registrations.
    """
    if classes is None:
        from costbt_dsl.runtime.registry import builtin_node_classes

        classes = builtin_node_classes()
    lowering = Lowering(trees, catalogue, classes, leaf_factory, ctx, compile_script, subtree_models, leaf_first)
    return lowering.build(main_tree)


__all__ = [
    "EMPTY",
    "LeafClasses",
    "LeafFactory",
    "Lowering",
    "LoweringError",
    "LoweringResult",
    "blackboard_key",
    "class_leaf_factory",
    "lower",
]
