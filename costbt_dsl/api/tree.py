"""The tree a :class:`~costbt_dsl.Factory` creates: BT.CPP's tree-ticking API, sync and async.

Every tick method makes one *root tick call* exactly as ``costbt run`` does
(:func:`costbt_dsl.runtime.runner.root_tick`): observers hear it, the tree's async actions run what is
ready, due timers fire, the cost model is evaluated on the root blackboard (so SequenceCosts sees
fresh ``task_costs``), then the root is ticked. A node that raises halts every running node, is
reported to the observers (the trace's ``error`` event), and is raised as
:class:`~costbt_dsl.NodeError` carrying the node and the user's file and line.
"""

from __future__ import annotations

import asyncio
import time
from collections.abc import Iterable
from types import TracebackType
from typing import IO, TYPE_CHECKING

from costbt_dsl.api.asyncio_driver import running_loop
from costbt_dsl.api.status import NodeStatus
from costbt_dsl.runtime import runner
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.clock import Clock, VirtualClock
from costbt_dsl.runtime.engine import Tree as EngineTree
from costbt_dsl.runtime.node import NodeRuntimeError, RuntimeNode
from costbt_dsl.runtime.runner import RunObserver
from costbt_dsl.runtime.status import RUNNING

if TYPE_CHECKING:
    from costbt_dsl.loader import Loaded

__all__ = ["Observer", "Tree"]

_STATUSES: tuple[NodeStatus, ...] = tuple(NodeStatus)


class Observer(RunObserver):
    """Hears what a tree does; override the methods you need (every one defaults to doing nothing).

    Node events: :meth:`on_leaf` (a leaf was ticked), :meth:`on_halt` (a RUNNING node is about to be
    halted), :meth:`on_status` (a node's status changed). Run events: ``on_tick``, ``on_root``,
    ``on_halt_tree``, ``on_blackboard``, ``on_error``, ``on_end`` and ``on_event`` (``costs``,
    ``plan``, ``task`` …). The JSONL trace writer is one such observer. Observers are given when the
    tree is created (``Factory.create_tree(..., observers=[...])``); an unobserved tree pays nothing.
    """

    def on_leaf(self, node: RuntimeNode, status: int) -> None:
        """A leaf was ticked and returned ``status``."""

    def on_halt(self, node: RuntimeNode) -> None:
        """A RUNNING node is about to be halted."""

    def on_status(self, node: RuntimeNode, old: int, new: int) -> None:
        """A node's stored status changed from ``old`` to ``new``."""


class _RunFanout(RunObserver):
    """Forwards run events to several observers."""

    def __init__(self, observers: list[RunObserver]) -> None:
        self.observers = observers

    def on_tick(self, tick: int, time: float) -> None:
        for o in self.observers:
            o.on_tick(tick, time)

    def on_root(self, status: int) -> None:
        for o in self.observers:
            o.on_root(status)

    def on_halt_tree(self) -> None:
        for o in self.observers:
            o.on_halt_tree()

    def on_blackboard(self, tree: EngineTree) -> None:
        for o in self.observers:
            o.on_blackboard(tree)

    def on_error(self, error: NodeRuntimeError, node: RuntimeNode | None) -> None:
        for o in self.observers:
            o.on_error(error, node)

    def on_end(self, ticks: int, status: int) -> None:
        for o in self.observers:
            o.on_end(ticks, status)

    def on_event(self, event: str, **fields: object) -> None:
        for o in self.observers:
            o.on_event(event, **fields)


def node_observers(observers: Iterable[object]) -> list[object]:
    """The observers that hear node events (those with ``on_leaf``, ``on_halt`` and ``on_status``)."""
    return [o for o in observers if all(callable(getattr(o, m, None)) for m in ("on_leaf", "on_halt", "on_status"))]


def run_fanout(observers: Iterable[object]) -> RunObserver | None:
    """One run observer for the run-level observers among ``observers`` (None when there is none)."""
    runs = [o for o in observers if isinstance(o, RunObserver)]
    if not runs:
        return None
    return runs[0] if len(runs) == 1 else _RunFanout(runs)


