"""costbt's adapter for ``../shared/bench/pytrees_bench.py`` (its ``ENGINES`` table) and the bench leaves.

The leaves are the generator's: Check (SUCCESS), CheckFail (FAILURE), Work (SUCCESS), Toggle
(FAILURE, SUCCESS, … advancing only when ticked), LongWork (RUNNING ×3 then SUCCESS; a halt resets it).
Trees are built from the nested-list form through the real pipeline: IR nodes → lowering → Tree.
"""

from __future__ import annotations

from importlib.metadata import version
from typing import Any

from costbt_dsl.compile.lower import LeafFactory, class_leaf_factory
from costbt_dsl.diagnostics import SourceSpan
from costbt_dsl.ir.catalogue import Catalogue, NodeSpec
from costbt_dsl.ir.document import Node, TreeDef
from costbt_dsl.runtime.engine import Tree, build_tree
from costbt_dsl.runtime.node import ActionNode, ConditionNode, RuntimeNode
from costbt_dsl.runtime.status import FAILURE, IDLE, RUNNING, STATUS_NAMES, SUCCESS

_FLIP = SUCCESS + FAILURE


class Check(ConditionNode):
    """Always SUCCESS."""

    def execute_tick(self) -> int:
        """SUCCESS."""
        self.status = SUCCESS
        return SUCCESS


class CheckFail(ConditionNode):
    """Always FAILURE."""

    def execute_tick(self) -> int:
        """FAILURE."""
        self.status = FAILURE
        return FAILURE


class Work(ActionNode):
    """A synchronous action, always SUCCESS."""

    def execute_tick(self) -> int:
        """SUCCESS."""
        self.status = SUCCESS
        return SUCCESS


class Toggle(ConditionNode):
    """FAILURE, SUCCESS, FAILURE, … (first tick FAILURE)."""

    #: The status of the next tick.
    next_status = FAILURE

    def execute_tick(self) -> int:
        """Return the next status, then flip it (SUCCESS + FAILURE - st is the other one)."""
        st = self.next_status
        self.next_status = _FLIP - st
        self.status = st
        return st


class LongWork(ActionNode):
    """RUNNING on the first three ticks of an activation, SUCCESS on the fourth; a halt resets it."""

    n = 0

    def execute_tick(self) -> int:
        """Count ticks of this activation."""
        if self.status != RUNNING:
            self.n = 0
        self.n += 1
        st = RUNNING if self.n <= 3 else SUCCESS
        self.status = st
        return st

    def halt(self) -> None:
        """Reset the activation."""
        self.n = 0
        self.status = IDLE


LEAVES: dict[str, type[RuntimeNode]] = {
    "Check": Check,
    "CheckFail": CheckFail,
    "Work": Work,
    "Toggle": Toggle,
    "LongWork": LongWork,
}
_KINDS = {"Check": "condition", "CheckFail": "condition", "Toggle": "condition"}
_SPAN = SourceSpan("<bench>", 1, 1)
CATALOGUE = Catalogue.builtin().with_specs(
    NodeSpec(k, _KINDS.get(k, "action"), (), 0, 0, origin="custom")
    for k in LEAVES  # type: ignore[arg-type]
)


#: Leaf implementations for the bench trees.
bench_leaf_factory: LeafFactory = class_leaf_factory(LEAVES)


def to_ir(desc: list) -> Node:
    """The nested-list form ``[kind, child, …]`` as IR nodes."""
    return Node(desc[0], None, (), tuple(to_ir(c) for c in desc[1:]), _SPAN)


def build(desc: list, observers: list | None = None) -> Tree:
    """Build a runtime tree from the nested-list form."""
    return build_tree(
        {"MainTree": TreeDef("MainTree", to_ir(desc), _SPAN)},
        "MainTree",
        CATALOGUE,
        bench_leaf_factory,
        observers=observers or [],
    )


class _Counter:
    """Counts every node tick by wrapping every node's execute_tick (the counting instance only)."""

    def __init__(self, tree: Tree) -> None:
        self.n = 0
        for node in tree.nodes:
            inner = node.execute_tick

            def counted(inner: Any = inner) -> int:
                self.n += 1
                return inner()  # type: ignore[no-any-return]

            node.execute_tick = counted  # type: ignore[method-assign]
        for node in tree.nodes:
            node.prepare()


def costbt_adapter() -> dict[str, Any]:
    """The adapter record pytrees_bench.py expects. A handle is ``[tree, counter or None]``."""

    def make(desc: list) -> list[Any]:
        return [build(desc), None]

    def count_tick(handle: list[Any]) -> tuple[int, str]:
        tree: Tree = handle[0]
        if handle[1] is None:  # only the counting instance is ever wrapped
            handle[1] = _Counter(tree)
        counter: _Counter = handle[1]
        counter.n = 0
        st = tree.tick_exactly_once()
        return counter.n, STATUS_NAMES[st]

    def tick_fns(handle: list[Any]) -> dict[str, Any]:
        tree: Tree = handle[0]
        return {"tick_once": tree.tick_once, "bt_tick": tree.tick_exactly_once}

    return {
        "name": "costbt",
        "version": version("costbt"),
        "build": make,
        "tick_fns": tick_fns,
        "count_tick": count_tick,
        "modes": ["tick_once", "bt_tick"],
    }
