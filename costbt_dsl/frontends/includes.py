"""What the front ends share about includes: the files being read, and what an include may not do.

The XML, YAML and DSL front ends push every file they read on one :class:`IncludeStack`,
:data:`LOADING` (the real paths and the paths as written, outermost first, per thread and task, as a
:class:`~contextvars.ContextVar`); an include that returns to one of them is a cycle, whichever
syntaxes the files of the cycle are written in. :func:`include_problem` words what stops an include
from loading, and :func:`implicit_tree_count` counts the implicit ``BehaviorTree_N`` IDs that included
files used, which BT.CPP numbers across files.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar

from costbt_dsl.ir.document import Include

__all__ = ["LOADING", "IncludeStack", "cycle_message", "implicit_tree_count", "include_problem", "joined_include_path"]


class IncludeStack:
    """The files being read now (outermost first): each one's real path and its path as diagnostics show it."""

    def __init__(self, name: str) -> None:
        """Make an empty stack; ``name`` names its context variable."""
        self._files: ContextVar[tuple[tuple[str, str], ...]] = ContextVar(name, default=())

    @contextmanager
    def loading(self, real: str | None, shown: str | None = None) -> Iterator[None]:
        """Mark ``real`` (shown as ``shown``, default ``real``) as being read inside the ``with`` block.

        Nothing is marked when ``real`` is None (a text, not a file).
        """
        if real is None:
            yield
            return
        token = self._files.set((*self._files.get(), (real, shown if shown is not None else real)))
        try:
            yield
        finally:
            self._files.reset(token)

    def paths(self) -> tuple[str, ...]:
        """The real paths being read, outermost first."""
        return tuple(real for real, _ in self._files.get())

    def chain(self, real: str) -> list[str]:
        """The shown paths from the file ``real`` (being read) to the innermost file."""
        files = self._files.get()
        first = next(i for i, (r, _) in enumerate(files) if r == real)
        return [shown for _, shown in files[first:]]


#: The one stack every front end reads on, so that a cycle through files of different syntaxes is found.
LOADING = IncludeStack("costbt_including")


def joined_include_path(base_dir: str, value: str) -> str:
    """The path of an included file written as ``value`` in a file of ``base_dir`` (normalized)."""
    return os.path.normpath(value if os.path.isabs(value) else os.path.join(base_dir, value))


def include_problem(joined: str, stack: IncludeStack) -> str | None:
    """Why the file ``joined`` cannot be included (a cycle, or no such file), or None when it can."""
    real = os.path.realpath(joined)
    if real in stack.paths():
        return cycle_message(stack.chain(real), joined)
    if not os.path.isfile(joined):
        return f"cannot read included file '{joined}'; the path is relative to the including file"
    return None


def cycle_message(chain: list[str], joined: str) -> str:
    """The message of an include cycle: the files from the one included again to the including one, then it."""
    return "include cycle: " + " → ".join([*chain, joined]) + "; remove one of these includes"


def implicit_tree_count(includes: Iterable[Include]) -> int:
    """How many implicit ``BehaviorTree_N`` IDs the included documents used (BT.CPP counts across files)."""
    seen: set[int] = set()
    count = 0
    for inc in includes:
        if inc.document is None:
            continue
        for doc in inc.document.all_documents():
            if id(doc) not in seen:
                seen.add(id(doc))
                count += sum(1 for t in doc.trees if t.implicit_id)
    return count
