"""Positions that lxml does not give: columns of start tags and attributes, found in the raw text.

lxml reports only the line of an element (and for a start tag written over several lines, the line of
its ``>``). This module scans the decoded document text once and records, for every start tag in
document order, where its ``<`` is and where each attribute's name and value are. The front end pairs
the tags with lxml's elements (both are in document order) and so can point diagnostics at the exact
attribute. It also maps an offset inside a decoded attribute value back to the raw text, so that a
script error can point inside ``_skipIf="a &lt; b"``.

The scanner assumes a well-formed document (lxml has already accepted it); on anything unexpected it
stops and returns what it found, and the caller falls back to lxml's line numbers.
"""

from __future__ import annotations

import bisect
import operator
import re
from dataclasses import dataclass
from itertools import accumulate, repeat

_LINE_BREAK = re.compile(r"\r\n|\r|\n")
_ATTRIBUTE = re.compile(r"\s*([^\s=/>]+)\s*=\s*(?:\"([^\"]*)\"|'([^']*)')")
_ATTRIBUTE_HEAD = re.compile(r"[^\s=/>]+\s*=\s*([\"'])")


class LineIndex:
    """Converts character offsets of a text to 1-based (line, column), counting lines as XML does."""

    def __init__(self, text: str) -> None:
        if "\r" in text:
            self._starts = [0] + [m.end() for m in _LINE_BREAK.finditer(text)]
        else:  # only LF breaks: line i + 1 starts one past the end of line i (the same list, made in C)
            lengths = map(len, text.split("\n"))
            self._starts = [0, *accumulate(map(operator.add, lengths, repeat(1)))][:-1]

    def position(self, offset: int) -> tuple[int, int]:
        """The 1-based line and column of ``offset``."""
        i = bisect.bisect_right(self._starts, offset) - 1
        return i + 1, offset - self._starts[i] + 1

    def offset(self, line: int, column: int) -> int:
        """The character offset of a 1-based (line, column); clamped to the text."""
        i = min(max(line, 1), len(self._starts)) - 1
        return self._starts[i] + max(column, 1) - 1

    @property
    def starts(self) -> list[int]:
        """The offset at which each line starts (line ``i + 1`` starts at ``starts[i]``); do not modify."""
        return self._starts

    @property
    def line_count(self) -> int:
        """Number of lines."""
        return len(self._starts)


@dataclass(frozen=True, slots=True)
class RawAttribute:
    """An attribute as written: its name and the offsets of the name and of the value's quotes."""

    name: str
    name_offset: int
    value_offset: int
    value_end: int


@dataclass(frozen=True, slots=True)
class RawTag:
    """A start tag as written: element name, offset of ``<``, offset after ``>``, attributes."""

    name: str
    offset: int
    end: int
    attributes: tuple[RawAttribute, ...]


#: One markup construct starting at ``<``. Group 1 is the name of a start tag and group 2 its
#: attributes; comments, CDATA sections, processing instructions, declarations and end tags match
#: without a group; anything else (an unterminated comment, a malformed tag …) matches only the ``<``
#: and the empty group 3, where the scan stops. Possessive quantifiers keep it linear and make it read
#: a tag exactly as a left-to-right scanner would (a name is never cut short to make an attribute).
_MARKUP = re.compile(
    r"<(?:!--.*?-->|!\[CDATA\[.*?\]\]>|\?.*?\?>|!(?!--|\[CDATA\[)[^>]*>|/[^>]*>"
    r"|([^\s/>!?][^\s/>]*(?![^\s/>]))((?:\s*[^\s=/>]+\s*=\s*(?:\"[^\"]*\"|'[^']*'))*)\s*/?>"
    r"|())",
    re.S,
)
_NO_ATTRIBUTES: tuple[RawAttribute, ...] = ()


@dataclass(frozen=True, slots=True)
class StartTags:
    """Every start tag of a text in document order, as parallel lists (index ``i`` is the i-th tag).

    Attributes:
        names: element names as written (``prefix:local`` for a prefixed element).
        offsets: offsets of the ``<``.
        ends: offsets just after the ``>``.
        attributes: each tag's attributes (an empty tuple for most tags).
    """

    names: list[str]
    offsets: list[int]
    ends: list[int]
    attributes: list[tuple[RawAttribute, ...]]

    def __len__(self) -> int:
        return len(self.names)

    def tag(self, i: int) -> RawTag:
        """The i-th tag as a :class:`RawTag`."""
        return RawTag(self.names[i], self.offsets[i], self.ends[i], self.attributes[i])


def _raw_attributes(text: str, start: int, end: int) -> tuple[RawAttribute, ...]:
    out: list[RawAttribute] = []
    for a in _ATTRIBUTE.finditer(text, start, end):
        group = 2 if a.group(2) is not None else 3
        out.append(RawAttribute(a.group(1), a.start(1), a.start(group), a.end(group)))
    return tuple(out)


def scan_tags(text: str) -> StartTags:
    """Every start tag of ``text`` in document order (comments, CDATA, PIs, DOCTYPE and end tags skipped).

    One regular-expression pass over the text: a ``<`` that starts no construct the scanner knows
    stops it, and the tags before it are returned.
    """
    names: list[str] = []
    offsets: list[int] = []
    ends: list[int] = []
    attributes: list[tuple[RawAttribute, ...]] = []
    for m in _MARKUP.finditer(text):
        name, written, stop = m.groups()
        if name is None:
            if stop is None:  # a comment, end tag …
                continue
            break
        names.append(name)
        offsets.append(m.start())
        ends.append(m.end())
        attributes.append(_raw_attributes(text, m.start(2), m.end(2)) if written else _NO_ATTRIBUTES)
    return StartTags(names, offsets, ends, attributes)


def scan_start_tags(text: str) -> list[RawTag]:
    """Every start tag of ``text`` in document order, as :class:`RawTag` values (see :func:`scan_tags`)."""
    tags = scan_tags(text)
    return [tags.tag(i) for i in range(len(tags))]


def raw_value_offset(text: str, value_start: int, decoded_offset: int) -> int:
    """The raw offset of character ``decoded_offset`` of an attribute value that starts at ``value_start``.

    Entity and character references (``&lt;``, ``&#10;``) count as one decoded character; a CR LF pair
    counts as one (XML normalizes it). Stops at the closing quote.
    """
    if value_start <= 0 or value_start > len(text):
        return value_start
    quote = text[value_start - 1]
    pos = value_start
    count = 0
    n = len(text)
    while pos < n and count < decoded_offset:
        c = text[pos]
        if c == quote:
            break
        if c == "&":
            semi = text.find(";", pos)
            pos = pos + 1 if semi < 0 else semi + 1
        elif c == "\r" and text.startswith("\r\n", pos):
            pos += 2
        else:
            pos += 1
        count += 1
    return pos


def attribute_value_start(text: str, attribute_offset: int) -> int | None:
    """Offset of the first value character of the attribute whose name starts at ``attribute_offset``."""
    m = _ATTRIBUTE_HEAD.match(text, attribute_offset)
    return m.end() if m is not None else None
