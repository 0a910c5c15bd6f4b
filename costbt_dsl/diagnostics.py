"""Source locations and diagnostics as data, and the three ways to print them.

Every stage of costbt (front ends, validators, compiler, runtime) reports problems as
:class:`Diagnostic` values. Only the command line decides how to render them:

* :func:`render_concise` — ``path:line:col: error[CODE]: message`` (one line each),
* :func:`render_full` — the concise line, then the source line and a caret, then notes,
* :func:`render_json` — a JSON array for programs.
"""

from __future__ import annotations

import json
import os
import stat
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from enum import Enum


@dataclass(frozen=True, slots=True)
class SourceSpan:
    """A region of a source file; lines and columns are 1-based, ``end_*`` inclusive-exclusive."""

    path: str
    line: int
    column: int
    end_line: int = 0
    end_column: int = 0

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:{self.column}"

    def to_json(self) -> dict[str, object]:
        """Return the span as a JSON-ready mapping."""
        return {
            "path": self.path,
            "line": self.line,
            "column": self.column,
            "end_line": self.end_line or self.line,
            "end_column": self.end_column or self.column,
        }


UNKNOWN_SPAN = SourceSpan("<unknown>", 0, 0)


class Severity(str, Enum):
    """How bad a diagnostic is. Errors make a command exit 1."""

    ERROR = "error"
    WARNING = "warning"
    NOTE = "note"


@dataclass(frozen=True, slots=True)
class Diagnostic:
    """One problem found in a user's input.

    Attributes:
        code: a stable identifier such as ``XML001``; every code is documented in
            :data:`costbt_dsl.diagnostic_codes.CODES`.
        severity: error, warning or note.
        message: one line, no trailing period, saying what is wrong (and, where it helps, what to do).
        span: where the problem is.
        notes: extra lines (each may carry its own span), shown by the full renderer.
    """

    code: str
    severity: Severity
    message: str
    span: SourceSpan
    notes: tuple[tuple[str, SourceSpan | None], ...] = field(default=())

    @property
    def is_error(self) -> bool:
        """True for errors."""
        return self.severity is Severity.ERROR


def error(code: str, message: str, span: SourceSpan, *notes: tuple[str, SourceSpan | None]) -> Diagnostic:
    """Build an error diagnostic."""
    return Diagnostic(code, Severity.ERROR, message, span, tuple(notes))


def warning(code: str, message: str, span: SourceSpan, *notes: tuple[str, SourceSpan | None]) -> Diagnostic:
    """Build a warning diagnostic."""
    return Diagnostic(code, Severity.WARNING, message, span, tuple(notes))


class DiagnosticError(Exception):
    """Raised by library entry points that cannot go on; carries every diagnostic found so far."""

    def __init__(self, diagnostics: Sequence[Diagnostic]) -> None:
        self.diagnostics = list(diagnostics)
        first = self.diagnostics[0] if self.diagnostics else None
        super().__init__(render_concise(first) if first else "invalid input")


def has_errors(diagnostics: Iterable[Diagnostic]) -> bool:
    """True if any diagnostic is an error."""
    return any(d.severity is Severity.ERROR for d in diagnostics)


def sort_key(d: Diagnostic) -> tuple[str, int, int, str]:
    """Order diagnostics by file, line, column, code."""
    return (d.span.path, d.span.line, d.span.column, d.code)


def render_concise(d: Diagnostic) -> str:
    """``path:line:col: severity[CODE]: message`` on one line."""
    message = " ".join(d.message.split())
    return f"{d.span.path}:{d.span.line}:{d.span.column}: {d.severity.value}[{d.code}]: {message}"


#: Source text is shown (or used to place a column) only from regular files of at most this many bytes.
MAX_SOURCE_BYTES = 64 * 1024 * 1024


def read_source_file(
    path: str, encoding: str = "utf-8", errors: str = "replace", newline: str | None = None
) -> str | None:
    """The text of the file at ``path`` for locating or showing a diagnostic; None when it cannot be used.

    Only a regular file of at most :data:`MAX_SOURCE_BYTES` is read: a span may name any path (a
    ``graph.json`` embeds the paths of its source), and reading ``/dev/zero`` would never end while
    a FIFO would block. The file is opened without blocking and checked (``fstat``) before it is read.

    Raises:
        UnicodeDecodeError: the text is not in ``encoding`` and ``errors`` is ``strict``.
    """
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except (OSError, ValueError):
        return None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode) or info.st_size > MAX_SOURCE_BYTES:
            return None
        with os.fdopen(fd, encoding=encoding, errors=errors, newline=newline) as f:
            fd = -1  # the file object closes it from here
            return f.read(MAX_SOURCE_BYTES)
    except OSError:
        return None
    finally:
        if fd >= 0:
            os.close(fd)


def _source_line(path: str, line: int, sources: dict[str, list[str]] | None) -> str | None:
    if line <= 0:
        return None
    lines = sources.get(path) if sources is not None else None
    if lines is None:
        text = read_source_file(path)
        lines = text.splitlines() if text is not None else []
        if sources is not None:
            sources[path] = lines
    return lines[line - 1] if line - 1 < len(lines) else None


def render_full(d: Diagnostic, sources: dict[str, list[str]] | None = None) -> str:
    """The concise line followed by the source line, a caret under the column, and the notes."""
    out = [render_concise(d)]
    text = _source_line(d.span.path, d.span.line, sources)
    if text is not None:
        gutter = f"{d.span.line:>5} | "
        out.append(gutter + text)
        width = 1
        if d.span.end_line == d.span.line and d.span.end_column > d.span.column:
            width = d.span.end_column - d.span.column
        out.append(" " * (len(gutter) + max(d.span.column - 1, 0)) + "^" * width)
    for note, span in d.notes:
        out.append(f"  = note: {note}" + (f" ({span})" if span else ""))
    return "\n".join(out)


def to_json(d: Diagnostic) -> dict[str, object]:
    """A JSON-ready mapping for one diagnostic."""
    return {
        "code": d.code,
        "severity": d.severity.value,
        "message": d.message,
        "span": d.span.to_json(),
        "notes": [{"message": n, "span": s.to_json() if s else None} for n, s in d.notes],
    }


def render_json(diagnostics: Iterable[Diagnostic]) -> str:
    """A JSON array of diagnostics."""
    return json.dumps([to_json(d) for d in diagnostics], indent=2)
