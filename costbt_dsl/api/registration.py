"""One registered node type: its spec (kind, ports), the class the tree builder instantiates, its origin.

:func:`registration_for` turns what a user hands to :meth:`costbt_dsl.Factory.register` (a subclass of
one of the public node bases, or a plain or ``async`` function) into a :class:`Registration`. Each
registration gets a class of its own (a subclass of the user's class, or of a function wrapper)
carrying the registration, its parameters and, for functions, the function itself: the tree builder
then builds every node the same way, and a tick calls the user's code with no lookup in between.
"""

from __future__ import annotations

import inspect
import os
import sys
import types
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from costbt_dsl.api.nodes import (
    STATEFUL_RESULTS,
    SYNC_RESULTS,
    AsyncActionNode,
    ConditionNode,
    ControlNode,
    DecoratorNode,
    StatefulActionNode,
    SyncActionNode,
    TreeNode,
)
from costbt_dsl.api.status import NodeStatus
from costbt_dsl.diagnostics import DiagnosticError, SourceSpan, error
from costbt_dsl.ir.catalogue import NodeSpec, PortSpec
from costbt_dsl.ir.document import is_model_name, is_port_name
from costbt_dsl.runtime.status import FAILURE, SUCCESS

_SUCCESS_M = NodeStatus.SUCCESS
_FAILURE_M = NodeStatus.FAILURE

__all__ = ["KINDS", "Registration", "registration_for"]

#: Node kinds a registration may have, with their child counts (min, max; None: unbounded).
KINDS: dict[str, tuple[int, int | None]] = {
    "action": (0, 0),
    "condition": (0, 0),
    "decorator": (1, 1),
    "control": (1, None),
}
_RESERVED_PORTS = frozenset({"name", "ID"})


@dataclass(frozen=True)
class Registration:
    """A node type registered with a :class:`~costbt_dsl.Factory`.

    Attributes:
        id: the node ID trees use.
        kind: ``action``, ``condition``, ``decorator`` or ``control``.
        spec: the catalogue entry (ports, child counts, description) that validation, ``costbt
            nodes``, the palette and the schemas read.
        node_class: the class the tree builder instantiates for this ID.
        origin: who registered it: ``python`` (your code), a node package's name, or a backend.
        source: where the class or function is defined (file and line), when known.
        target: the class or function that was registered.
    """

    id: str
    kind: str
    spec: NodeSpec
    node_class: type[TreeNode]
    origin: str = "python"
    source: SourceSpan | None = None
    target: object = field(default=None, compare=False)


def source_of(target: object) -> SourceSpan | None:
    """The file and first line of a class or function, when Python knows them."""
    obj = inspect.unwrap(target) if callable(target) else target  # type: ignore[arg-type]
    code = getattr(obj, "__code__", None)
    if code is not None:
        return SourceSpan(code.co_filename, code.co_firstlineno, 1)
    try:
        path = inspect.getsourcefile(obj)  # type: ignore[arg-type]
        _, line = inspect.getsourcelines(obj)  # type: ignore[arg-type]
    except (OSError, TypeError):
        return None
    return SourceSpan(path, max(line, 1), 1) if path else None


