"""lark's syntax errors as sentences: what was expected, in words, and which bracket is still open.

lark says which terminals the LALR parser could take at the error (``{'RBRACE', 'NODE_ID', …}``); this
module names them as a person would (`}`, a node ID, an attribute ``name="value"``) and scans the
text before the error for the brackets still open, so that a missing ``}`` reads "expected `}` to close
the children of Sequence opened at 12:5" and points at the place where the file ended.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from costbt_dsl.diagnostics import Diagnostic, SourceSpan, error
from costbt_dsl.frontends._cbt_raw import BLOCK_COMMENT, LINE_COMMENT, STRING

__all__ = ["syntax_error"]

_TOP_WORDS = ("root", "include", "tree", "models", "task", "cost", "weights")
_KINDS = ("action", "condition", "control", "decorator", "subtree")
_WORDS: dict[str, str] = {
    "NODE_ID": "a node ID",
    "NAME": "a name",
    "STRING": 'a quoted string ("…")',
    "ATTR": 'an attribute (name="value")',
    "QATTR": 'an attribute (name="value")',
    "FIELD": "a field (name = value)",
    "NUMBER": "a number",
    "TYPE": "a port type",
    "LBRACE": "`{`",
    "RBRACE": "`}`",
    "LSQB": "`[`",
    "RSQB": "`]`",
    "COLON": "`:`",
    "COMMA": "`,`",
    "EQUAL": "`=`",
    "LESSTHAN": "`<`",
    "MORETHAN": "`>`",
    "KIND": "a node model (action, condition, control, decorator or subtree)",
    "DIRECTION": "a port (in, out or inout)",
    "METADATA": "`metadata`",
    "RULE_KIND": "`rule` or `default`",
    "EDITABLE": "`editable`",
    "MODEL": "`model`",
    "$END": "the end of the file",
}
_TOP_TERMINALS = frozenset({"ROOT", "INCLUDE", "TREE", "MODELS", "TASK", "COST", "WEIGHTS"})
_ORDER = list(_WORDS)
# Strings, comments, brackets, attribute or field names (with their `=`), and other words or characters.
_SCAN = re.compile(
    rf"({STRING})|{LINE_COMMENT}|{BLOCK_COMMENT}|([{{}}\[\]])"
    rf"|([^\s{{}}\[\]\"/]+?[ \t]*=(?!=))|([^\s{{}}\[\]\"/:,=<>]+|.)",
    re.DOTALL,
)


@dataclass(frozen=True, slots=True)
class _Open:
    bracket: str
    offset: int
    label: str


def _position(text: str, offset: int) -> tuple[int, int]:
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1) + 1


def _label(recent: list[tuple[str, str]]) -> str:
    """What a ``{`` opens, from the tokens before it (``kind`` is s(tring), a(ttr), w(ord))."""
    if not recent:
        return "the block"
    if recent[-1][0] == "a" or recent[-1][1] in (":", ","):
        return "the map"
    i = len(recent) - 1
    while i >= 1 and recent[i][0] == "s" and recent[i - 1][0] == "a":
        i -= 2
    if i >= 2 and recent[i][1] == ">" and recent[i - 2][1] == "<":
        i -= 3
    if i >= 0 and recent[i][1] == "editable":
        i -= 1
    if i < 0:
        return "the block"
    word = recent[i][1]
    before = recent[i - 1][1] if i >= 1 else ""
    if word in ("models", "weights") and not before:
        return f"the {word} block"
    if word == "model" and before == "cost":
        return "the cost model"
    if word in ("rule", "default") and not before:
        return "the rule" if word == "rule" else "the default rule"
    if word in ("tree", "task") and not before:
        return f"the {word}"
    if before in ("tree", "task"):
        return f"{before} {word}"
    if before in _KINDS:
        return f"the ports of model {word}"
    return f"the children of {word}"


def _open_brackets(text: str, end: int) -> tuple[list[_Open], int | None]:
    """The brackets still open at offset ``end``, and the first line inside a block that starts with a
    top-level keyword (a hint that a ``}`` is missing before it)."""
    stack: list[_Open] = []
    recent: list[tuple[str, str]] = []
    suspicious: int | None = None
    for m in _SCAN.finditer(text, 0, end):
        if m.group(1) is not None:
            recent.append(("s", m.group(1)))
        elif m.group(2) is not None:
            c = m.group(2)
            if c in "{[":
                stack.append(_Open(c, m.start(), _label(recent) if c == "{" else "the list"))
            elif stack:
                stack.pop()
            recent = []
        elif m.group(3) is not None:
            recent.append(("a", m.group(3)))
        elif m.group(4) is not None and not m.group(4).isspace():
            word = m.group(4)
            recent.append(("w", word))
            at_line_start = m.start() == 0 or text[m.start() - 1] == "\n"
            if stack and suspicious is None and at_line_start and word in _TOP_WORDS:
                suspicious = m.start()
            if len(recent) > 64:
                del recent[:32]
    return stack, suspicious


def _expected(names: set[str] | frozenset[str]) -> str:
    words: list[str] = []
    if names & _TOP_TERMINALS:
        words.append("a top-level item (root, include, tree, models, task, cost model or weights)")
    known = sorted((n for n in names if n in _WORDS), key=_ORDER.index)
    words.extend(dict.fromkeys(_WORDS[n] for n in known))
    if not words:
        return "something else"
    if len(words) == 1:
        return words[0]
    return ", ".join(words[:-1]) + " or " + words[-1]


def _found(kind: str, value: str) -> str:
    if kind == "$END":
        return "the end of the file"
    if kind in ("STRING", "QATTR"):
        shown = value if len(value) <= 30 else value[:27] + '..."'
        return f"the string {shown}"
    if kind == "NUMBER":
        return f"the number {value}"
    if len(value) == 1 and not value.isalnum():
        return f"`{value}`"
    shown = value if len(value) <= 30 else value[:27] + "..."
    return f"the word '{shown.rstrip()}'"


def _span(path: str, text: str, offset: int, width: int = 1) -> SourceSpan:
    line, column = _position(text, offset)
    return SourceSpan(path, line, column, line, column + width)


def syntax_error(exc: UnexpectedInput, text: str, path: str) -> Diagnostic:
    """The diagnostic for one lark syntax error in ``text``."""
    offset = exc.pos_in_stream if exc.pos_in_stream is not None else len(text)
    if isinstance(exc, UnexpectedCharacters):
        char = text[offset : offset + 1]
        if char == '"':
            msg = 'this string is not closed: a string ends with " on the same line (write \\n for a line break)'
            return error("CBT003", msg, _span(path, text, offset))
        if text.startswith("/*", offset):
            return error("CBT003", "this comment is not closed with */", _span(path, text, offset, 2))
        stack, _ = _open_brackets(text, offset)
        shown = repr(char)[1:-1] if char.isprintable() else f"U+{ord(char):04X}"
        msg = f"expected {_expected(exc.allowed or set())}, found the character '{shown}'"
        if stack:
            line, column = _position(text, stack[-1].offset)
            msg += f" (in {stack[-1].label}, opened at {line}:{column})"
        return error("CBT001", msg, _span(path, text, offset))
    assert isinstance(exc, UnexpectedToken)
    token = exc.token
    kind = token.type
    value = str(token)
    expected = set(exc.expected or ())
    if kind == "$END":
        offset = len(text)
    stack, suspicious = _open_brackets(text, offset)
    if kind == "$END" and stack:
        top = stack[-1]
        close = "}" if top.bracket == "{" else "]"
        line, column = _position(text, top.offset)
        msg = f"expected `{close}` to close {top.label} opened at {line}:{column}, but the file ends"
        if suspicious is not None:
            s_line, _ = _position(text, suspicious)
            word = text[suspicious:].split(None, 1)[0]
            msg += f" (line {s_line} starts with '{word}' inside it: is a `}}` missing before it?)"
        end = text.rstrip()
        return error("CBT002", msg, _span(path, text, len(end)), ("opened here", _span(path, text, top.offset)))
    if kind in ("RBRACE", "RSQB") and value in "}]":
        if not stack:
            msg = f"`{value}` closes nothing: every bracket before it is closed already"
            return error("CBT002", msg, _span(path, text, offset))
        top = stack[-1]
        wanted = "}" if top.bracket == "{" else "]"
        if wanted != value:
            line, column = _position(text, top.offset)
            msg = f"expected `{wanted}` to close {top.label} opened at {line}:{column}, found `{value}`"
            return error("CBT002", msg, _span(path, text, offset), ("opened here", _span(path, text, top.offset)))
    msg = f"expected {_expected(expected)}, found {_found(kind, value)}"
    if expected == {"STRING"} and kind in ("NUMBER", "NAME", "NODE_ID", "TYPE"):
        msg += ' (attribute values are always quoted, as in XML: name="value")'
    elif "FIELD" in expected and kind in ("NAME", "NODE_ID", "STRING"):
        msg += " (fields are written name = value)"
    elif stack:
        line, column = _position(text, stack[-1].offset)
        msg += f" (in {stack[-1].label}, opened at {line}:{column})"
    return error("CBT001", msg, _span(path, text, offset, max(1, len(value)) if kind != "$END" else 1))
