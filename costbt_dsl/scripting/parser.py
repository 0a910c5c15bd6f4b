"""Front end of the scripting language: text → :class:`~.ast.Program`, or a located :class:`ScriptSyntaxError`.

The grammar is ``grammars/script.lark`` (package ``costbt_dsl.grammars``), parsed LALR(1) with
lark's basic (context-free) lexer, like BT.CPP's own tokenizer: the token stream never depends on
the parser state. The lark tree is turned into :mod:`.ast` dataclasses here; no ``lark.Tree``
leaves this module.

Syntax errors say what is wrong in words (``missing operand after '+'``, ``unexpected ')'``,
``unterminated string``, ``invalid number '65.'``) and carry the 0-based offset of the problem.
What BT.CPP 4.10 rejects when a tree is loaded, this rejects too, with two additions that BT.CPP
leaves to run time or gets wrong (see :mod:`costbt_dsl.scripting` for the full list):

* an assignment whose left side is not a (possibly parenthesised) variable name, e.g.
  ``1 + x := 3`` (BT.CPP parses it and throws when it runs);
* an integer literal outside int64 (BT.CPP silently reads it as 0).

A script longer than :data:`MAX_SCRIPT_LENGTH` characters is refused (:class:`~.errors.ScriptTooLong`)
before it is lexed: parsing is linear, but lark's LALR parser with positions spends about 25 rule
reductions on every statement, so 300,000 statements took over a minute.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Iterator
from functools import cache
from importlib.resources import files

from lark import Lark, Token, Tree
from lark.exceptions import UnexpectedCharacters, UnexpectedEOF, UnexpectedInput, UnexpectedToken

from costbt_dsl.scripting.ast import Assign, Binary, Compare, Expr, Literal, Name, Program, Ternary, Unary
from costbt_dsl.scripting.errors import ScriptSyntaxError, ScriptTooLong

__all__ = ["MAX_SCRIPT_LENGTH", "parse"]

INT64_MAX = 2**63 - 1
#: The longest script costbt parses, in characters (a few thousand statements; real scripts are a few lines).
MAX_SCRIPT_LENGTH = 100_000

_WHITESPACE = " \t\r\n"  # the only characters BT.CPP skips
_HEX = re.compile(r"0[xX][0-9a-fA-F]+\Z")
_DECIMAL = re.compile(r"[0-9]+\Z")
_REAL = re.compile(r"[0-9]+(?:\.[0-9]+(?:[eE][+-]?[0-9]+)?|[eE][+-]?[0-9]+)\Z")
_MANTISSA_DIGITS = re.compile(r"[1-9]")

# Terminals that can start an operand, and those after which an operand must follow.
_OPERAND_START = frozenset({"NUMBER", "STRING", "NAME", "TRUE", "FALSE", "_LPAR", "MINUS", "BANG", "TILDE"})
_OPERATORS = frozenset(
    {
        "ASSIGN_OP",
        "CMP_OP",
        "OROR",
        "ANDAND",
        "DOTDOT",
        "PIPE",
        "AMP",
        "CARET",
        "PLUS",
        "MINUS",
        "STAR",
        "SLASH",
        "BANG",
        "TILDE",
        "_QUESTION",
        "_COLON",
        "_LPAR",
    }
)


class _Located(Exception):
    """A located problem found by the lexer callback or the AST builder; becomes a ScriptSyntaxError."""

    def __init__(self, message: str, offset: int) -> None:
        super().__init__(message)
        self.message = message
        self.offset = offset


def _number_text_error(text: str) -> str:
    """Why a number-like run is not a literal."""
    if text[:2] in ("0x", "0X"):
        return f"invalid hexadecimal number '{text}'"
    if re.fullmatch(r"[0-9]+\.", text) or re.match(r"[0-9]+\.[^0-9]", text):
        return f"invalid number '{text}' (a real needs digits after the '.')"
    if re.match(r"[0-9]+(?:\.[0-9]+)?[eE][+-]?(?![0-9])", text):
        return f"invalid number '{text}' (the exponent has no digits)"
    return f"invalid number '{text}'"


def _number_value(text: str) -> int | float:
    """The value of a well-formed NUMBER run (an int for decimal/hex, else a float)."""
    if text[1:2] in ("x", "X"):
        return int(text, 16)
    if _DECIMAL.match(text):
        return int(text)
    return float(text)


def _check_number(token: Token) -> Token:
    """Lexer callback: reject a NUMBER run BT.CPP's tokenizer marks as an error, or one out of range."""
    text = str(token)
    offset = token.start_pos or 0
    if not (_DECIMAL.match(text) or _HEX.match(text) or _REAL.match(text)):
        raise _Located(_number_text_error(text), offset)
    shown = text if len(text) <= 30 else f"{text[:27]}... ({len(text)} characters)"
    if _DECIMAL.match(text) and len(text.lstrip("0")) > 19:  # beyond int64 (and int() refuses 4300 digits)
        raise _Located(f"integer literal '{shown}' is out of range (int64)", offset)
    value = _number_value(text)
    if isinstance(value, int):
        if value > INT64_MAX:
            raise _Located(f"integer literal '{shown}' is out of range (int64)", offset)
    elif value == float("inf") or (value == 0.0 and _MANTISSA_DIGITS.search(re.split("[eE]", text)[0])):
        raise _Located(f"real literal '{shown}' is out of range (double)", offset)
    return token


