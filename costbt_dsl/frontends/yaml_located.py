"""Small YAML input files (sim scenarios, dry-run scripts) read with every problem located.

A reader composes the text into PyYAML's node graph (which keeps each node's start and end marks),
walks it, and collects :class:`~costbt_dsl.diagnostics.Diagnostic` objects that point at the
offending key or value; only then does it raise, once, with all of them. What differs per file
format is the walk (a :class:`LocatedYamlReader` subclass's :meth:`~LocatedYamlReader.parse`) and
the code the format gives to "cannot be read / is not YAML" (``SIM001``, ``DRY001``, …); this module
holds what is the same: spans, reporting, plain values, the read, and the compose.

The text is read with the policy of the document front end (:mod:`costbt_dsl.frontends._yaml_policy`):
no aliases, no key written twice, no tags, no deep nesting, one document, finite numbers and 64-bit
integers; each refusal is one located diagnostic with the format's "cannot be read" code.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import Generic, TypeGuard, TypeVar

import yaml

from costbt_dsl.diagnostics import Diagnostic, DiagnosticError, SourceSpan, error
from costbt_dsl.frontends._yaml_policy import ComposedYaml, compose_checked
from costbt_dsl.frontends.text_input import read_regular_text

__all__ = ["TICK_MODES", "LocatedYamlReader", "is_number", "read_located"]

T = TypeVar("T")

#: The values of a ``tick_mode`` key (as the ``--tick-mode`` flag).
TICK_MODES: tuple[str, ...] = ("once", "exactly-once")


def is_number(value: object) -> TypeGuard[int | float]:
    """Whether a YAML value is a finite int or float (``true`` is not a number)."""
    return not isinstance(value, bool) and isinstance(value, int | float) and math.isfinite(value)


class LocatedYamlReader(ABC, Generic[T]):
    """Walks one file's composed YAML, collecting located diagnostics, and builds a ``T``.

    Args:
        path: the file's name as diagnostics show it.
        unreadable_code: the code of "cannot be read" and "is not valid YAML" (e.g. ``SIM001``).
    """

    def __init__(self, path: str, unreadable_code: str) -> None:
        """Start with no diagnostics."""
        self.path = path
        self.unreadable_code = unreadable_code
        self.diags: list[Diagnostic] = []
        self.composed = ComposedYaml(None)

    @abstractmethod
    def parse(self, root: yaml.Node | None) -> T:
        """Build the result from the document's root node (None for an empty file); report, never raise."""

    # -- places and problems -------------------------------------------------------------------
    def span(self, node: yaml.Node) -> SourceSpan:
        """Where ``node`` is written (1-based line and column, start to end)."""
        m, e = node.start_mark, node.end_mark
        return SourceSpan(self.path, m.line + 1, m.column + 1, e.line + 1, e.column + 1)

    def err(self, code: str, msg: str, node: yaml.Node) -> None:
        """Report an error ``code`` at ``node``."""
        self.diags.append(error(code, msg, self.span(node)))

    def value(self, node: yaml.Node) -> object:
        """The plain Python value of ``node``: None, bool, int, float (finite), str, list or dict."""
        return self.composed.value(node)

    def tick_mode(self, node: yaml.Node, code: str) -> str | None:
        """A ``tick_mode`` value (one of :data:`TICK_MODES`), else ``code`` at it and None."""
        mode = self.value(node)
        if mode not in TICK_MODES:
            self.err(code, f"tick_mode must be once or exactly-once, got {mode!r}", node)
            return None
        return str(mode)

    # -- the whole file ------------------------------------------------------------------------
    def parse_text(self, text: str) -> T:
        """Compose ``text`` and :meth:`parse` it.

        Raises:
            DiagnosticError: the text is not YAML (one diagnostic, at the problem), or :meth:`parse`
                reported problems (all of them, in the order they were found).
        """
        composed, problems = compose_checked(text, self.path, self.unreadable_code)
        if composed is None:
            raise DiagnosticError(problems)
        self.composed = composed
        root = composed.root
        result = self.parse(root)
        if self.diags:
            raise DiagnosticError(self.diags)
        return result


def read_located(path: str, code: str, what: str) -> str:
    """The text of the file ``path``.

    Raises:
        DiagnosticError: ``code`` at ``path:1:1``, "cannot read ``what``: …", when the file cannot be
            read, is not UTF-8 or is larger than :data:`~costbt_dsl.frontends.text_input.MAX_INPUT_BYTES`.
    """
    text, problem = read_regular_text(path)
    if text is None:
        raise DiagnosticError([error(code, f"cannot read {what}: {problem}", SourceSpan(path, 1, 1))])
    return text
