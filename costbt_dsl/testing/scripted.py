"""Scripted leaves: leaves that return a scripted sequence of statuses (dry-run, tests).

A script entry is consumed only when the leaf is ticked; halting neither consumes nor resets it.
The last entry repeats forever unless ``cycle`` is set, in which case the list starts again.

These leaves are what ``costbt run --backend dry-run`` ticks, so their ticks are kept lean: a
one-entry script is a :class:`ConstantAction` / :class:`ConstantCondition` (one load, one store),
and each concrete class has its own copy of its tick's code (:func:`own_code`) so that CPython's
attribute caches in it see one class only.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

from costbt_dsl.compile.lower import LeafFactory
from costbt_dsl.diagnostics import SourceSpan
from costbt_dsl.ir.catalogue import NodeSpec
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.controls_base import own_code
from costbt_dsl.runtime.node import ActionNode, ConditionNode, Port, RuntimeNode, TreeContext
from costbt_dsl.runtime.status import FAILURE, RUNNING, STATUS_BY_NAME, SUCCESS

LEAF_STATUSES = {"SUCCESS": SUCCESS, "FAILURE": FAILURE, "RUNNING": RUNNING}


@dataclass(frozen=True)
class LeafScript:
    """What one scripted leaf returns: ``kind`` (action or condition), the statuses, ``cycle``."""

    kind: str
    returns: tuple[int, ...]
    cycle: bool = False

    @classmethod
    def of(cls, returns: Sequence[str], kind: str = "action", cycle: bool = False) -> LeafScript:
        """Build from status names (``["RUNNING", "SUCCESS"]``)."""
        return cls(kind, tuple(STATUS_BY_NAME[s] for s in returns), cycle)


class _Scripted:
    """The shared tick of scripted actions and conditions.

    ``index`` is the next entry (``count`` once a non-cycling script is used up, after which the
    last entry repeats). The tick reads two tables indexed by it, so it has no branch: ``_emit[i]``
    is the status returned at ``index`` i (``_emit[count]`` = the last entry) and ``_after[i]``
    the index that follows (``i + 1``; after the last entry 0 when cycling, else ``count``).
    """

    status: int

    def _init_script(self, script: LeafScript) -> None:
        self.returns = script.returns
        self.count = n = len(script.returns)
        self.cycle = script.cycle
        self.last = script.returns[-1]
        self.index = 0
        self._emit = (*script.returns, self.last)
        self._after = (*range(1, n), 0 if script.cycle else n, n)

    def execute_tick(self) -> int:
        """Return the next scripted status."""
        i = self.index
        st = self._emit[i]
        self.index = self._after[i]
        self.status = st
        return st


class _Constant(_Scripted):
    """A one-entry script: the same status on every tick (the fast path)."""

    def execute_tick(self) -> int:
        """Return the only scripted status."""
        st = self.last
        self.status = st
        return st


class ScriptedAction(_Scripted, ActionNode):
    """An action leaf driven by a :class:`LeafScript`."""

    def __init__(
        self,
        ctx: TreeContext,
        name: str,
        node_id: str,
        path: str,
        bb: Blackboard,
        ports: dict[str, Port],
        span: SourceSpan | None,
        script: LeafScript,
    ) -> None:
        ActionNode.__init__(self, ctx, name, node_id, path, bb, ports, (), span)
        self._init_script(script)

    execute_tick = own_code(_Scripted.execute_tick)


class ScriptedCondition(_Scripted, ConditionNode):
    """A condition leaf driven by a :class:`LeafScript`."""

    def __init__(
        self,
        ctx: TreeContext,
        name: str,
        node_id: str,
        path: str,
        bb: Blackboard,
        ports: dict[str, Port],
        span: SourceSpan | None,
        script: LeafScript,
    ) -> None:
        ConditionNode.__init__(self, ctx, name, node_id, path, bb, ports, (), span)
        self._init_script(script)

    execute_tick = own_code(_Scripted.execute_tick)


class ConstantAction(_Constant, ScriptedAction):
    """An action that always returns the same status."""

    execute_tick = own_code(_Constant.execute_tick)


class ConstantCondition(_Constant, ScriptedCondition):
    """A condition that always returns the same status."""

    execute_tick = own_code(_Constant.execute_tick)


def scripted_leaf(
    script: LeafScript,
    ctx: TreeContext,
    name: str,
    node_id: str,
    path: str,
    bb: Blackboard,
    ports: dict[str, Port],
    span: SourceSpan | None,
) -> RuntimeNode:
    """A scripted action or condition, by ``script.kind``."""
    cls: type[ScriptedAction | ScriptedCondition]
    if len(script.returns) == 1:
        cls = ConstantCondition if script.kind == "condition" else ConstantAction
    else:
        cls = ScriptedCondition if script.kind == "condition" else ScriptedAction
    return cls(ctx, name, node_id, path, bb, ports, span, script)


def scripted_leaf_factory(script_for: Callable[[NodeSpec, str], LeafScript]) -> LeafFactory:
    """A leaf factory whose every leaf is scripted: ``script_for(spec, name)`` gives the script.

    Example::

        factory = scripted_leaf_factory(lambda spec, name: LeafScript.of(["RUNNING", "SUCCESS"]))
    """

    def factory(
        spec: NodeSpec,
        ctx: TreeContext,
        name: str,
        path: str,
        bb: Blackboard,
        ports: dict[str, Port],
        span: SourceSpan,
    ) -> RuntimeNode:
        return scripted_leaf(script_for(spec, name), ctx, name, spec.id, path, bb, ports, span)

    return factory