@cache
def _lark() -> Lark:
    """The compiled grammar (built once per process)."""
    grammar = files("costbt_dsl.grammars").joinpath("script.lark").read_text(encoding="utf-8")
    return Lark(
        grammar,
        parser="lalr",
        lexer="basic",
        propagate_positions=True,
        maybe_placeholders=False,
        lexer_callbacks={"NUMBER": _check_number},
    )


# --------------------------------------------------------------------------------------------
# Lark tree → AST
# --------------------------------------------------------------------------------------------


def _pos(node: Tree[Token] | Token) -> int:
    if isinstance(node, Token):
        return node.start_pos or 0
    return node.meta.start_pos


def _build(tree: Tree[Token] | Token) -> Expr:
    """Convert one lark subtree (an expression) to its AST node."""
    if isinstance(tree, Token):  # pragma: no cover - every expression is a rule node
        raise AssertionError(f"unexpected token {tree!r}")
    kind = tree.data
    ch = tree.children
    pos = tree.meta.start_pos
    if kind == "number":
        return Literal(_number_value(str(ch[0])), pos)
    if kind == "string":
        return Literal(str(ch[0])[1:-1], pos)
    if kind == "name":
        return Name(str(ch[0]), pos)
    if kind == "true":
        return Literal(1.0, pos)
    if kind == "false":
        return Literal(0.0, pos)
    if kind == "group":
        return _build(ch[0])
    if kind == "unary":
        return Unary(str(ch[0]), _build(ch[1]), pos)
    if kind == "binary":
        return Binary(str(ch[1]), _build(ch[0]), _build(ch[2]), pos)
    if kind == "compare":
        operands = tuple(_build(c) for c in ch[0::2])
        return Compare(tuple(str(c) for c in ch[1::2]), operands, pos)
    if kind == "ternary":
        return Ternary(_build(ch[0]), _build(ch[1]), _build(ch[2]), pos)
    if kind == "assign":
        op = str(ch[1])
        target = _build(ch[0])
        if not isinstance(target, Name):
            raise _Located(f"the left side of '{op}' must be a variable name (a blackboard entry)", _pos(ch[0]))
        return Assign(op, target.name, _build(ch[2]), pos)
    raise AssertionError(f"unknown rule {kind}")  # pragma: no cover


# --------------------------------------------------------------------------------------------
# Error messages
# --------------------------------------------------------------------------------------------


def _tokens_before(source: str, offset: int) -> Iterator[Token]:
    """The tokens that start before ``offset`` (lexing stops at the first lexical problem)."""
    try:
        for tok in _lark().lex(source):
            if (tok.start_pos or 0) >= offset:
                return
            yield tok
    except (UnexpectedInput, _Located):
        return


def _shown(tok: Token) -> str:
    return "end of script" if tok.type == "$END" else f"'{tok}'"


def _end_offset(source: str) -> int:
    return len(source.rstrip(_WHITESPACE))


def _open_construct(tokens: list[Token]) -> str | None:
    """The innermost construct still open after ``tokens``: ``'('``, ``'?'`` or None."""
    stack: list[str] = []
    for tok in tokens:
        if tok.type in ("_LPAR", "_QUESTION"):
            stack.append(tok.type)
        elif tok.type == "_RPAR":
            while stack and stack.pop() != "_LPAR":
                pass
        elif tok.type == "_COLON" and stack and stack[-1] == "_QUESTION":
            stack.pop()
    return stack[-1] if stack else None


