"""The node kinds of the public API, with BehaviorTree.CPP 4.10's contracts.

Subclass one, declare ``provided_ports``, register it with :meth:`costbt_dsl.Factory.register`:

=========================== ====================================== ==================================
base class                  you write                              BT.CPP
=========================== ====================================== ==================================
:class:`SyncActionNode`     ``tick()`` → SUCCESS/FAILURE           ``SyncActionNode``
:class:`ConditionNode`      ``tick()`` → SUCCESS/FAILURE           ``ConditionNode``
:class:`StatefulActionNode` ``on_start``, ``on_running``,          ``StatefulActionNode``
                            ``on_halted``
:class:`AsyncActionNode`    ``async def run()`` → the status       (a coroutine; BT.CPP has threads)
:class:`DecoratorNode`      ``tick()`` with ``tick_child()``       ``DecoratorNode``
:class:`ControlNode`        ``tick()`` with ``tick_child(i)``      ``ControlNode``
=========================== ====================================== ==================================

Functions work too (``@factory.action`` / ``@factory.condition``): they are called with the node,
so ``node.get_input(...)`` reads their ports. A result may be a :class:`NodeStatus` or, where a
completed status is expected, ``True``/``False`` for SUCCESS/FAILURE.

When each method runs, and what it must not do:

* ``setup(**params)`` — once, when the tree is built (``params`` are the keyword arguments given to
  ``register``). Read literal ports, find your robot's clients here. Do not override ``__init__``.
* ``tick()`` — every time the parent ticks the node. Return quickly: a tick must not block (use a
  stateful or an async action for anything that takes time).
* ``on_halted()`` — when the parent halts the node while it is RUNNING (a cheaper task was chosen,
  a reactive condition failed, the tree is stopped). Stop what runs; the base class then resets the
  node (and, for controls and decorators, halts every RUNNING child and resets all of them).

The base classes enforce BT.CPP's halting discipline: a control or decorator that completes resets
its children (a RUNNING child is halted first), a decorator resets a child that completed, halting
halts the children after ``on_halted``; a child returning IDLE, a leaf returning a status its kind
may not return, or something that is not a status at all, stops the run with an error naming the
node and where its type was registered. An exception raised in your code stops the run the same
way, with your file and line; every running node is halted first.
"""

from __future__ import annotations

import asyncio
from collections.abc import Coroutine, Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar, NoReturn

from costbt_dsl.api.status import NodeStatus
from costbt_dsl.api.user_errors import bad_result, user_error
from costbt_dsl.diagnostics import SourceSpan
from costbt_dsl.ir.catalogue import PortSpec
from costbt_dsl.runtime import node as rt
from costbt_dsl.runtime.blackboard import EMPTY, Blackboard
from costbt_dsl.runtime.status import FAILURE, IDLE, RUNNING, SKIPPED, SUCCESS

if TYPE_CHECKING:
    from costbt_dsl.api.registration import Registration
    from costbt_dsl.runtime.clock import Clock

__all__ = [
    "AsyncActionNode",
    "ConditionNode",
    "ControlNode",
    "DecoratorNode",
    "StatefulActionNode",
    "SyncActionNode",
    "TreeNode",
]

_STATUSES: tuple[NodeStatus, ...] = tuple(NodeStatus)
_MISSING: Any = object()
# The members, as module globals: the result checks below compare identities first (the common case).
_RUNNING_M = NodeStatus.RUNNING
_SUCCESS_M = NodeStatus.SUCCESS
_FAILURE_M = NodeStatus.FAILURE
# Other results a kind accepts (plain ints from code that returns the engine's own statuses). Keys are
# statuses only: True == 1 and False == 0 would collide with RUNNING and IDLE, and are tested first.
SYNC_RESULTS: dict[object, int] = {SUCCESS: SUCCESS, FAILURE: FAILURE}
STATEFUL_RESULTS: dict[object, int] = {SUCCESS: SUCCESS, FAILURE: FAILURE, RUNNING: RUNNING}
CONTROL_RESULTS: dict[object, int] = {SUCCESS: SUCCESS, FAILURE: FAILURE, RUNNING: RUNNING, SKIPPED: SKIPPED}


