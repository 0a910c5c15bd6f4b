"""What the YAML and DSL front ends share about includes: the files being read, and what an include may not do.

Each front end keeps an :class:`IncludeStack` of the real paths it is reading (outermost first, per
thread and task, as a :class:`~contextvars.ContextVar`); an include that returns to one of them is a
cycle. :func:`include_problem` words what stops an include from loading, and :func:`implicit_tree_count`
counts the implicit ``BehaviorTree_N`` IDs that included files used, which BT.CPP numbers across files.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar

from costbt_dsl.ir.document import Include

__all__ = ["IncludeStack", "implicit_tree_count", "include_problem", "joined_include_path"]


class IncludeStack:
    """The real paths of the files one front end is reading now (outermost first)."""

    def __init__(self, name: str) -> None:
        """Make an empty stack; ``name`` names its context variable."""
        self._paths: ContextVar[tuple[str, ...]] = ContextVar(name, default=())

    @contextmanager
    def loading(self, real: str | None) -> Iterator[None]:
        """Mark ``real`` as being read inside the ``with`` block (nothing when it is None: a text, not a file)."""
        if real is None:
            yield
            return
        token = self._paths.set((*self._paths.get(), real))
        try:
            yield
        finally:
            self._paths.reset(token)

    def paths(self) -> tuple[str, ...]:
        """The real paths being read, outermost first."""
        return self._paths.get()


def joined_include_path(base_dir: str, value: str) -> str:
    """The path of an included file written as ``value`` in a file of ``base_dir`` (normalized)."""
    return os.path.normpath(value if os.path.isabs(value) else os.path.join(base_dir, value))


def include_problem(joined: str, stack: IncludeStack) -> str | None:
    """Why the file ``joined`` cannot be included (a cycle, or no such file), or None when it can."""
    if os.path.realpath(joined) in stack.paths():
        return f"include cycle: '{joined}' is being read already; remove one of these includes"
    if not os.path.isfile(joined):
        return f"cannot read included file '{joined}'; the path is relative to the including file"
    return None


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