def _unexpected_token(err: UnexpectedToken, source: str) -> ScriptSyntaxError:
    tok: Token = err.token
    at_end = tok.type == "$END"
    offset = _end_offset(source) if at_end else (tok.start_pos or 0)
    before = list(_tokens_before(source, offset))
    prev = before[-1] if before else None
    open_ = _open_construct(before)
    expected = set(err.expected)

    def fail(message: str) -> ScriptSyntaxError:
        return ScriptSyntaxError(message, offset, source)

    wants_operand = bool(expected) and expected <= _OPERAND_START
    if wants_operand and prev is not None and prev.type in _OPERATORS:
        if prev.type == "_LPAR" and tok.type == "_RPAR":
            return fail("empty parentheses")
        found = "" if at_end else f" (found {_shown(tok)})"
        return fail(f"missing operand after '{prev}'{found}")
    if prev is None and tok.type == "_SEMI":
        return fail("unexpected ';' (a script cannot start with ';')")
    if at_end:
        if open_ == "_LPAR":
            return fail("missing ')'")
        if open_ == "_QUESTION":
            return fail("missing ':' in ternary expression")
        return fail("unexpected end of script")  # pragma: no cover - defensive
    if tok.type == "_RPAR" and open_ != "_LPAR":
        return fail("unexpected ')' (no matching '(')")
    if tok.type == "_COLON" and open_ != "_QUESTION":
        return fail("unexpected ':' (no matching '?')")
    if open_ == "_LPAR":
        return fail(f"unexpected {_shown(tok)}, expected an operator or ')'")
    if open_ == "_QUESTION":
        return fail(f"unexpected {_shown(tok)}, expected an operator or ':' (ternary expression)")
    return fail(f"unexpected {_shown(tok)}")


def _unexpected_character(err: UnexpectedCharacters, source: str) -> ScriptSyntaxError:
    offset = err.pos_in_stream or 0
    ch = source[offset] if offset < len(source) else ""
    if ch == "'":
        return ScriptSyntaxError("unterminated string", offset, source)
    if ch == '"':
        return ScriptSyntaxError("invalid character '\"' (strings use single quotes)", offset, source)
    if ch == ".":
        return ScriptSyntaxError("unexpected '.' (reals need a leading digit, '..' concatenates)", offset, source)
    return ScriptSyntaxError(f"invalid character {ch!r}", offset, source)


def _syntax_error(err: UnexpectedInput, source: str) -> ScriptSyntaxError:
    if isinstance(err, UnexpectedCharacters):
        return _unexpected_character(err, source)
    if isinstance(err, UnexpectedToken):
        return _unexpected_token(err, source)
    if isinstance(err, UnexpectedEOF):  # pragma: no cover - LALR reports the end as a $END token
        return ScriptSyntaxError("unexpected end of script", _end_offset(source), source)
    return ScriptSyntaxError(str(err).splitlines()[0], 0, source)  # pragma: no cover


def _guarded(source: str, step: Callable[[], Program]) -> Program:
    try:
        return step()
    except _Located as err:
        raise ScriptSyntaxError(err.message, err.offset, source) from None
    except UnexpectedInput as err:
        raise _syntax_error(err, source) from None
    except RecursionError:
        raise ScriptSyntaxError("the script is nested too deeply", 0, source) from None


def parse(source: str) -> Program:
    """Parse a script into its syntax tree.

    Args:
        source: the script text (a Script's ``code``, a ``_skipIf`` value …).

    Returns:
        The :class:`~.ast.Program` of one or more statements.

    Raises:
        ScriptSyntaxError: the text is empty (``Empty Script``) or does not parse; a
            :class:`~.errors.ScriptTooLong` when it is longer than :data:`MAX_SCRIPT_LENGTH` characters.
    """
    if len(source) > MAX_SCRIPT_LENGTH:
        message = (
            f"the script is {len(source):,} characters long; costbt parses scripts of at most "
            f"{MAX_SCRIPT_LENGTH:,}: split it over several Script nodes, or compute in a node of your own"
        )
        raise ScriptTooLong(message, 0, source)
    if not source.strip(_WHITESPACE):
        raise ScriptSyntaxError("Empty Script", 0, source)

    def step() -> Program:
        tree = _lark().parse(source)
        return Program(tuple(_build(c) for c in tree.children), source)

    return _guarded(source, step)