class TreeNode(rt.RuntimeNode):
    """What every node of the public API has: its ports, blackboard, clock and registration.

    Class attributes you may set:

    * ``provided_ports``: the ports (:func:`~costbt_dsl.InputPort` …), BT.CPP's ``providedPorts()``;
    * ``node_id``: the ID it registers under by default (else the class name);
    * ``description``: shown in ``costbt nodes`` and the palette (else the docstring's first line);
    * ``free_ports``: True to accept attributes the class does not declare, as untyped ports.

    Instance attributes: ``name`` (the instance name), ``id`` (the type ID), ``path`` (unique in the
    tree), ``status``, ``span`` (where the node is written in the tree file).
    """

    provided_ports: ClassVar[Sequence[PortSpec]] = ()
    node_id: ClassVar[str | None] = None
    description: ClassVar[str | None] = None
    free_ports: ClassVar[bool] = False
    #: Set on the class the factory builds for one registration.
    registration: ClassVar[Registration | None] = None
    _params: ClassVar[Mapping[str, Any]] = {}

    def __init__(
        self,
        ctx: rt.TreeContext,
        name: str,
        node_id: str,
        path: str,
        bb: Blackboard,
        ports: dict[str, rt.Port] | None = None,
        children: Sequence[rt.RuntimeNode] = (),
        span: SourceSpan | None = None,
        params: Mapping[str, Any] | None = None,
    ) -> None:
        super().__init__(ctx, name, node_id, path, bb, ports, children, span, params or type(self)._params)

    def setup(self) -> None:
        """Called once when the tree is built. Override it; to take the registration's ``params``, declare
        them as keyword parameters (``def setup(self, robot=None)``) or ``**params``."""

    # -- ports -------------------------------------------------------------------------------
    def get_input(self, name: str, default: Any = _MISSING) -> Any:
        """The value of input port ``name``, converted to the port's type as BT.CPP converts strings.

        A ``{key}`` port reads the blackboard on every call. Without a value (no attribute, no
        default, an empty entry) it returns ``default`` when given, else raises, which stops the
        run with a located error (BT.CPP's ``getInput`` returns an error to check instead).
        """
        port = self.ports.get(name)
        if port is None:
            raise self.fail(f"'{self.id}' has no port '{name}': declare it in provided_ports")
        if default is _MISSING:
            return port.get()
        return port.get_or(default)

    def set_output(self, name: str, value: object) -> bool:
        """Write ``value`` to the blackboard entry output port ``name`` is mapped to.

        Returns False, writing nothing, when the tree leaves the port unmapped (as BT.CPP's
        ``setOutput`` returns an error that is usually ignored). A port holding a literal instead
        of a ``{key}`` is an error.
        """
        port = self.ports.get(name)
        if port is None:
            raise self.fail(f"'{self.id}' has no port '{name}': declare it in provided_ports")
        if port.key is None:
            if port.value is EMPTY:
                return False
            raise self.fail(f"output port '{name}' holds the literal '{port.text}', not a {{key}}")
        port.bb.set(port.key, value)
        return True

    # -- the tree ----------------------------------------------------------------------------
    @property
    def blackboard(self) -> Blackboard:
        """The blackboard of the (sub)tree this node belongs to."""
        return self.bb

    @property
    def clock(self) -> Clock:
        """The tree's clock (virtual under dry-run and sim, wall time otherwise)."""
        return self.ctx.clock

    def now(self) -> float:
        """The tree clock's time in seconds. Nodes never read ``time.time()``."""
        return self.ctx.clock.now()

    def emit_wakeup(self) -> None:
        """Ask the tree to tick again at once (BT.CPP's ``emitWakeUpSignal``)."""
        self.ctx.emit_wakeup()

    def _bad(self, value: object, allowed: str) -> NoReturn:
        raise bad_result(self, value, allowed)

    def _other(self, r: object, table: dict[object, int], allowed: str, booleans: bool = True) -> int:
        """The status of a result that is not a member returned by identity, or the error.

        A plain int (the engine's own statuses) is looked up in ``table``; with ``booleans`` a bool-like
        value that is not an int (``numpy.bool_``: ``return np.linalg.norm(v) < 1.0``) is SUCCESS/FAILURE.
        """
        st: int | None = None
        if isinstance(r, int):
            if not isinstance(r, bool):
                st = table.get(r)
            elif booleans:
                st = SUCCESS if r else FAILURE
        elif booleans and type(r).__name__ in ("bool_", "bool"):  # numpy.bool_ (named "bool" in numpy 2)
            st = SUCCESS if r else FAILURE
        if st is None:
            self._bad(r, allowed)
        return st

    def _raised(self, exc: BaseException) -> NoReturn:
        err = user_error(self, exc)
        if err is exc:
            raise err
        raise err from exc


# ------------------------------------------------------------------------------------------
# Leaves
# ------------------------------------------------------------------------------------------


