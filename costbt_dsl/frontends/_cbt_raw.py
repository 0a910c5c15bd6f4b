"""The raw parse of a ``.cbt`` text: plain tuples of token texts and offsets, shared by both parsers.

Two parsers read the DSL and hand the same structure to :mod:`costbt_dsl.frontends._cbt_build`, which
makes the IR: the lark grammar (``grammars/cbt.lark``, :mod:`costbt_dsl.frontends._cbt_lark`), the
reference and the source of every syntax-error message, and a hand-written scanner
(:mod:`costbt_dsl.frontends._cbt_fast`) that reads the same language several times faster and gives up
(:class:`Fallback`) at anything it does not expect, leaving the text to lark. Tokens are kept as
``(raw text, start offset, end offset)``; strings keep their quotes and escapes (the builder decodes
them), attribute names keep their ``=``.

The token patterns below are the grammar's; a test checks that they are the same text.
"""

from __future__ import annotations

__all__ = [
    "Fallback",
    "RawAttr",
    "RawBlock",
    "RawField",
    "RawFields",
    "RawItem",
    "RawModel",
    "RawNode",
    "RawPort",
    "RawRosBody",
    "RawRosItem",
    "RawTok",
    "RawValue",
]

#: ``(raw text, start offset, end offset)``.
RawTok = tuple[str, int, int]
#: ``(name with its '=', name start, quoted value, value end)``.
RawAttr = tuple[str, int, str, int]
#: ``(offset of '{', children, offset of '}')``.
RawBlock = tuple[int, list["RawNode"], int]
#: ``(ID token, XML tag token or None, attributes, block or None, end offset)``.
RawNode = tuple[RawTok, RawTok | None, list[RawAttr], RawBlock | None, int]
#: ``("num" | "name" | "str", text, start, end)``, ``("list", [values], start, end)`` or
#: ``("map", [(key token, value)], start, end)``.
RawValue = tuple[str, object, int, int]
#: ``(name with its '=', name start, value)``.
RawField = tuple[str, int, RawValue]
#: ``(offset of '{', fields, offset of '}')``.
RawFields = tuple[int, list[RawField], int]
#: ``("port", direction, name, type or None, default or None, description or None, end)`` or
#: ``("metadata", keyword, name with '=', name start, quoted value, value end)``.
RawPort = tuple[object, ...]
#: ``(kind, ID, editable token or None, attributes, (offset of '{', items, offset of '}') or None, end)``.
RawModel = tuple[RawTok, RawTok, RawTok | None, list[RawAttr], tuple[int, list[RawPort], int] | None, int]
#: In a ``ros`` leaf's body: ``("port", role, port name, field, default or None, end)`` or
#: ``("field", RawField)`` (an option or the description).
RawRosItem = tuple[object, ...]
#: ``(offset of '{', items, offset of '}')``.
RawRosBody = tuple[int, list[RawRosItem], int]
#: A top-level item: ``(kind, keyword offset, end offset, parts...)``; see the parsers.
RawItem = tuple[object, ...]

# Token patterns (the same text as in grammars/cbt.lark).
WS = r"[ \t\f\r\n\ufeff]+"
LINE_COMMENT = r"\/\/[^\n]*"
BLOCK_COMMENT = r"\/\*(?:[^*]|\*(?!\/))*\*\/"
NODE_ID = r"[^\W\d][\w.:\-]*"
NAME = r"[^\W\d][\w.\-]*"
TYPE = r"[^\W\d][\w:<>,.*&\-]*"
ATTR = r"[^\W\d:][\w.:\-]*[ \t]*="
QATTR = r'"(?:[^"\\\n]|\\.)*"[ \t]*='
FIELD = r"[^\W\d][\w]*[ \t]*="
STRING = r'"(?:[^"\\\n]|\\.)*"'
ROS_TYPE = r"[^\W\d]\w*(?:\/\w+)+"
NUMBER = r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?"
KEYWORD_END = r"(?![\w.:\-])"


class Fallback(Exception):
    """The fast parser met something it does not read; lark reads the text instead."""
