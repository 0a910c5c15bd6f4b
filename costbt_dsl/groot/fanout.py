"""One observer that forwards every node and run event to several (a trace writer and a ``.btlog`` writer).

Backends take one run observer, which also hears node events (``on_leaf``, ``on_halt``,
``on_status``); :class:`ObserverFanout` lets ``costbt run`` attach several without any backend
knowing.
"""

from __future__ import annotations

from collections.abc import Sequence

from costbt_dsl.runtime.engine import Tree
from costbt_dsl.runtime.node import NodeRuntimeError, RuntimeNode
from costbt_dsl.runtime.runner import RunObserver

__all__ = ["ObserverFanout", "combine"]


class ObserverFanout(RunObserver):
    """Forwards every event, in order, to each of ``observers`` (each a run observer with node methods)."""

    def __init__(self, observers: Sequence[RunObserver]) -> None:
        self.observers = tuple(observers)

    # -- node events ----------------------------------------------------------------------------
    def on_leaf(self, node: RuntimeNode, status: int) -> None:
        """A leaf was ticked."""
        for o in self.observers:
            getattr(o, "on_leaf", _ignore)(node, status)

    def on_halt(self, node: RuntimeNode) -> None:
        """A RUNNING node is about to be halted."""
        for o in self.observers:
            getattr(o, "on_halt", _ignore)(node)

    def on_status(self, node: RuntimeNode, old: int, new: int) -> None:
        """A node's stored status changed."""
        for o in self.observers:
            getattr(o, "on_status", _ignore)(node, old, new)

    # -- run events -----------------------------------------------------------------------------
    def on_tick(self, tick: int, time: float) -> None:
        """A root tick call begins."""
        for o in self.observers:
            o.on_tick(tick, time)

    def on_root(self, status: int) -> None:
        """A root tick call ended."""
        for o in self.observers:
            o.on_root(status)

    def on_halt_tree(self) -> None:
        """The whole tree is about to be halted."""
        for o in self.observers:
            o.on_halt_tree()

    def on_blackboard(self, tree: Tree) -> None:
        """After each root tick call."""
        for o in self.observers:
            o.on_blackboard(tree)

    def on_error(self, error: NodeRuntimeError, node: RuntimeNode | None) -> None:
        """A node raised."""
        for o in self.observers:
            o.on_error(error, node)

    def on_end(self, ticks: int, status: int) -> None:
        """The run is over."""
        for o in self.observers:
            o.on_end(ticks, status)

    def on_event(self, event: str, **fields: object) -> None:
        """Another event inside the current tick."""
        for o in self.observers:
            o.on_event(event, **fields)


def combine(*observers: RunObserver | None) -> RunObserver | None:
    """The observers given (None ones left out) as one: None, the only one, or an :class:`ObserverFanout`."""
    present = [o for o in observers if o is not None]
    if not present:
        return None
    return present[0] if len(present) == 1 else ObserverFanout(present)


def _ignore(*args: object) -> None:
    """An observer without that node method hears nothing."""
