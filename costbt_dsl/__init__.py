"""costbt: a compiler and executor for human-aware, cost-based behavior trees (BehaviorTree.CPP v4).

The public API is importable from here; nothing private is needed to use costbt as a library::

    from costbt_dsl import Factory, NodeStatus, InputPort, StatefulActionNode

    factory = Factory()

    @factory.action("Say", ports=[InputPort("message", str)])
    def say(node):
        print(node.get_input("message"))
        return NodeStatus.SUCCESS

    tree = factory.create_tree("trees/hello.xml")
    tree.tick_while_running()

Names are imported lazily, so ``import costbt_dsl`` (and every ``costbt`` command) stays fast.
See ``docs/python-api.md`` for the tutorial and the reference of every name below.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

__version__ = "0.1.0"

#: Public name → the module that defines it.
_EXPORTS: dict[str, str] = {
    "Factory": "costbt_dsl.api.factory",
    "Tree": "costbt_dsl.api.tree",
    "Observer": "costbt_dsl.api.tree",
    "NodeStatus": "costbt_dsl.api.status",
    "InputPort": "costbt_dsl.api.ports",
    "OutputPort": "costbt_dsl.api.ports",
    "BidirectionalPort": "costbt_dsl.api.ports",
    "TreeNode": "costbt_dsl.api.nodes",
    "SyncActionNode": "costbt_dsl.api.nodes",
    "ConditionNode": "costbt_dsl.api.nodes",
    "StatefulActionNode": "costbt_dsl.api.nodes",
    "AsyncActionNode": "costbt_dsl.api.nodes",
    "DecoratorNode": "costbt_dsl.api.nodes",
    "ControlNode": "costbt_dsl.api.nodes",
    "Registration": "costbt_dsl.api.registration",
    "Diagnostic": "costbt_dsl.diagnostics",
    "DiagnosticError": "costbt_dsl.diagnostics",
    "SourceSpan": "costbt_dsl.diagnostics",
    "Blackboard": "costbt_dsl.runtime.blackboard",
    "VirtualClock": "costbt_dsl.runtime.clock",
    "WallClock": "costbt_dsl.runtime.clock",
    "Loaded": "costbt_dsl.loader",
    "TraceWriter": "costbt_dsl.runtime.trace",
}
#: Names whose object has another name where it is defined.
_RENAMED: dict[str, tuple[str, str]] = {
    "NodeError": ("costbt_dsl.runtime.node", "NodeRuntimeError"),
}

__all__ = [
    "AsyncActionNode",
    "BidirectionalPort",
    "Blackboard",
    "ConditionNode",
    "ControlNode",
    "DecoratorNode",
    "Diagnostic",
    "DiagnosticError",
    "Factory",
    "InputPort",
    "Loaded",
    "NodeError",
    "NodeStatus",
    "Observer",
    "OutputPort",
    "Registration",
    "SourceSpan",
    "StatefulActionNode",
    "SyncActionNode",
    "TraceWriter",
    "Tree",
    "TreeNode",
    "VirtualClock",
    "WallClock",
    "__version__",
]

if TYPE_CHECKING:
    from costbt_dsl.api.factory import Factory
    from costbt_dsl.api.nodes import (
        AsyncActionNode,
        ConditionNode,
        ControlNode,
        DecoratorNode,
        StatefulActionNode,
        SyncActionNode,
        TreeNode,
    )
    from costbt_dsl.api.ports import BidirectionalPort, InputPort, OutputPort
    from costbt_dsl.api.registration import Registration
    from costbt_dsl.api.status import NodeStatus
    from costbt_dsl.api.tree import Observer, Tree
    from costbt_dsl.diagnostics import Diagnostic, DiagnosticError, SourceSpan
    from costbt_dsl.loader import Loaded
    from costbt_dsl.runtime.blackboard import Blackboard
    from costbt_dsl.runtime.clock import VirtualClock, WallClock
    from costbt_dsl.runtime.node import NodeRuntimeError as NodeError
    from costbt_dsl.runtime.trace import TraceWriter


def __getattr__(name: str) -> Any:
    """Import a public name on first use."""
    module = _EXPORTS.get(name)
    if module is not None:
        value = getattr(import_module(module), name)
    elif name in _RENAMED:
        module, attr = _RENAMED[name]
        value = getattr(import_module(module), attr)
    else:
        raise AttributeError(f"module 'costbt_dsl' has no attribute '{name}'")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
