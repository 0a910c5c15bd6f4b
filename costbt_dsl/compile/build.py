"""From a loaded document to a ready :class:`~costbt_dsl.runtime.engine.Tree` (what backends call).

:func:`build_program` takes any leaf factory; :func:`build_with_leaves` the common case, a table of
leaf classes that share the backend's objects through ``ctx.services``. Such leaves find those
objects with :func:`leaf_service` and their required ports with :func:`required_port`, both in
``setup()``, so that a leaf of another backend or a missing port is a located ``BLD001``.
"""

from __future__ import annotations

from collections.abc import Collection, Iterable, Mapping
from typing import TYPE_CHECKING, TypeVar

from costbt_dsl.compile.lower import LeafClasses, LeafFactory, LoweringError, class_leaf_factory
from costbt_dsl.diagnostics import DiagnosticError, SourceSpan, error
from costbt_dsl.ir.document import Document
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.clock import Clock
from costbt_dsl.runtime.engine import Tree, build_tree
from costbt_dsl.runtime.node import Observer, Port, RuntimeNode

if TYPE_CHECKING:
    from costbt_dsl.loader import Loaded

S = TypeVar("S")


def build_program(
    loaded: Loaded,
    leaf_factory: LeafFactory,
    *,
    clock: Clock | None = None,
    blackboard: Blackboard | None = None,
    observers: Iterable[Observer] = (),
    classes: Mapping[str, type[RuntimeNode]] | None = None,
    leaf_first: Collection[str] = (),
    services: Mapping[str, object] | None = None,
) -> Tree:
    """Build the main tree of a loaded, valid document.

    ``classes`` (node ID → class; default: the built-ins) and ``leaf_first`` are the lowering's
    (:class:`~costbt_dsl.compile.lower.Lowering`); :meth:`costbt_dsl.Factory.build` passes its registrations.
    ``services`` are in the tree context's ``services`` before any node is built.

    Raises:
        DiagnosticError: the document has errors, no main tree, or cannot be built (code ``BLD001``).
    """
    doc = loaded.document
    if doc is None or not loaded.ok or loaded.main_tree is None:
        where = SourceSpan(doc.path if doc is not None else "<input>", 1, 1)  # the file, not "<input>"
        raise DiagnosticError(
            loaded.diagnostics or [error("BLD001", "no main tree to run: the document defines no tree", where)]
        )
    models = {m.id: m for m in doc.model_list() if m.kind == "subtree"}
    try:
        tree = build_tree(
            doc.tree_map(),
            loaded.main_tree,
            loaded.catalogue,
            leaf_factory,
            clock=clock,
            blackboard=blackboard,
            observers=observers,
            subtree_models=models,
            classes=classes,
            leaf_first=leaf_first,
            services=services,
        )
    except LoweringError as exc:
        span = exc.span or doc.span
        raise DiagnosticError([error("BLD001", exc.message, span)]) from None
    if doc.task_list():
        install_cost_model(tree, doc)
    return tree


def build_with_leaves(
    loaded: Loaded,
    leaves: LeafClasses,
    services: Mapping[str, object] | None = None,
    *,
    clock: Clock | None = None,
    blackboard: Blackboard | None = None,
    observers: Iterable[Observer] = (),
) -> Tree:
    """:func:`build_program` with the leaf classes ``leaves`` sharing ``services``.

    The services are in ``ctx.services`` while the leaves are built and in the tree's context
    afterwards (also when the tree has none of the leaves).

    Raises:
        DiagnosticError: as :func:`build_program` (a leaf's missing port included).
    """
    factory = class_leaf_factory(leaves, services)
    tree = build_program(loaded, factory, clock=clock, blackboard=blackboard, observers=observers)
    tree.ctx.services.update(services or {})
    return tree


def leaf_service(node: RuntimeNode, key: str, kind: type[S], backend: str) -> S:
    """The ``kind`` object a backend shares with its leaves under ``ctx.services[key]``.

    Raises:
        NodeRuntimeError: it is not there: ``node`` is a leaf of ``backend`` built by another backend.
    """
    found = node.ctx.services.get(key)
    if not isinstance(found, kind):
        raise node.fail(f"'{node.id}' is a {backend} leaf and runs only on the {backend} backend")
    return found


def required_port(node: RuntimeNode, name: str) -> Port:
    """The port ``name`` of ``node``, which must be set.

    Raises:
        NodeRuntimeError: the node has no such port, or it is not set.
    """
    port = node.ports.get(name)
    if port is None or not port.is_set:
        raise node.fail(f"'{node.id}' needs the port '{name}'")
    return port


def install_cost_model(tree: Tree, doc: Document) -> None:
    """Evaluate the document's cost model before every root tick (SPEC.md §5) and report ``costs``.

    The evaluator writes ``task_costs``, ``task_cost_terms`` and ``cost_weights`` to the root
    blackboard; the ``costs`` trace event carries the same values.
    """
    from costbt_dsl.cost import CostEvaluator

    evaluator = CostEvaluator.from_document(doc, check=False)
    bb = tree.blackboard
    ctx = tree.ctx

    def evaluate_costs() -> None:
        result = evaluator.evaluate(bb)
        events = ctx.events
        if events is not None:
            events(
                "costs",
                weights=result.weights.as_dict(),
                costs=result.task_costs,
                terms=result.task_cost_terms,
            )

    tree.pre_tick.append(evaluate_costs)