def caller_span() -> SourceSpan:
    """The innermost calling line outside costbt's own package (where a user called ``register``)."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__))) + os.sep
    frame = sys._getframe(1)
    while frame is not None:
        name = frame.f_code.co_filename
        if not os.path.abspath(name).startswith(here) and not name.startswith("<frozen"):
            return SourceSpan(name, frame.f_lineno, 1)
        frame = frame.f_back  # type: ignore[assignment]
    return SourceSpan("<python>", 1, 1)


def _fail(code: str, message: str, where: SourceSpan | None) -> DiagnosticError:
    return DiagnosticError([error(code, message, where or caller_span())])


def _kind_of(cls: type) -> str | None:
    if issubclass(cls, ConditionNode):
        return "condition"
    if issubclass(cls, DecoratorNode):
        return "decorator"
    if issubclass(cls, ControlNode):
        return "control"
    if issubclass(cls, SyncActionNode | StatefulActionNode | AsyncActionNode):
        return "action"
    return None


def _doc_line(obj: object) -> str:
    if isinstance(obj, type):
        own = obj.__dict__.get("__doc__")
    elif isinstance(obj, types.FunctionType | types.MethodType):
        own = obj.__doc__
    else:  # a partial or a callable object: their class's docstring is not theirs
        own = None
    doc = inspect.cleandoc(own) if isinstance(own, str) else ""  # a class's own, never its base's
    return doc.strip().splitlines()[0] if doc.strip() else ""


def check_ports(node_id: str, ports: Sequence[object], where: SourceSpan | None) -> tuple[PortSpec, ...]:
    """The declared ports, checked: PortSpecs with valid, distinct names (``NODE003`` otherwise)."""
    out: list[PortSpec] = []
    seen: set[str] = set()
    for p in ports:
        if not isinstance(p, PortSpec):
            raise _fail(
                "NODE003",
                f"'{node_id}': {p!r} is not a port; declare ports with InputPort, OutputPort or BidirectionalPort",
                where,
            )
        if not isinstance(p.name, str) or not is_port_name(p.name) or p.name in _RESERVED_PORTS:
            raise _fail("NODE003", f"'{node_id}': '{p.name}' is not a valid port name", where)
        if p.name in seen:
            raise _fail("NODE003", f"'{node_id}': the port '{p.name}' is declared twice", where)
        seen.add(p.name)
        out.append(p)
    return tuple(out)


def _ports_of(cls: type, given: Sequence[PortSpec] | None) -> Sequence[object]:
    if given is not None:
        return given
    raw = getattr(cls, "provided_ports", ())
    if callable(raw):  # a classmethod/staticmethod, BT.CPP style
        raw = raw()
    return list(raw)


class FunctionAction(SyncActionNode):
    """A synchronous action registered as a function ``fn(node)``.

    Each registration's class gets its own copy of ``execute_tick`` with the function bound as the
    default of ``function`` (:func:`bind_tick`): a local, not an attribute, on the tick path.
    """

    function: Callable[[TreeNode], object]

    def execute_tick(self, function: Callable[[TreeNode], object] | None = None) -> int:
        """Call the function with the node and check its result."""
        try:
            r = function(self)  # type: ignore[misc]
        except Exception as exc:
            self._raised(exc)
        if r is _SUCCESS_M or r is True:
            st = SUCCESS
        elif r is _FAILURE_M or r is False:
            st = FAILURE
        else:
            st = self._other(r, SYNC_RESULTS, "SUCCESS or FAILURE")
        self.status = st
        return st


class FunctionCondition(ConditionNode):
    """A condition registered as a function ``fn(node)`` (a status, or True/False); see :class:`FunctionAction`."""

    function: Callable[[TreeNode], object]

    def execute_tick(self, function: Callable[[TreeNode], object] | None = None) -> int:
        """Call the function with the node and check its result."""
        try:
            r = function(self)  # type: ignore[misc]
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


class FunctionAsyncAction(AsyncActionNode):
    """An async action registered as an ``async def fn(node)``."""

    function: Callable[[TreeNode], Any]

    def coroutine(self) -> Any:
        """The function's coroutine for this activation."""
        return self.function(self)  # type: ignore[misc, call-arg, arg-type]


def _check_params(cls: type, params: dict[str, Any], where: SourceSpan | None) -> None:
    """``setup(**params)`` must accept the registration's ``params`` (and need no others): NODE002."""
    try:
        signature = inspect.signature(cls.setup)  # type: ignore[attr-defined]
    except (TypeError, ValueError):
        return
    try:
        signature.bind(None, **params)
    except TypeError as exc:
        given = ", ".join(sorted(params)) or "none"
        raise _fail(
            "NODE002", f"{cls.__qualname__}.setup{signature} does not take the params given ({given}): {exc}", where
        ) from None