class SyncActionNode(TreeNode, rt.ActionNode):
    """An action that completes in one tick: override ``tick()`` → SUCCESS or FAILURE (never RUNNING)."""

    def tick(self) -> NodeStatus | bool:
        """Do the action. Override this."""
        raise self.fail(f"'{self.id}' does not override tick()")

    def execute_tick(self) -> int:
        """Call ``tick()`` and check its result."""
        try:
            r = self.tick()
        except Exception as exc:  # the user's code raised: located at their line
            self._raised(exc)
        if r is _SUCCESS_M or r is True:
            st = SUCCESS
        elif r is _FAILURE_M or r is False:
            st = FAILURE
        else:
            st = self._other(r, SYNC_RESULTS, "SUCCESS or FAILURE")
        self.status = st
        return st


class ConditionNode(TreeNode, rt.ConditionNode):
    """A condition: override ``tick()`` → SUCCESS/FAILURE, or True/False."""

    def tick(self) -> NodeStatus | bool:
        """Test the condition. Override this."""
        raise self.fail(f"'{self.id}' does not override tick()")

    def execute_tick(self) -> int:
        """Call ``tick()`` and check its result."""
        try:
            r = self.tick()
        except Exception as exc:
            self._raised(exc)
        if r is True or r is _SUCCESS_M:
            st = SUCCESS
        elif r is False or r is _FAILURE_M:
            st = FAILURE
        else:
            st = self._other(r, STATEFUL_RESULTS, "SUCCESS, FAILURE, RUNNING (or True/False)")
        self.status = st
        return st


class StatefulActionNode(TreeNode, rt.StatefulActionNode):
    """BT.CPP's ``StatefulActionNode``: ``on_start()`` when IDLE, ``on_running()`` while RUNNING, ``on_halted()``.

    ``on_start`` and ``on_running`` return RUNNING, SUCCESS or FAILURE. Ticked while it still holds
    SUCCESS/FAILURE (its parent did not reset it) it returns that status without calling anything,
    as BT.CPP does.
    """

    def on_start(self) -> NodeStatus | bool:  # type: ignore[override]
        """Start the action. Override this."""
        raise self.fail(f"'{self.id}' does not override on_start()")

    def on_running(self) -> NodeStatus | bool:  # type: ignore[override]
        """Called on every tick while RUNNING. Override this."""
        raise self.fail(f"'{self.id}' does not override on_running()")

    def on_halted(self) -> None:
        """Called when halted while RUNNING: stop the action."""

    def execute_tick(self) -> int:
        """Dispatch to on_start / on_running and check the result."""
        prev = self.status
        try:
            if prev == IDLE:
                r = self.on_start()
            elif prev == RUNNING:
                r = self.on_running()
            else:
                return prev
        except Exception as exc:
            self._raised(exc)
        if r is _RUNNING_M:
            st = RUNNING
        elif r is _SUCCESS_M or r is True:
            st = SUCCESS
        elif r is _FAILURE_M or r is False:
            st = FAILURE
        else:
            st = self._other(r, STATEFUL_RESULTS, "RUNNING, SUCCESS or FAILURE")
        self.status = st
        return st

    def halt(self) -> None:
        """Call ``on_halted``, go IDLE."""
        try:
            self.on_halted()
        except Exception as exc:
            self.status = IDLE
            self._raised(exc)
        self.status = IDLE


class AsyncActionNode(TreeNode, rt.ActionNode):
    """An action written as a coroutine: override ``async def run(self)`` and return the status.

    The first tick starts ``run()`` as an asyncio task and returns RUNNING; every later tick returns
    RUNNING until the task has finished, then its result (SUCCESS/FAILURE, or True/False). A halt
    cancels the task (``CancelledError`` is raised at its ``await``; clean up in ``finally``) and
    awaits its clean-up. See :mod:`costbt_dsl.api.asyncio_driver` for which loop runs it.
    """

    _task: asyncio.Task[Any] | None = None

    async def run(self) -> NodeStatus | bool:
        """The action. Override this."""
        raise self.fail(f"'{self.id}' does not override run()")

    def coroutine(self) -> Coroutine[Any, Any, object]:
        """The coroutine one activation runs (``run()``)."""
        return self.run()

    def execute_tick(self) -> int:
        """Start the task when IDLE; RUNNING until it is done; then its result."""
        prev = self.status
        if prev == IDLE:
            from costbt_dsl.api.asyncio_driver import AsyncDriver

            try:
                coro = self.coroutine()
            except Exception as exc:
                self._raised(exc)
            self._task = AsyncDriver.of(self.ctx).start(coro)
            self.status = RUNNING
            return RUNNING
        if prev != RUNNING:
            return prev
        task = self._task
        if task is None or not task.done():
            return RUNNING
        self._task = None
        if task.cancelled():  # not by a halt (that forgets the task): its loop ended, or someone cancelled it
            self.status = IDLE
            raise self.fail(
                f"the task of async action '{self.name}' was cancelled outside the tree (did its event loop end?)"
            )
        failure = task.exception()
        if failure is not None:
            self._raised(failure)
        r = task.result()
        if r is _SUCCESS_M or r is True:
            st = SUCCESS
        elif r is _FAILURE_M or r is False:
            st = FAILURE
        else:
            st = self._other(r, SYNC_RESULTS, "SUCCESS or FAILURE (or True/False)")
        self.status = st
        return st

    def halt(self) -> None:
        """Cancel the task (once) and await its clean-up; go IDLE.

        An exception the coroutine raised (before the halt, or in its clean-up) is raised here, as
        BT.CPP's threaded action rethrows it, instead of being lost.
        """
        task = self._task
        self._task = None
        self.status = IDLE
        if task is None:
            return
        if not task.done():
            from costbt_dsl.api.asyncio_driver import AsyncDriver

            AsyncDriver.of(self.ctx).cancel(task, self)
        if task.done() and not task.cancelled():
            failure = task.exception()
            if failure is not None:
                self._raised(failure)


