"""Where in a user's own code an exception happened: the line that reports it.

A traceback through a user's node passes through costbt, asyncio, the standard library and
third-party packages; the line worth printing is the user's. :func:`user_frame` picks, from the
innermost frame outwards: a frame in the folder of the file the node type was registered from,
else one outside costbt, asyncio and the standard library, else one outside costbt and asyncio.
"""

from __future__ import annotations

import asyncio
import os
import sysconfig
import types

from costbt_dsl.diagnostics import SourceSpan

__all__ = ["user_frame"]

_COSTBT_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__))) + os.sep
_ASYNCIO_DIR = os.path.dirname(os.path.abspath(asyncio.__file__)) + os.sep
_STDLIB = tuple(
    {
        os.path.abspath(p) + os.sep
        for p in (sysconfig.get_paths().get("stdlib"), sysconfig.get_paths().get("platstdlib"))
        if p
    }
)


def _frames(tb: types.TracebackType | None) -> list[tuple[str, int]]:
    out: list[tuple[str, int]] = []
    while tb is not None:
        out.append((tb.tb_frame.f_code.co_filename, tb.tb_lineno))
        tb = tb.tb_next
    return out


def user_frame(tb: types.TracebackType | None, registered_in: str | None = None) -> SourceSpan | None:
    """The frame of ``tb`` that is the user's (see the module docstring), as a span; None if there is none.

    Args:
        tb: the traceback of the exception.
        registered_in: the file the node type was registered from, when known.
    """
    candidates = []
    for name, line in reversed(_frames(tb)):
        if name.startswith("<"):
            continue
        path = os.path.abspath(name)
        if path.startswith(_COSTBT_DIR) or path.startswith(_ASYNCIO_DIR):
            continue
        candidates.append((name, path, line))
    if not candidates:
        return None
    if registered_in:
        folder = os.path.dirname(os.path.abspath(registered_in)) + os.sep
        for name, path, line in candidates:
            if path.startswith(folder):
                return SourceSpan(name, line, 1)
    for name, path, line in candidates:
        if not path.startswith(_STDLIB) or "site-packages" in path:
            return SourceSpan(name, line, 1)
    name, _, line = candidates[0]
    return SourceSpan(name, line, 1)