def bind_tick(tick: Callable[..., int], function: object | None = None) -> Callable[..., int]:
    """A copy of ``tick`` with a code object of its own (CPython's inline caches then see one class), and,
    for a function wrapper, the user's ``function`` as the default of its ``function`` parameter."""
    defaults = (function,) if function is not None else tick.__defaults__
    clone = types.FunctionType(tick.__code__.replace(), tick.__globals__, tick.__name__, defaults, tick.__closure__)
    clone.__qualname__ = tick.__qualname__
    clone.__doc__ = tick.__doc__
    clone.__module__ = tick.__module__
    return clone


def registration_for(
    target: object,
    node_id: str | None = None,
    *,
    kind: str | None = None,
    ports: Sequence[PortSpec] | None = None,
    description: str | None = None,
    params: Mapping[str, Any] | None = None,
    origin: str = "python",
) -> Registration:
    """Check ``target`` and build its :class:`Registration` (see :meth:`costbt_dsl.Factory.register`).

    Raises:
        DiagnosticError: ``NODE002`` (not a node class or function, a bad ID or kind) or ``NODE003``
            (bad ports), located at the target's definition.
    """
    where = source_of(target)
    base: type[TreeNode]
    attrs: dict[str, Any] = {}
    if isinstance(target, type):
        if not issubclass(target, TreeNode):
            raise _fail(
                "NODE002",
                f"{target.__qualname__} is not a node class: subclass SyncActionNode, ConditionNode, "
                "StatefulActionNode, AsyncActionNode, DecoratorNode or ControlNode",
                where,
            )
        found = _kind_of(target)
        if found is None:
            raise _fail("NODE002", f"{target.__qualname__} subclasses TreeNode directly; pick a node kind", where)
        if kind is not None and kind != found:
            raise _fail("NODE002", f"{target.__qualname__} is a {found}, not a {kind}", where)
        kind = found
        nid = node_id or target.node_id or target.__name__
        declared = _ports_of(target, ports)
        doc = description or target.description or _doc_line(target)
        base = target
        name = target.__name__
        attrs["execute_tick"] = bind_tick(target.execute_tick)
        _check_params(target, dict(params or {}), where)
    elif callable(target):
        if params:
            raise _fail(
                "NODE002", "params are for node classes' setup(); a function can close over what it needs", where
            )
        kind = kind or "action"
        if kind not in ("action", "condition"):
            raise _fail("NODE002", f"a function can be an action or a condition, not a {kind}", where)
        fn_name = getattr(target, "__name__", None) or type(target).__name__  # a callable object: its class
        nid = node_id or fn_name
        declared = list(ports or ())
        doc = description or _doc_line(target)
        unwrapped = inspect.unwrap(target)  # type: ignore[arg-type]
        is_async = inspect.iscoroutinefunction(unwrapped) or inspect.iscoroutinefunction(
            getattr(unwrapped, "__call__", None)  # noqa: B004 - an object with an async __call__
        )
        if is_async:
            if kind != "action":
                raise _fail("NODE002", f"'{nid}': an async function can only be an action", where)
            base = FunctionAsyncAction
        else:
            base = FunctionCondition if kind == "condition" else FunctionAction
        attrs["function"] = staticmethod(target)  # type: ignore[arg-type]
        if not is_async:
            attrs["execute_tick"] = bind_tick(base.execute_tick, target)
        name = fn_name
    else:
        raise _fail("NODE002", f"{target!r} is neither a node class nor a function", where)
    if kind not in KINDS:
        raise _fail("NODE002", f"unknown node kind '{kind}' (action, condition, decorator, control)", where)
    if not isinstance(nid, str) or not is_model_name(nid):
        raise _fail("NODE002", f"'{nid}' is not a valid node ID", where)
    checked = check_ports(nid, declared, where)
    lo, hi = KINDS[kind]
    free = bool(getattr(target, "free_ports", False))
    spec = NodeSpec(nid, kind, checked, lo, hi, doc, origin="custom", free_ports=free)  # type: ignore[arg-type]
    attrs["_params"] = dict(params or {})
    attrs["__module__"] = getattr(target, "__module__", __name__)
    attrs["__qualname__"] = getattr(target, "__qualname__", name)
    node_class = type(name, (base,), attrs)
    registration = Registration(nid, kind, spec, node_class, origin, where, target)
    node_class.registration = registration  # type: ignore[attr-defined]
    return registration
