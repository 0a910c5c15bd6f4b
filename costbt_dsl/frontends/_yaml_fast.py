"""A line-oriented YAML composer for the subset costbt's writer produces, many times faster than PyYAML's.

``yaml.compose`` makes a Python event object and then a node for every token, about a million of
them for a 100,000-node tree. This composer reads the subset that
:func:`~costbt_dsl.frontends.writers.write_yaml` (PyYAML's emitter, ``default_flow_style=None``)
writes, one line at a time with regular expressions and ``str`` methods, and builds the
``yaml.nodes`` graph directly: the same node classes, tags, values, styles and start/end marks
(line, column, index) that ``yaml.compose`` gives with libyaml's ``CSafeLoader``, which is what the
YAML front end composes with. Plain scalars have style ``''`` and block collections
``flow_style=False``, as libyaml gives them; a leading byte-order mark is not counted, and a last line
without a line break ends as libyaml ends it. The marks are :class:`FastMark` objects (a
``yaml.error.Mark`` subclass made as a tuple: a million ``Mark.__init__`` calls would be most of the
time); libyaml's are not ``yaml.error.Mark`` either.

Where the time goes: object creation. A flow collection met again on a line of the same text (a large
tree repeats its leaf lines) is made by a builder generated for that shape, and a block key met again
is taken from a table; the rest is one regular expression per plain scalar and ``str.find`` for quotes.

The subset: block mappings with plain or quoted single-line keys; block sequences, indented or
not, whose items are scalars, flow collections or block mappings (``- key: value``); flow
mappings and flow sequences (nested, on one line); plain scalars on one line; single-quoted
scalars, over several lines too (with YAML's line folding); double-quoted scalars on one line with
the usual escapes; ``#`` comments; LF or CRLF line ends. Anything else (anchors, aliases, tags,
directives, several documents, block scalars, complex or long keys, tabs, plain scalars over
several lines, empty sequence items, trailing commas, unusual indentation, text YAML would
refuse) raises :class:`NotInSubset`, and the caller composes with PyYAML instead, which also
reports every error with its own positions. The composer never guesses: where it is not sure, it
gives up.

Tags come from a resolver given by the caller (PyYAML's ``Resolver.resolve`` by default, YAML 1.1
resolution), called with the value and implicit flags exactly as PyYAML's composer calls it.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from operator import itemgetter
from typing import Any

import yaml
from yaml.error import Mark
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

from costbt_dsl.frontends._construct import paused_gc

__all__ = ["FastMark", "NotInSubset", "Resolve", "fast_compose"]

#: A resolver: ``(node class, scalar value or None, implicit flags) -> tag``, as ``Resolver.resolve``.
Resolve = Callable[[type, Any, Any], str]

#: The name libyaml's marks carry for text given as ``str``.
_MARK_NAME = "<unicode string>"
#: Longest key accepted (PyYAML refuses simple keys over 1024 characters).
_MAX_KEY = 1000
#: Deepest nesting accepted (libyaml has its own limit; deeper documents go to PyYAML).
_MAX_DEPTH = 200

#: Characters PyYAML's reader refuses, and YAML 1.1 line breaks other than LF and CR (searched only
#: when ``str.isprintable`` finds a line with a character it does not call printable).
_REFUSED = re.compile("[^\x0a\x0d\x20-\x7e\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]|[\u2028\u2029]")
#: One plain chunk in block context: no space, ``:`` only when a non-space follows.
_BLOCK_CHUNK = r"(?:[^ :]|:(?=[^ ]))+"
#: One plain chunk in flow context: no space or flow indicator, ``:`` only before a non-indicator.
_FLOW_CHUNK = r"(?:[^ ,?\[\]{}:]|:(?=[^ ,\[\]{}]))+"
#: A whole plain scalar: chunks joined by spaces, a chunk after spaces never starting a comment.
_BLOCK_PLAIN = re.compile(rf"{_BLOCK_CHUNK}(?: +(?!#){_BLOCK_CHUNK})*")
_FLOW_PLAIN = re.compile(rf"{_FLOW_CHUNK}(?: +(?!#){_FLOW_CHUNK})*")
#: A double-quoted scalar on one line (the opening quote at the match start).
_DOUBLE = re.compile(r'"((?:[^"\\]|\\.)*)"')
#: One escape sequence of a double-quoted scalar.
_ESCAPE = re.compile(r"\\(x[0-9A-Fa-f]{2}|u[0-9A-Fa-f]{4}|U[0-9A-Fa-f]{8}|.)")
_ESCAPES = {
    "0": "\0",
    "a": "\x07",
    "b": "\x08",
    "t": "\t",
    "n": "\n",
    "v": "\x0b",
    "f": "\x0c",
    "r": "\r",
    "e": "\x1b",
    " ": " ",
    '"': '"',
    "/": "/",
    "\\": "\\",
    "N": "\x85",
    "_": "\xa0",
    "L": "\u2028",
    "P": "\u2029",
}
#: Characters that cannot start a plain scalar, except "-" (and "?", ":" in block context) before a non-space.
_NOT_PLAIN_START = frozenset("?:,[]{}#&*!|>'\"%@`")


#: Makes a node remembered from one line on another: ``make(line number, offset of the line)``.
_Builder = Callable[[int, int], Node]
#: Makes a one-entry block mapping remembered from one line: ``make(line number, offset, end mark)``.
_ItemBuilder = Callable[[int, int, Mark], MappingNode]


class FastMark(tuple[int, int, int], Mark):
    """A position, as PyYAML's :class:`~yaml.error.Mark` (a subclass of it) but made far faster.

    A tuple ``(index, line, column)`` (0-based, index in characters) with ``Mark``'s attributes:
    ``name`` is libyaml's ``"<unicode string>"``, ``buffer`` and ``pointer`` are None (no snippet),
    as libyaml's marks have none either. A 100,000-node document has over a million marks; building
    each through ``Mark.__init__`` would be most of the composition time.
    """

    __slots__ = ()
    index = property(itemgetter(0), doc="Characters before the position.")
    line = property(itemgetter(1), doc="The 0-based line.")
    column = property(itemgetter(2), doc="The 0-based column.")
    name = _MARK_NAME
    buffer: None = None  # type: ignore[assignment]  # libyaml's marks have no buffer either
    pointer: None = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        """``FastMark(line=…, column=…, index=…)``."""
        return f"FastMark(line={self.line}, column={self.column}, index={self.index})"


#: Makes a :class:`FastMark` from its tuple, without a Python-level ``__init__``.
_new_mark = tuple.__new__


class NotInSubset(Exception):
    """The text is outside the subset this composer reads; compose it with PyYAML instead."""


def _give_up(why: str) -> NotInSubset:
    return NotInSubset(why)


def _unescape(match: re.Match[str]) -> str:
    code = match.group(1)
    if len(code) > 1:
        point = int(code[1:], 16)
        if 0xD800 <= point <= 0xDFFF or point > 0x10FFFF:
            raise _give_up("an escaped surrogate or out-of-range character")
        return chr(point)
    if code not in _ESCAPES:
        raise _give_up(f"the escape \\{code}")
    return _ESCAPES[code]


def _indent(line: str) -> int:
    """The indentation of ``line``, or -1 when it is blank or holds only a comment."""
    stripped = line.lstrip(" ")
    if not stripped or stripped[0] == "#":
        return -1
    return len(line) - len(stripped)


def _fold(breaks: int) -> str:
    """What ``breaks`` line breaks in a row inside a quoted scalar read as (YAML's line folding)."""
    return " " if breaks == 1 else "\n" * (breaks - 1)


class _Composer:
    """One composition: the text's lines, their offsets, and a cursor over them."""

    def __init__(self, text: str, resolve: Resolve) -> None:
        """Split ``text`` into lines; refuse, up front, what the line scanner does not handle."""
        if text.startswith("\ufeff"):
            text = text[1:]
        crlf = "\r" in text
        if crlf and text.count("\r") != text.count("\r\n"):
            raise _give_up("a carriage return outside CRLF")
        if text.startswith(("---", "...")) or "\n---" in text or "\n..." in text:
            raise _give_up("a document marker")
        raw = text.split("\n")
        printable = all(map(str.isprintable, raw if not crlf else text.replace("\r\n", "\n").split("\n")))
        if "\t" in text or "\ufeff" in text or (not printable and _REFUSED.search(text) is not None):
            raise _give_up("a tab, a byte-order mark inside, a non-printable character or a Unicode line break")
        starts = [0] * len(raw)
        offset = 0
        for i, line in enumerate(raw):
            starts[i] = offset
            offset += len(line) + 1
        self.lines = lines = [line[:-1] if line.endswith("\r") else line for line in raw] if crlf else raw
        #: Each line's indentation, or -1 for a blank line or one holding only a comment.
        self.indents = [_indent(line) for line in lines]
        self.starts = starts
        self.end = len(text)
        self.resolve = resolve
        self.tags: dict[tuple[str, bool], str] = {}
        self.seq_tag = resolve(SequenceNode, None, True)
        self.map_tag = resolve(MappingNode, None, True)
        self.depth = 0
        self.templates: dict[tuple[str, int], _Builder] = {}
        #: Each block key read, by its line's text and column: tag, value, style, end column, column after ':'.
        self.keys: dict[tuple[str, int], tuple[str, str, str, int, int]] = {}
        #: Builders of one-entry mappings that are sequence entries, by their line's text and column.
        self.items: dict[tuple[str, int], _ItemBuilder] = {}
        #: Sequence-entry mappings of one line seen once, by their line's text and column.
        self.item_lines: set[tuple[str, int]] = set()
        #: Where each flow collection seen on one line ends, by the line's text and the column.
        self.stops: dict[tuple[str, int], int] = {}

    # -- positions -------------------------------------------------------------------------
    def mark(self, ln: int, col: int) -> Mark:
        """The mark of column ``col`` of line ``ln``."""
        return _new_mark(FastMark, (self.starts[ln] + col, ln, col))

    def eof_mark(self, col: int) -> Mark:
        """Where a block collection at column ``col`` still open at the end of the text ends (libyaml).

        libyaml ends the blocks deeper than the column where the text ends there, and the others at
        the stream's end, which is the start of the line after a last line without a line break.
        """
        lines = len(self.lines)
        last = len(self.lines[-1])
        if col > last:
            return _new_mark(FastMark, (self.end, lines - 1, last))
        return _new_mark(FastMark, (self.end, lines if last else lines - 1, 0))

    def next_content(self, ln: int) -> int:
        """The first line from ``ln`` on that is neither blank nor only a comment (len(lines) if none)."""
        indents = self.indents
        n = len(indents)
        while ln < n and indents[ln] < 0:
            ln += 1
        return ln

    @staticmethod
    def rest_is_empty(line: str, col: int) -> bool:
        """Whether ``line`` from ``col`` holds only spaces and perhaps a comment after a space."""
        rest = line[col:]
        stripped = rest.lstrip(" ")
        if not stripped:
            return True
        return stripped[0] == "#" and len(stripped) < len(rest)

    # -- scalars ---------------------------------------------------------------------------
    def scalar(self, value: str, plain: bool, style: str, start: Mark, end: Mark) -> ScalarNode:
        """A scalar node, tagged by the resolver as PyYAML's composer tags it."""
        key = (value, plain)
        tag = self.tags.get(key)
        if tag is None:
            tag = self.resolve(ScalarNode, value, (True, False) if plain else (False, True))
            self.tags[key] = tag
        return ScalarNode(tag, value, start, end, style)

    def plain(self, ln: int, col: int, flow: bool) -> tuple[ScalarNode, int]:
        """The plain scalar at ``col`` of line ``ln`` and the column after it."""
        line = self.lines[ln]
        first = line[col]
        if first in _NOT_PLAIN_START or first == "-":
            after = line[col + 1 : col + 2]
            if after in ("", " ") or first not in "-?:" or (flow and (first != "-" or after in ",[]{}")):
                raise _give_up("an indicator where a scalar starts")
        match = (_FLOW_PLAIN if flow else _BLOCK_PLAIN).match(line, col)
        if match is None:  # pragma: no cover - the first character always matches
            raise _give_up("an empty plain scalar")
        stop = match.end()
        return self.scalar(match.group(), True, "", self.mark(ln, col), self.mark(ln, stop)), stop

    def double_quoted(self, ln: int, col: int) -> tuple[ScalarNode, int]:
        """The double-quoted scalar whose quote is at ``col`` of line ``ln`` (one line only)."""
        match = _DOUBLE.match(self.lines[ln], col)
        if match is None:
            raise _give_up("a double-quoted scalar over several lines")
        body = match.group(1)
        value = _ESCAPE.sub(_unescape, body) if "\\" in body else body
        stop = match.end()
        return self.scalar(value, False, '"', self.mark(ln, col), self.mark(ln, stop)), stop

    def single_quoted(self, ln: int, col: int, indent: int) -> tuple[ScalarNode, int, int]:
        """The single-quoted scalar whose quote is at ``col`` of line ``ln``, its end line and column.

        Continuation lines must be indented deeper than ``indent`` (the enclosing block's column).
        """
        lines = self.lines
        line = lines[ln]
        pos = col + 1
        while True:
            close = line.find("'", pos)
            if close < 0:
                break
            if line[close + 1 : close + 2] != "'":
                value = line[col + 1 : close].replace("''", "'")
                end = self.mark(ln, close + 1)
                return self.scalar(value, False, "'", self.mark(ln, col), end), ln, close + 1
            pos = close + 2
        parts = [line[col + 1 :].rstrip(" ").replace("''", "'")]
        start = self.mark(ln, col)
        breaks = 1
        cur = ln + 1
        while cur < len(lines):
            text = lines[cur]
            stripped = text.lstrip(" ")
            if stripped and len(text) - len(stripped) <= indent:
                raise _give_up("a quoted continuation line not indented")
            pos = 0
            close = -1
            while True:
                close = text.find("'", pos)
                if close < 0 or text[close + 1 : close + 2] != "'":
                    break
                pos = close + 2
            if close < 0:
                middle = stripped.rstrip(" ")
                if middle:
                    parts.append(_fold(breaks))
                    parts.append(middle.replace("''", "'"))
                    breaks = 1
                else:
                    breaks += 1
                cur += 1
                continue
            parts.append(_fold(breaks))
            parts.append(text[:close].lstrip(" ").replace("''", "'"))
            end = self.mark(cur, close + 1)
            return self.scalar("".join(parts), False, "'", start, end), cur, close + 1
        raise _give_up("an unterminated single-quoted scalar")

    def quoted(self, ln: int, col: int, indent: int) -> tuple[ScalarNode, int, int]:
        """The quoted scalar at ``col`` of line ``ln``, its end line and column."""
        if self.lines[ln][col] == "'":
            return self.single_quoted(ln, col, indent)
        node, stop = self.double_quoted(ln, col)
        return node, ln, stop

    # -- flow collections ------------------------------------------------------------------
    def skip_spaces(self, ln: int, col: int) -> int:
        """The first column from ``col`` on line ``ln`` that is not a space; a line end gives up."""
        line = self.lines[ln]
        n = len(line)
        while col < n and line[col] == " ":
            col += 1
        if col >= n:
            raise _give_up("a flow collection over several lines")
        return col

    def flow_node(self, ln: int, col: int, indent: int) -> tuple[Node, int, int]:
        """The flow node (collection or scalar) at ``col`` of line ``ln``, its end line and column."""
        ch = self.lines[ln][col]
        if ch == "{":
            return self.flow_mapping(ln, col, indent)
        if ch == "[":
            return self.flow_sequence(ln, col, indent)
        if ch == "'" or ch == '"':
            return self.quoted(ln, col, indent)
        node, stop = self.plain(ln, col, True)
        return node, ln, stop

    def flow_entry_end(self, ln: int, col: int, close: str) -> tuple[int, bool]:
        """After an entry: the column of the next entry (or of ``close``) and whether it is ``close``."""
        col = self.skip_spaces(ln, col)
        ch = self.lines[ln][col]
        if ch == close:
            return col, True
        if ch != ",":
            raise _give_up(f"{ch!r} after a flow entry")
        col = self.skip_spaces(ln, col + 1)
        if self.lines[ln][col] in ",]}":
            raise _give_up("an empty flow entry or a trailing comma")
        return col, False

    def enter(self) -> None:
        """One level deeper; too deep gives up."""
        self.depth += 1
        if self.depth > _MAX_DEPTH:
            raise _give_up("deep nesting")

    def flow_mapping(self, ln: int, col: int, indent: int) -> tuple[MappingNode, int, int]:
        """The flow mapping whose ``{`` is at ``col`` of line ``ln``, its end line and column."""
        self.enter()
        start = self.mark(ln, col)
        pairs: list[tuple[Node, Node]] = []
        col = self.skip_spaces(ln, col + 1)
        if self.lines[ln][col] != "}":
            while True:
                ch = self.lines[ln][col]
                if ch in "{[":
                    raise _give_up("a complex key")
                key_ln = ln
                key, ln, col = self.flow_node(ln, col, indent)
                if ln != key_ln or col - key.start_mark.column > _MAX_KEY:
                    raise _give_up("a multi-line or long key")
                col = self.skip_spaces(ln, col)
                line = self.lines[ln]
                if line[col] != ":" or line[col + 1 : col + 2] != " ":
                    raise _give_up("a flow key without ': '")
                col = self.skip_spaces(ln, col + 1)
                if line[col] in ",}":
                    raise _give_up("a flow key without a value")
                value, ln, col = self.flow_node(ln, col, indent)
                pairs.append((key, value))
                col, closed = self.flow_entry_end(ln, col, "}")
                if closed:
                    break
        self.depth -= 1
        return MappingNode(self.map_tag, pairs, start, self.mark(ln, col + 1), True), ln, col + 1

    def flow_sequence(self, ln: int, col: int, indent: int) -> tuple[SequenceNode, int, int]:
        """The flow sequence whose ``[`` is at ``col`` of line ``ln``, its end line and column."""
        self.enter()
        start = self.mark(ln, col)
        items: list[Node] = []
        col = self.skip_spaces(ln, col + 1)
        if self.lines[ln][col] != "]":
            while True:
                item, ln, col = self.flow_node(ln, col, indent)
                items.append(item)
                col = self.skip_spaces(ln, col)
                if self.lines[ln][col] == ":":
                    raise _give_up("a single-pair mapping in a flow sequence")
                col, closed = self.flow_entry_end(ln, col, "]")
                if closed:
                    break
        self.depth -= 1
        return SequenceNode(self.seq_tag, items, start, self.mark(ln, col + 1), True), ln, col + 1

    # -- block collections -----------------------------------------------------------------
    def value_at(self, ln: int, col: int, indent: int) -> tuple[Node, int, int]:
        """The scalar or flow collection at ``col`` of line ``ln``, its end line and column.

        A flow collection met a second time on a line of the same text and column (the common case
        in a large tree) is remembered as a generated builder (:meth:`template`) and made by it from
        then on, without scanning.
        """
        line = self.lines[ln]
        ch = line[col]
        if ch != "{" and ch != "[":
            if ch == "'" or ch == '"':
                return self.quoted(ln, col, indent)
            scalar, stop = self.plain(ln, col, False)
            return scalar, ln, stop
        where = (line, col)
        seen = self.templates.get(where)
        if seen is not None:
            return seen(ln, self.starts[ln]), ln, self.stops[where]
        node, end_ln, stop = self.flow_node(ln, col, indent)
        if end_ln == ln:
            if where in self.stops:
                self.templates[where] = self.template(node)
            else:
                self.stops[where] = stop
        return node, end_ln, stop

    def template(self, node: Node) -> _Builder:
        """A function that makes ``node`` (written on one line) again on another line.

        The function is generated from the node's shape: one expression building every node and
        mark with the values and columns as constants, so that a repeated line costs only the
        object creations.
        """
        make: _Builder = self.generate(node, False)
        return make

    def item_template(self, node: MappingNode) -> _ItemBuilder:
        """A function that makes the one-entry block mapping ``node`` (on one line) again, given its end."""
        make: _ItemBuilder = self.generate(node, True)
        return make

    def generate(self, node: Node, item: bool) -> Any:
        """The builder of :meth:`template` (``item`` false) or of :meth:`item_template`."""
        constants: list[object] = []

        def const(value: object) -> str:
            constants.append(value)
            return f"c[{len(constants) - 1}]"

        def mark(column: int) -> str:
            return f"M(F, (b + {column}, ln, {column}))"

        def expr(part: Node) -> str:
            marks = f"{mark(part.start_mark.column)}, {mark(part.end_mark.column)}"
            if isinstance(part, ScalarNode):
                return f"S({const(part.tag)}, {const(part.value)}, {marks}, {const(part.style)})"
            if isinstance(part, MappingNode):
                pairs = ", ".join(f"({expr(k)}, {expr(v)})" for k, v in part.value)
                return f"MN(MT, [{pairs}], {marks}, True)"
            items = ", ".join(expr(item) for item in part.value)
            return f"SN(ST, [{items}], {marks}, True)"

        if item:
            ((key, value),) = node.value
            source = (
                f"def make(ln, b, end):\n    return MN(MT, [({expr(key)}, {expr(value)})], "
                f"{mark(node.start_mark.column)}, end, False)\n"
            )
        else:
            source = f"def make(ln, b):\n    return {expr(node)}\n"
        namespace: dict[str, Any] = {
            "c": constants,
            "M": _new_mark,
            "F": FastMark,
            "S": ScalarNode,
            "MN": MappingNode,
            "SN": SequenceNode,
            "MT": self.map_tag,
            "ST": self.seq_tag,
        }
        exec(source, namespace)  # noqa: S102 - generated from node shapes only
        return namespace["make"]

    def key_at(self, ln: int, col: int, indent: int) -> tuple[ScalarNode, int] | None:
        """The key of a ``key: value`` entry at ``col`` of line ``ln`` and the column after its ``:``.

        None when the text there is not a single-line key followed by ``:`` and a space or the line
        end.
        """
        line = self.lines[ln]
        where = (line, col)
        known = self.keys.get(where)
        if known is not None:
            tag, value, style, stop, after = known
            base = self.starts[ln]
            start = _new_mark(FastMark, (base + col, ln, col))
            end = _new_mark(FastMark, (base + stop, ln, stop))
            return ScalarNode(tag, value, start, end, style), after
        first = line[col]
        if first in "{[":
            return None
        if first == "'" or first == '"':
            key, end_ln, stop = self.quoted(ln, col, indent)
            if end_ln != ln:
                return None
        else:
            key, stop = self.plain(ln, col, False)
        if stop - col > _MAX_KEY:
            raise _give_up("a long key")
        n = len(line)
        while stop < n and line[stop] == " ":
            stop += 1
        if stop < n and line[stop] == ":" and (stop + 1 == n or line[stop + 1] == " "):
            self.keys[where] = (key.tag, key.value, key.style, key.end_mark.column, stop + 1)
            return key, stop + 1
        return None

    def is_entry(self, line: str, col: int) -> bool:
        """Whether ``line`` has a block sequence entry (``-`` then a space or the line end) at ``col``."""
        return line[col] == "-" and (col + 1 == len(line) or line[col + 1] == " ")

    def block_value(self, ln: int, col: int, indent: int) -> tuple[Node, int]:
        """The value of a mapping entry whose ``:`` ends before ``col`` of line ``ln``; the next line.

        ``indent`` is the mapping's column. Returns the value and the line after it (the next line
        that holds content, or the number of lines).
        """
        line = self.lines[ln]
        pos = col
        n = len(line)
        while pos < n and line[pos] == " ":
            pos += 1
        if pos < n and line[pos] != "#":
            if pos == col:  # pragma: no cover - key_at only accepts ':' before a space or the end
                raise _give_up("no space after ':'")
            node, end_ln, stop = self.value_at(ln, pos, indent)
            if not self.rest_is_empty(self.lines[end_ln], stop):
                raise _give_up("text after a value")
            return node, self.next_content(end_ln + 1)
        if pos < n and pos == col:
            raise _give_up("a comment right after ':'")
        nxt = self.next_content(ln + 1)
        if nxt < len(self.lines):
            text = self.lines[nxt]
            ind = self.indents[nxt]
            if ind > indent or (ind == indent and self.is_entry(text, ind)):
                return self.block_node(nxt, ind)
        empty = self.mark(ln, col)
        return self.scalar("", True, "", empty, empty), nxt

    def block_node(self, ln: int, col: int) -> tuple[Node, int]:
        """The block collection that starts at ``col`` of line ``ln`` and the line after it."""
        if self.is_entry(self.lines[ln], col):
            return self.block_sequence(ln, col)
        entry = self.key_at(ln, col, col)
        if entry is None:
            raise _give_up("a block line that is neither an entry nor a key")
        return self.block_mapping(ln, col, entry)

    def block_mapping(self, ln: int, col: int, entry: tuple[ScalarNode, int]) -> tuple[MappingNode, int]:
        """The block mapping whose first key (already read: ``entry``) is at ``col`` of line ``ln``."""
        self.enter()
        lines = self.lines
        n = len(lines)
        start = self.mark(ln, col)
        pairs: list[tuple[Node, Node]] = []
        while True:
            key, after = entry
            value, nxt = self.block_value(ln, after, col)
            pairs.append((key, value))
            if nxt >= n:
                end = self.eof_mark(col)
                break
            text = lines[nxt]
            ind = self.indents[nxt]
            if ind < col:
                end = self.mark(nxt, ind)
                break
            if ind > col or self.is_entry(text, ind):
                raise _give_up("unexpected indentation in a mapping")
            found = self.key_at(nxt, col, col)
            if found is None:
                raise _give_up("a mapping line without a key")
            ln, entry = nxt, found
        self.depth -= 1
        return MappingNode(self.map_tag, pairs, start, end, False), nxt

    def remember_item(self, item: MappingNode, where: tuple[str, int], ln: int) -> None:
        """Note a sequence entry's mapping written on line ``ln``; the second time, make its builder.

        Only a mapping of one entry whose key and value (a scalar or a flow collection) are on that
        line qualifies.
        """
        if len(item.value) != 1:
            return
        value = item.value[0][1]
        if value.end_mark.line != ln or (not isinstance(value, ScalarNode) and not value.flow_style):
            return
        if where in self.item_lines:
            self.items[where] = self.item_template(item)
        else:
            self.item_lines.add(where)

    def block_sequence(self, ln: int, col: int) -> tuple[SequenceNode, int]:
        """The block sequence whose first ``-`` is at ``col`` of line ``ln`` and the line after it."""
        self.enter()
        lines = self.lines
        n = len(lines)
        start = self.mark(ln, col)
        items: list[Node] = []
        while True:
            line = lines[ln]
            pos = col + 1
            # an item: '-', spaces, then a value on the same line
            width = len(line)
            while pos < width and line[pos] == " ":
                pos += 1
            if pos >= width or line[pos] == "#" or self.is_entry(line, pos):
                raise _give_up("an empty or nested sequence entry")
            item: Node | None = None
            where = (line, pos)
            maker = self.items.get(where)
            if maker is not None:  # a one-entry mapping seen before on a line of this text
                nxt = self.next_content(ln + 1)
                if nxt >= n:
                    item = maker(ln, self.starts[ln], self.eof_mark(pos))
                elif self.indents[nxt] < pos:
                    item = maker(ln, self.starts[ln], self.mark(nxt, self.indents[nxt]))
            entry = None if item is not None else self.key_at(ln, pos, col)
            if item is not None:
                pass
            elif entry is not None:
                item, nxt = self.block_mapping(ln, pos, entry)
                self.remember_item(item, where, ln)
            else:
                item, end_ln, stop = self.value_at(ln, pos, col)
                if not self.rest_is_empty(lines[end_ln], stop):
                    raise _give_up("text after a sequence entry")
                nxt = self.next_content(end_ln + 1)
            items.append(item)
            if nxt >= n:
                end = self.eof_mark(col)
                break
            text = lines[nxt]
            ind = self.indents[nxt]
            if ind < col or (ind == col and not self.is_entry(text, ind)):
                end = self.mark(nxt, ind)
                break
            if ind > col:
                raise _give_up("unexpected indentation in a sequence")
            ln = nxt
        self.depth -= 1
        return SequenceNode(self.seq_tag, items, start, end, False), nxt

    # -- the document ----------------------------------------------------------------------
    def document(self) -> Node:
        """The root node of the one document."""
        lines = self.lines
        ln = self.next_content(0)
        if ln >= len(lines):
            raise _give_up("an empty document")
        text = lines[ln]
        col = self.indents[ln]
        if text[col] in "{[":
            root, end_ln, stop = self.flow_node(ln, col, -1)
            if not self.rest_is_empty(lines[end_ln], stop):
                raise _give_up("text after the root")
            nxt = self.next_content(end_ln + 1)
        else:
            root, nxt = self.block_node(ln, col)
        if nxt < len(lines):
            raise _give_up("text after the root collection")
        return root


def _default_resolve() -> Resolve:
    """PyYAML's YAML 1.1 resolver (the one ``SafeLoader`` and ``CSafeLoader`` use)."""
    resolver = yaml.resolver.Resolver()
    return resolver.resolve  # type: ignore[no-any-return]


def fast_compose(text: str, resolve: Resolve | None = None) -> Node:
    """Compose the one YAML document of ``text`` as ``yaml.compose`` with libyaml would.

    Args:
        text: the document.
        resolve: the tag resolver, called as PyYAML's composer calls ``Loader.resolve`` (it must
            depend only on its arguments: its answers are reused for equal scalars); default
            PyYAML's YAML 1.1 resolver.

    Returns:
        The root node.

    Raises:
        NotInSubset: the text is outside the subset this composer reads (or is not valid YAML);
            compose it with ``yaml.compose`` instead.
    """
    with paused_gc():
        try:
            return _Composer(text, resolve if resolve is not None else _default_resolve()).document()
        except RecursionError:  # a caller deep in its own stack: PyYAML's composer does not recurse
            raise NotInSubset("no stack left for the nesting") from None
