"""The source texts the front ends read, kept so that later stages can point inside attribute values.

The IR keeps, for every attribute, the span of its name. A validator that finds an error at some offset
inside a value (a script syntax error, say) calls :func:`value_span` to turn that offset into a line and
column of the original text: the value may span lines and hold entity references such as ``&lt;``,
so the mapping needs the raw text. Every front end registers the text it parses
(:func:`remember_source`) with its syntax: an XML value counts entity references as one character, a
DSL (``.cbt``) value counts each ``\\`` escape as one and ``&`` as itself. For an unregistered path
the file is read from disk (its syntax told by its name); if neither works the position is estimated
from the attribute's own span.
"""

from __future__ import annotations

import re
from collections import OrderedDict
from typing import Literal

from costbt_dsl.diagnostics import SourceSpan, read_source_file
from costbt_dsl.frontends._xmlscan import LineIndex, attribute_value_start, raw_value_offset
from costbt_dsl.ir.document import Attribute

_MAX_TEXTS = 32
_MAX_CHARS = 256 * 1024 * 1024

#: How a syntax writes attribute values: XML's entity references or the DSL's backslash escapes.
ValueSyntax = Literal["xml", "cbt"]

# A DSL attribute from its name: the name (bare or quoted), `=`, blanks, the opening quote.
_CBT_ATTRIBUTE_HEAD = re.compile(r'(?:"(?:[^"\\\n]|\\.)*"|[^\s="]+)[ \t]*=[ \t\f\r\n]*"')
# One decoded character of a DSL string: an escape (`\u{…}` or `\x`) or any other character.
_CBT_CHAR = re.compile(r"\\u\{[0-9a-fA-F]{1,6}\}|\\.|[^\\]", re.DOTALL)

_texts: OrderedDict[str, tuple[str, LineIndex | None, ValueSyntax]] = OrderedDict()


def remember_source(path: str, text: str, syntax: ValueSyntax = "xml") -> None:
    """Keep ``text`` as the content of ``path``, written in ``syntax`` (the most recent few are kept)."""
    _texts[path] = (text, None, syntax)
    _texts.move_to_end(path)
    total = sum(len(t) for t, _, _ in _texts.values())
    while len(_texts) > 1 and (len(_texts) > _MAX_TEXTS or total > _MAX_CHARS):
        _, (old, _, _) = _texts.popitem(last=False)
        total -= len(old)


def source_text(path: str) -> str | None:
    """The registered text of ``path``, else the file's content read as UTF-8, else None."""
    hit = _texts.get(path)
    if hit is not None:
        return hit[0]
    try:  # a regular file only (a span may name /dev/zero or a FIFO), bounded
        text = read_source_file(path, encoding="utf-8-sig", errors="strict", newline="")
    except (UnicodeDecodeError, ValueError):
        return None
    if text is None:
        return None
    remember_source(path, text, "cbt" if path.endswith(".cbt") else "xml")
    return text


def _index(path: str) -> tuple[str, LineIndex, ValueSyntax] | None:
    if source_text(path) is None:
        return None
    text, index, syntax = _texts[path]
    if index is None:
        index = LineIndex(text)
        _texts[path] = (text, index, syntax)
    return text, index, syntax


def _cbt_value_start(text: str, attribute_offset: int) -> int | None:
    """Offset of the first value character of the DSL attribute whose name starts at ``attribute_offset``."""
    m = _CBT_ATTRIBUTE_HEAD.match(text, attribute_offset)
    return m.end() if m is not None else None


def _cbt_raw_offset(text: str, value_start: int, decoded_offset: int) -> int:
    """The raw offset of character ``decoded_offset`` of a DSL string value starting at ``value_start``.

    An escape (``\\"``, ``\\n``, ``\\u{e9}`` …) is one decoded character; everything else, ``&``
    included, is itself. Stops at the closing quote.
    """
    pos = value_start
    for _ in range(decoded_offset):
        m = _CBT_CHAR.match(text, pos)
        if m is None or text[pos] in '"\n':
            break
        pos = m.end()
    return pos


def value_span(attribute: Attribute, start: int, end: int | None = None) -> SourceSpan:
    """The span of characters ``start``..``end`` of ``attribute.value`` in the source text.

    Args:
        attribute: an attribute built by a front end (its span starts at the attribute's name).
        start: 0-based offset into the decoded value.
        end: exclusive end offset; defaults to one character after ``start``.

    Returns:
        A span in the original file; an estimate when the source text is not available.
    """
    span = attribute.span
    start = max(0, min(start, len(attribute.value)))
    stop = max(start, min(start + 1 if end is None else end, len(attribute.value)))
    located = _index(span.path)
    if located is not None:
        text, index, syntax = located
        name_offset = index.offset(span.line, span.column)
        find_start, raw_offset = (
            (_cbt_value_start, _cbt_raw_offset) if syntax == "cbt" else (attribute_value_start, raw_value_offset)
        )
        value_start = find_start(text, name_offset)
        if value_start is not None:
            line, column = index.position(raw_offset(text, value_start, start))
            end_line, end_column = index.position(raw_offset(text, value_start, stop))
            return SourceSpan(span.path, line, column, end_line, end_column)
    column = span.column + len(attribute.name) + 2 + start
    return SourceSpan(span.path, span.line, column, span.line, column + (stop - start))