class Tree:
    """A tree ready to tick (made by :meth:`costbt_dsl.Factory.create_tree`).

    Use it as a context manager, or call :meth:`close` when done: that halts what still runs,
    writes the trace's ``end`` event and closes the tree's own event loop.

    Attributes:
        engine: the underlying runtime tree (its ``root``, ``nodes``, ``ctx``).
        loaded: the validated document it was built from.
        ticks: root tick calls made so far.
        status: the result of the last root tick call.
    """

    def __init__(
        self,
        engine: EngineTree,
        loaded: Loaded,
        observer: RunObserver | None = None,
        owned: Iterable[IO[str]] = (),
    ) -> None:
        self.engine = engine
        self.loaded = loaded
        self.observer = observer
        self.ticks = 0
        self.status = NodeStatus.IDLE
        self._owned = list(owned)
        self._closed = False
        from costbt_dsl.api.nodes import AsyncActionNode

        #: True when the tree has asyncio actions (the sync tick methods then refuse a running loop).
        self.has_async = any(isinstance(n, AsyncActionNode) for n in engine.nodes)
        if observer is not None:
            engine.ctx.events = observer.on_event

    # -- what the tree holds -----------------------------------------------------------------
    @property
    def blackboard(self) -> Blackboard:
        """The root blackboard (``task_costs`` and the cost terms are written here before each tick)."""
        return self.engine.blackboard

    @property
    def clock(self) -> Clock:
        """The tree's clock."""
        return self.engine.clock

    @property
    def root(self) -> RuntimeNode:
        """The root node."""
        return self.engine.root

    @property
    def nodes(self) -> list[RuntimeNode]:
        """Every node, in creation order."""
        return self.engine.nodes

    def node(self, path: str) -> RuntimeNode | None:
        """The node with the full path ``path`` (its ``name`` in the main tree)."""
        return self.engine.node_by_path(path)

    # -- ticking -----------------------------------------------------------------------------
    def _check_sync(self) -> None:
        if self.has_async and running_loop() is not None:
            raise RuntimeError(
                "this tree has async actions and an event loop is running in this thread: "
                "use the *_async methods inside it (await tree.tick_once_async(), tick_while_running_async())"
            )

    def _check_async(self) -> None:
        driver = self.engine.ctx.async_driver
        if driver is not None:
            driver.check_loop()

    def _root_tick(self, once: bool) -> NodeStatus:
        if self._closed:
            raise RuntimeError("the tree is closed")
        self.ticks += 1
        engine = self.engine
        tick = engine.tick_once if once else engine.tick_exactly_once
        try:
            st = runner.root_tick(engine, self.ticks, tick, self.observer)
        except NodeRuntimeError as exc:
            runner.stop_after_error(engine, self.observer, exc)
            raise
        except Exception as exc:  # not a node error: still halt everything, then raise it as one
            err = NodeRuntimeError(f"{type(exc).__name__}: {exc}", getattr(exc, "node", None))
            runner.stop_after_error(engine, self.observer, err)
            raise err from exc
        self.status = _STATUSES[st]
        return self.status

    def tick_once(self) -> NodeStatus:
        """BT.CPP's ``tickOnce``: tick the root, again at once while RUNNING and a node asked to be woken."""
        self._check_sync()
        return self._root_tick(True)

    def tick_exactly_once(self) -> NodeStatus:
        """BT.CPP's ``tickExactlyOnce``: exactly one tick of the root."""
        self._check_sync()
        return self._root_tick(False)

    def tick_while_running(self, period: float = 0.01) -> NodeStatus:
        """BT.CPP's ``tickWhileRunning``: ``tick_once`` until the tree is not RUNNING.

        Between ticks it waits ``period`` seconds, waking early when an async action finishes. A
        virtual clock is advanced by ``period`` instead (no real waiting).
        """
        st = self.tick_once()
        while st == RUNNING:
            self._wait(period)
            st = self.tick_once()
        return st

    def _wait(self, period: float) -> None:
        clock = self.engine.clock
        if isinstance(clock, VirtualClock):
            clock.advance(period)
            return
        deadline = clock.next_deadline()  # a Sleep, Delay or Timeout wakes the tree early (BT.CPP's wake-up)
        if deadline is not None:
            period = max(0.0, min(period, deadline - clock.now()))
        driver = self.engine.ctx.async_driver
        if driver is not None and driver.tasks:
            driver.wait(period)
        elif period > 0:
            time.sleep(period)

    # -- async variants ----------------------------------------------------------------------
    async def _settle(self) -> None:
        driver = self.engine.ctx.async_driver
        if driver is not None:
            await driver.settle_cancelled()

    async def tick_once_async(self) -> NodeStatus:
        """:meth:`tick_once` inside a running event loop: async actions run on that loop."""
        self._check_async()
        try:
            return self._root_tick(True)
        finally:
            await self._settle()

    async def tick_exactly_once_async(self) -> NodeStatus:
        """:meth:`tick_exactly_once` inside a running event loop."""
        self._check_async()
        try:
            return self._root_tick(False)
        finally:
            await self._settle()

    async def tick_while_running_async(self, period: float = 0.01) -> NodeStatus:
        """:meth:`tick_while_running` inside a running event loop: ``await asyncio.sleep(period)`` between ticks."""
        st = await self.tick_once_async()
        while st == RUNNING:
            await asyncio.sleep(period)
            st = await self.tick_once_async()
        return st

    async def halt_async(self) -> None:
        """:meth:`halt` inside a running event loop; returns once cancelled async actions have cleaned up."""
        self._check_async()
        try:
            self.halt()
        finally:
            await self._settle()

    # -- halting and closing -----------------------------------------------------------------
    def halt(self) -> None:
        """BT.CPP's ``haltTree``: halt every running node (observers hear ``halt_tree``)."""
        runner.halt_tree(self.engine, self.observer)
        self.status = NodeStatus.IDLE

    def running_nodes(self) -> list[RuntimeNode]:
        """Every node currently RUNNING."""
        return self.engine.running_nodes()

    def close(self) -> None:
        """Halt what still runs, write the trace's ``end``, close the tree's event loop and trace file."""
        if self._closed:
            return
        try:
            if any(n.status == RUNNING for n in self.engine.nodes):
                self.halt()
            if self.observer is not None:
                self.observer.on_end(self.ticks, int(self.status))
        finally:
            self._closed = True
            driver = self.engine.ctx.async_driver
            if driver is not None:
                driver.close()
            for stream in self._owned:
                stream.close()

    def __enter__(self) -> Tree:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"<Tree {self.loaded.main_tree} ticks={self.ticks} {self.status.name}>"
