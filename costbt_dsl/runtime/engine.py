"""The executable tree and BT.CPP's tree-ticking API (reference §0.5, §0.6).

:class:`Tree` owns the root node, the context (clock, wake-up flag, root blackboard) and every
node. ``tick_exactly_once`` is ``tickExactlyOnce``; ``tick_once`` is ``tickOnce`` (re-tick at once
while a node emitted a wake-up during a RUNNING tick); ``halt_tree`` is ``haltTree``.
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Iterable, Mapping

from costbt_dsl.ir.catalogue import Catalogue
from costbt_dsl.ir.document import NodeModel, TreeDef
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.clock import Clock, VirtualClock
from costbt_dsl.runtime.node import Observer, RuntimeNode, TreeContext, instrument
from costbt_dsl.runtime.status import FAILURE, IDLE, RUNNING, SUCCESS

TICK_MODES = ("once", "exactly-once")


class Tree:
    """A built tree, ready to tick.

    Args:
        root: the root node.
        ctx: the shared context.
        nodes: every node, in creation order (``uid`` = position + 1).
    """

    def __init__(self, root: RuntimeNode, ctx: TreeContext, nodes: list[RuntimeNode]) -> None:
        self.root = root
        self.ctx = ctx
        self.nodes = nodes
        #: Called by the run loop before every root tick call, after the backend's own updates
        #: (the cost model is one: it evaluates the costs on the root blackboard).
        self.pre_tick: list[Callable[[], None]] = []

    @property
    def blackboard(self) -> Blackboard:
        """The root blackboard."""
        return self.ctx.root_blackboard

    @property
    def clock(self) -> Clock:
        """The injected clock."""
        return self.ctx.clock

    def tick_exactly_once(self) -> int:
        """One ``executeTick`` of the root; a completed root is reset to IDLE afterwards."""
        root = self.root
        st = root.execute_tick()
        if st == SUCCESS or st == FAILURE:
            root.reset()
        return st

    def tick_once(self) -> int:
        """Tick the root; while RUNNING and a wake-up was emitted during the tick, tick again."""
        ctx = self.ctx
        root = self.root
        ctx.woken = False
        st = root.execute_tick()
        while st == RUNNING and ctx.woken:
            ctx.woken = False
            st = root.execute_tick()
        ctx.woken = False
        if st == SUCCESS or st == FAILURE:
            root.reset()
        return st

    def tick(self, mode: str) -> int:
        """Tick in ``mode`` (``once`` or ``exactly-once``)."""
        if mode == "once":
            return self.tick_once()
        return self.tick_exactly_once()

    def halt_tree(self) -> None:
        """Halt the root and, defensively, every node still RUNNING; then the root is IDLE.

        A node whose halt raises does not stop the others: every RUNNING node is still halted (the
        deepest first), then the first error is raised.
        """
        first: BaseException | None = None
        try:
            self.root.reset()
        except Exception as exc:  # a node's halt raised: halt the rest one by one
            first = exc
        for n in reversed(self.nodes):  # creation order has parents first: children are halted first
            if n.status == RUNNING:
                try:
                    n.reset()
                except Exception as exc:
                    first = first or exc
                    n.status = IDLE
        if self.root.status != IDLE:
            try:
                self.root.reset()
            except Exception as exc:
                first = first or exc
                self.root.status = IDLE
        if first is not None:
            raise first

    def node_by_path(self, path: str) -> RuntimeNode | None:
        """The node with the full path ``path``."""
        for n in self.nodes:
            if n.path == path:
                return n
        return None

    def running_nodes(self) -> list[RuntimeNode]:
        """Every node currently RUNNING."""
        return [n for n in self.nodes if n.status == RUNNING]


def build_tree(
    trees: Mapping[str, TreeDef],
    main_tree: str,
    catalogue: Catalogue,
    leaf_factory: object,
    *,
    clock: Clock | None = None,
    blackboard: Blackboard | None = None,
    observers: Iterable[Observer] = (),
    subtree_models: Mapping[str, NodeModel] | None = None,
    enums: Mapping[str, int] | None = None,
    classes: Mapping[str, type[RuntimeNode]] | None = None,
    leaf_first: Collection[str] = (),
    services: Mapping[str, object] | None = None,
) -> Tree:
    """Lower ``main_tree`` into a :class:`Tree`, instrument it for ``observers``, prepare it.

    Raises:
        costbt_dsl.compile.lower.LoweringError: the IR cannot be built (located).
    """
    from costbt_dsl.compile.lower import LeafFactory, lower
    from costbt_dsl.scripting import compile_script

    bb = blackboard if blackboard is not None else Blackboard()
    ctx = TreeContext(clock if clock is not None else VirtualClock(), bb)

    def compile_(source: str):  # type: ignore[no-untyped-def]
        return compile_script(source, enums)

    factory: LeafFactory = leaf_factory  # type: ignore[assignment]
    if services:  # a backend's objects, for its leaves' setup()
        ctx.services.update(services)
    ctx.services["compile_script"] = compile_
    ctx.services["enums"] = dict(enums or {})
    result = lower(trees, main_tree, catalogue, factory, ctx, compile_, subtree_models, classes, leaf_first)
    obs = list(observers)
    if obs:
        observer = obs[0] if len(obs) == 1 else _Fanout(obs)
        for n in result.nodes:
            instrument(n, observer)
    for n in result.nodes:
        n.prepare()
    return Tree(result.root, ctx, result.nodes)


class _Fanout:
    """Forwards node events to several observers."""

    def __init__(self, observers: list[Observer]) -> None:
        self.observers = observers

    def on_leaf(self, node: RuntimeNode, status: int) -> None:
        for o in self.observers:
            o.on_leaf(node, status)

    def on_halt(self, node: RuntimeNode) -> None:
        for o in self.observers:
            o.on_halt(node)

    def on_status(self, node: RuntimeNode, old: int, new: int) -> None:
        for o in self.observers:
            o.on_status(node, old, new)