# ------------------------------------------------------------------------------------------
# Controls and decorators
# ------------------------------------------------------------------------------------------


class _Parent(TreeNode):
    """What custom controls and decorators share: ticking and halting children the BT.CPP way."""

    def tick(self) -> NodeStatus:
        """Tick children and decide. Override this."""
        raise self.fail(f"'{self.id}' does not override tick()")

    def on_halted(self) -> None:
        """Called when halted while RUNNING, before the children are halted: forget progress."""

    def tick_child(self, index: int = 0) -> NodeStatus:
        """Tick child ``index`` and return its status (a child returning IDLE is an error)."""
        child = self.children[index]
        st = child.execute_tick()
        if st == IDLE:
            raise self.fail(f"child {index} ('{child.name}') returned IDLE")
        return _STATUSES[st]

    def child_status(self, index: int = 0) -> NodeStatus:
        """The stored status of child ``index``."""
        return _STATUSES[self.children[index].status]

    def halt_child(self, index: int) -> None:
        """BT.CPP's ``haltChild``: halt child ``index`` if RUNNING, then set it IDLE."""
        self.children[index].reset()

    def halt_children(self, start: int = 0) -> None:
        """BT.CPP's ``haltChildren(i)``: :meth:`halt_child` for every child from ``start`` on."""
        for c in self.children[start:]:
            c.reset()

    def _result(self, r: object) -> int:
        return self._other(r, CONTROL_RESULTS, "RUNNING, SUCCESS, FAILURE or SKIPPED (never IDLE)", booleans=False)

    def halt(self) -> None:
        """``on_halted``, then halt every RUNNING child and reset all; go IDLE."""
        try:
            self.on_halted()
        except Exception as exc:
            self.reset_children()
            self.status = IDLE
            self._raised(exc)
        self.reset_children()
        self.status = IDLE


class ControlNode(_Parent, rt.ControlNode):
    """A custom control node: override ``tick()``, using :meth:`tick_child`, :meth:`halt_child` …

    When ``tick()`` returns SUCCESS or FAILURE the base class resets every child (halting the RUNNING
    ones), as BT.CPP's controls do; a SKIPPED result is returned without being stored.
    """

    def execute_tick(self) -> int:
        """Call ``tick()``, check the result, reset the children when it completes."""
        try:
            r = self.tick()
        except rt.NodeRuntimeError:
            raise
        except Exception as exc:
            self._raised(exc)
        st = self._result(r)
        if st == SUCCESS or st == FAILURE:
            self.reset_children()
        if st != SKIPPED:
            self.status = st
        return st


class DecoratorNode(_Parent, rt.DecoratorNode):
    """A custom decorator: one child (``self.child``); override ``tick()``, using :meth:`tick_child`.

    After ``tick()`` the child is reset when it completed or when the decorator itself completes
    (a RUNNING child is halted), as BT.CPP's ``DecoratorNode`` does.
    """

    def execute_tick(self) -> int:
        """Call ``tick()``, check the result, reset the child as BT.CPP does."""
        try:
            r = self.tick()
        except rt.NodeRuntimeError:
            raise
        except Exception as err:
            self._raised(err)
        st = self._result(r)
        child = self.children[0]
        cs = child.status
        if st == SUCCESS or st == FAILURE or cs == SUCCESS or cs == FAILURE:
            child.reset()
        if st != SKIPPED:
            self.status = st
        return st
