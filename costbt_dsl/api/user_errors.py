"""Errors in a user's node code, located in the user's own file.

An exception raised inside a node written with the public API becomes a
:class:`~costbt_dsl.runtime.node.NodeRuntimeError` that names the node and carries ``source``: the
line of the user's code that raised (the innermost traceback frame outside costbt and asyncio). A
node returning something that is not a status gets the place its type was registered instead. The
run loop reports either as an ``error`` trace event (with ``source``) and exit code 4, after
halting every running node.
"""

from __future__ import annotations

import asyncio
import os
import types
from typing import TYPE_CHECKING

from costbt_dsl.api.status import describe_result
from costbt_dsl.diagnostics import SourceSpan
from costbt_dsl.runtime.node import NodeRuntimeError

if TYPE_CHECKING:
    from costbt_dsl.runtime.node import RuntimeNode

_COSTBT_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
_ASYNCIO_DIR = os.path.dirname(os.path.abspath(asyncio.__file__))
_INTERNAL = (_COSTBT_DIR + os.sep, _ASYNCIO_DIR + os.sep)


def user_frame(tb: types.TracebackType | None) -> SourceSpan | None:
    """The innermost frame of ``tb`` that is not costbt's or asyncio's own code, as a span."""
    found: SourceSpan | None = None
    while tb is not None:
        code = tb.tb_frame.f_code
        path = os.path.abspath(code.co_filename)
        if not path.startswith(_INTERNAL) and not code.co_filename.startswith("<frozen"):
            found = SourceSpan(code.co_filename, tb.tb_lineno, 1)
        tb = tb.tb_next
    return found


def registered_at(node: RuntimeNode) -> SourceSpan | None:
    """Where the node's type was registered (its class or function), when known."""
    registration = getattr(type(node), "registration", None)
    return getattr(registration, "source", None)


def user_error(node: RuntimeNode, exc: BaseException) -> NodeRuntimeError:
    """``exc``, raised in ``node``'s code, as a located NodeRuntimeError (the same object if it is one)."""
    source = user_frame(exc.__traceback__) or registered_at(node)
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
