"""Build runtime trees from Python in tests, without any front end.

Example::

    tree, rec = build(
        node("Sequence", node("A"), node("B")),
        leaves={"A": ["SUCCESS"], "B": ["RUNNING", "SUCCESS"]},
    )
    assert rec.tick(tree, "exactly-once") == ("RUNNING", ["A:SUCCESS", "B:RUNNING"], [])

Node IDs that the catalogue does not know become scripted leaves (by name, else by ID; actions
unless scripted as ``{"kind": "condition", ...}``); unscripted ones return ``default``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

from costbt_dsl.diagnostics import SourceSpan
from costbt_dsl.ir.catalogue import Catalogue, NodeSpec
from costbt_dsl.ir.document import Attribute, Node, TreeDef
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.clock import Clock, VirtualClock
from costbt_dsl.runtime.engine import Tree, build_tree
from costbt_dsl.testing.recorder import Recorder
from costbt_dsl.testing.scripted import LeafScript, scripted_leaf_factory

_SPAN = SourceSpan("<test>", 1, 1)

LeafSpec = Sequence[str] | Mapping[str, object]

#: The leaf implementation :func:`build` uses when none is given (the semantics tests run every one).
DEFAULT_LEAF_IMPL = "scripted"


def node(node_id: str, *children: Node, name: str | None = None, **attrs: object) -> Node:
    """An IR node; keyword arguments become attributes (``_skipIf=...`` included)."""
    attributes = tuple(Attribute(k, _text(v), _SPAN) for k, v in attrs.items())
    return Node(node_id, name, attributes, tuple(children), _SPAN)


def subtree(tree_id: str, name: str | None = None, **attrs: object) -> Node:
    """An IR ``<SubTree ID=tree_id …/>`` node."""
    attributes = tuple(Attribute(k, _text(v), _SPAN) for k, v in attrs.items())
    return Node("SubTree", name, attributes, (), _SPAN, subtree_id=tree_id)


def _text(v: object) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


def leaf_script(spec: LeafSpec) -> LeafScript:
    """A LeafScript from ``["RUNNING", "SUCCESS"]`` or ``{"kind": ..., "returns": [...], "cycle": ...}``."""
    if isinstance(spec, Mapping):
        returns = spec.get("returns", ["SUCCESS"])
        assert isinstance(returns, Sequence)
        return LeafScript.of([str(r) for r in returns], str(spec.get("kind", "action")), bool(spec.get("cycle", False)))
    return LeafScript.of(list(spec))


def _collect_ids(n: Node, out: set[str]) -> None:
    out.add(n.id)
    for c in n.children:
        _collect_ids(c, out)


def build(
    root: Node,
    *,
    leaves: Mapping[str, LeafSpec] | None = None,
    trees: Mapping[str, Node] | None = None,
    default: str = "SUCCESS",
    blackboard: Blackboard | None = None,
    clock: Clock | None = None,
    record: bool = True,
    leaf_impl: str | None = None,
) -> tuple[Tree, Recorder]:
    """Build a tree whose unknown leaves are scripted; returns the tree and its event recorder.

    ``leaf_impl`` (default :data:`DEFAULT_LEAF_IMPL`): ``scripted`` for the built-in scripted leaves,
    ``sync`` or ``stateful`` for the same scripts played by nodes written with the public API
    (:mod:`costbt_dsl.testing.standins`).
    """
    leaves = dict(leaves or {})
    tree_defs = {"MainTree": TreeDef("MainTree", root, _SPAN)}
    for tid, troot in (trees or {}).items():
        tree_defs[tid] = TreeDef(tid, troot, _SPAN)
    catalogue = Catalogue.builtin()
    ids: set[str] = set()
    for t in tree_defs.values():
        if t.root is not None:
            _collect_ids(t.root, ids)
    catalogue = catalogue.with_specs(
        NodeSpec(i, "action", (), 0, 0, origin="custom") for i in sorted(ids) if i not in catalogue
    )
    default_script = LeafScript.of([default])

    def script_for(spec: NodeSpec, name: str) -> LeafScript:
        raw = leaves.get(name, leaves.get(spec.id))
        return leaf_script(raw) if raw is not None else default_script

    def script_by_name(name: str, node_id: str) -> LeafScript:
        raw = leaves.get(name, leaves.get(node_id))
        return leaf_script(raw) if raw is not None else default_script

    recorder = Recorder()
    impl = leaf_impl or DEFAULT_LEAF_IMPL
    classes = None
    if impl != "scripted":  # the same scripts played by nodes written with the public API
        from costbt_dsl.runtime.registry import builtin_node_classes
        from costbt_dsl.testing.standins import standin_factory

        classes = builtin_node_classes()
        classes.update(
            standin_factory(_scripts_by_id(tree_defs, catalogue, script_for), script_by_name, impl).node_classes()
        )
    tree = build_tree(
        tree_defs,
        "MainTree",
        catalogue,
        scripted_leaf_factory(script_for),
        clock=clock if clock is not None else VirtualClock(),
        blackboard=blackboard,
        observers=[recorder] if record else [],
        classes=classes,
    )
    return tree, recorder


def _scripts_by_id(
    trees: Mapping[str, TreeDef], catalogue: Catalogue, script_for: Callable[[NodeSpec, str], LeafScript]
) -> dict[str, LeafScript]:
    """For every scripted leaf ID: a script standing for all its instances (a condition if any is one;
    with RUNNING if any instance's script has it)."""
    out: dict[str, LeafScript] = {}
    stack = [t.root for t in trees.values() if t.root is not None]
    while stack:
        n = stack.pop()
        stack.extend(n.children)
        spec = catalogue[n.id]
        if spec.origin != "custom":
            continue
        script = script_for(spec, n.name if n.name is not None else n.id)
        old = out.get(n.id)
        if old is None:
            out[n.id] = script
        else:
            kind = "condition" if "condition" in (old.kind, script.kind) else "action"
            out[n.id] = LeafScript(kind, old.returns + script.returns)
    return out
