"""Errors in a user's node code, located in the user's own file.

An exception raised inside a node written with the public API becomes a
:class:`~costbt_dsl.runtime.node.NodeRuntimeError` that names the node and carries ``source``: the
line of the user's code that raised (:func:`costbt_dsl.runtime.user_code.user_frame`). A
node returning something that is not a status gets the place its type was registered instead. The
run loop reports either as an ``error`` trace event (with ``source``) and exit code 4, after
halting every running node.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from costbt_dsl.api.status import describe_result
from costbt_dsl.diagnostics import SourceSpan
from costbt_dsl.runtime.node import NodeRuntimeError
from costbt_dsl.runtime.user_code import user_frame

if TYPE_CHECKING:
    from costbt_dsl.runtime.node import RuntimeNode


def registered_at(node: RuntimeNode) -> SourceSpan | None:
    """Where the node's type was registered (its class or function), when known."""
    registration = getattr(type(node), "registration", None)
    return getattr(registration, "source", None)


def user_error(node: RuntimeNode, exc: BaseException) -> NodeRuntimeError:
    """``exc``, raised in ``node``'s code, as a located NodeRuntimeError (the same object if it is one)."""
    registered = registered_at(node)
    source = user_frame(exc.__traceback__, registered.path if registered else None) or registered
    if isinstance(exc, NodeRuntimeError):
        if exc.node is None:
            exc.node = node
        if exc.source is None:
            exc.source = source
        return exc
    where = f" (at {source.path}:{source.line})" if source is not None else ""
    message = f"{type(exc).__name__}: {exc}{where}"
    return NodeRuntimeError(message, node, source)


def bad_result(node: RuntimeNode, value: object, allowed: str) -> NodeRuntimeError:
    """The error for a node that returned ``value`` where a status in ``allowed`` was expected."""
    source = registered_at(node)
    hint = " (a missing return statement?)" if value is None else ""
    where = f"; '{node.id}' is registered at {source.path}:{source.line}" if source is not None else ""
    message = f"'{node.name}' ({node.id}) returned {describe_result(value)}{hint}, expected {allowed}{where}"
    return NodeRuntimeError(message, node, source)
