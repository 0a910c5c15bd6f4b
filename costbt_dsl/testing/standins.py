"""Scripted leaves written with the public API, to run the BT.CPP semantics tests against user-defined nodes.

:func:`standin_factory` registers, for every leaf ID of a test tree, a node type that plays the same
:class:`~costbt_dsl.testing.scripted.LeafScript` as the built-in scripted leaves, but is a user's node:

* ``sync``: conditions are ``@factory.condition`` functions; actions whose scripts never return
  RUNNING are ``@factory.action`` functions; the others :class:`~costbt_dsl.StatefulActionNode`
  subclasses (a synchronous action may not return RUNNING, as in BT.CPP);
* ``stateful``: classes: actions whose scripts return RUNNING are :class:`~costbt_dsl.StatefulActionNode`
  subclasses (``on_start`` and ``on_running`` both play the next entry), the others
  :class:`~costbt_dsl.SyncActionNode` subclasses; conditions :class:`~costbt_dsl.ConditionNode` subclasses.

A script that never returns RUNNING is not played by a stateful action in either: ticked again while it
still holds SUCCESS (a reactive parent does that to its condition child), a StatefulActionNode returns
that status without running any code, as BT.CPP's does, so it would not play the script.

A script entry is consumed only when the leaf's code runs, as for the built-in scripted leaves.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from costbt_dsl.api.factory import Factory
from costbt_dsl.api.nodes import ConditionNode, StatefulActionNode, SyncActionNode, TreeNode
from costbt_dsl.api.status import NodeStatus
from costbt_dsl.runtime.status import RUNNING
from costbt_dsl.testing.scripted import LeafScript

__all__ = ["LEAF_IMPLEMENTATIONS", "standin_factory"]

#: The implementations :func:`standin_factory` offers (``scripted`` is the built-in scripted leaves).
LEAF_IMPLEMENTATIONS = ("scripted", "sync", "stateful")

_STATUSES = tuple(NodeStatus)
ScriptFor = Callable[[str, str], LeafScript]


class _Player:
    """Plays a LeafScript: the next entry on each call; the last repeats (or the list restarts)."""

    def __init__(self, script: LeafScript) -> None:
        self.returns = script.returns
        self.cycle = script.cycle
        self.index = 0

    def next(self) -> NodeStatus:
        i = self.index
        n = len(self.returns)
        if i >= n:
            return _STATUSES[self.returns[-1]]
        st = self.returns[i]
        self.index = 0 if (self.cycle and i + 1 >= n) else i + 1
        return _STATUSES[st]


def _player(node: TreeNode, script_for: ScriptFor) -> _Player:
    found = getattr(node, "_player", None)
    if found is None:
        found = _Player(script_for(node.name, node.id))
        node._player = found  # type: ignore[attr-defined]
    return found  # type: ignore[no-any-return]


class StandInStateful(StatefulActionNode):
    """An action playing its script from ``on_start`` and ``on_running``."""

    def setup(self, script_for: ScriptFor | None = None) -> None:
        """Find this instance's script."""
        assert script_for is not None
        self.player = _Player(script_for(self.name, self.id))

    def on_start(self) -> NodeStatus:
        """The next entry."""
        return self.player.next()

    def on_running(self) -> NodeStatus:
        """The next entry."""
        return self.player.next()


class StandInSync(SyncActionNode):
    """A synchronous action class playing its script."""

    def setup(self, script_for: ScriptFor | None = None) -> None:
        """Find this instance's script."""
        assert script_for is not None
        self.player = _Player(script_for(self.name, self.id))

    def tick(self) -> NodeStatus:
        """The next entry."""
        return self.player.next()


class StandInCondition(ConditionNode):
    """A condition class playing its script."""

    def setup(self, script_for: ScriptFor | None = None) -> None:
        """Find this instance's script."""
        assert script_for is not None
        self.player = _Player(script_for(self.name, self.id))

    def tick(self) -> NodeStatus:
        """The next entry."""
        return self.player.next()


def standin_factory(ids: Mapping[str, LeafScript], script_for: ScriptFor, implementation: str) -> Factory:
    """A factory implementing every leaf ID of ``ids`` (ID → a representative script) as a user's node.

    ``script_for(name, id)`` gives each instance its own script.
    """
    if implementation not in LEAF_IMPLEMENTATIONS[1:]:
        raise ValueError(f"unknown leaf implementation '{implementation}' ({', '.join(LEAF_IMPLEMENTATIONS)})")
    factory = Factory()
    params = {"script_for": script_for}
    for node_id, sample in ids.items():
        running = any(s == RUNNING for s in sample.returns)
        if sample.kind == "condition":
            if implementation == "sync":

                def condition(node: TreeNode) -> NodeStatus:
                    return _player(node, script_for).next()

                factory.register(condition, node_id, kind="condition")
            else:
                factory.register(StandInCondition, node_id, params=params)
        elif running:
            factory.register(StandInStateful, node_id, params=params)
        elif implementation == "sync":

            def action(node: TreeNode) -> NodeStatus:
                return _player(node, script_for).next()

            factory.register(action, node_id)
        else:
            factory.register(StandInSync, node_id, params=params)
    return factory
