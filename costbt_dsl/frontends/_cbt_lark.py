"""The lark side of the DSL: the compiled grammar and the Transformer from its parse to the raw tuples.

The parser is LALR(1) with lark's contextual lexer, so a keyword is one only where the grammar has
it. The Transformer runs inline (``Lark(transformer=…)``): lark calls it as each rule is reduced and
builds no parse tree, and it returns the tuples of :mod:`costbt_dsl.frontends._cbt_raw`, with every
position taken from the tokens themselves (offsets; the builder turns them into lines and columns).
"""

from __future__ import annotations

from functools import cache
from importlib.resources import files

from lark import Lark, Token, Transformer

from costbt_dsl.frontends._cbt_raw import (
    RawAttr,
    RawBlock,
    RawField,
    RawFields,
    RawItem,
    RawModel,
    RawNode,
    RawPort,
    RawRosBody,
    RawRosItem,
    RawTok,
    RawValue,
)

__all__ = ["grammar_text", "lark_parser", "parse_raw"]

_VALUE_KINDS = {"NUMBER": "num", "NAME": "name", "STRING": "str"}


def _tok(t: Token) -> RawTok:
    return (str(t), t.start_pos or 0, t.end_pos or 0)


def _attrs(children: list[object]) -> list[RawAttr]:
    """The ``name=`` / value token pairs among ``children``, in order."""
    out: list[RawAttr] = []
    name: Token | None = None
    for c in children:
        if isinstance(c, Token):
            if c.type in ("ATTR", "QATTR"):
                name = c
            elif c.type == "STRING" and name is not None:
                out.append((str(name), name.start_pos or 0, str(c), c.end_pos or 0))
                name = None
    return out


def _value(c: object) -> RawValue:
    if isinstance(c, Token):
        return (_VALUE_KINDS[c.type], str(c), c.start_pos or 0, c.end_pos or 0)
    assert isinstance(c, tuple)
    return c


class _ToRaw(Transformer[Token, object]):
    """Each rule of ``cbt.lark`` to its raw tuple (see :mod:`costbt_dsl.frontends._cbt_raw`)."""

    def start(self, c: list[object]) -> list[RawItem]:
        return [x for x in c if isinstance(x, tuple)]

    def header(self, c: list[object]) -> RawItem:
        kw = c[0]
        assert isinstance(kw, Token)
        attrs = _attrs(c[1:])
        return ("header", kw.start_pos, attrs[-1][3] if attrs else kw.end_pos, attrs)

    def include(self, c: list[object]) -> RawItem:
        kw, path = c[0], c[1]
        assert isinstance(kw, Token) and isinstance(path, Token)
        attrs = _attrs(c[2:])
        return ("include", kw.start_pos, attrs[-1][3] if attrs else path.end_pos, _tok(path), attrs)

    def tree(self, c: list[object]) -> RawItem:
        kw, rb = c[0], c[-1]
        assert isinstance(kw, Token) and isinstance(rb, Token)
        second = c[1]
        ident = _tok(second) if isinstance(second, Token) and second.type in ("NAME", "STRING") else None
        lb = next(x for x in c if isinstance(x, Token) and x.type == "LBRACE")
        head = c[: c.index(lb)]
        nodes = [x for x in c if isinstance(x, tuple)]
        block: RawBlock = (lb.start_pos or 0, nodes, rb.start_pos or 0)  # type: ignore[arg-type]
        return ("tree", kw.start_pos, rb.end_pos, ident, _attrs(head), block)

    def node(self, c: list[object]) -> RawNode:
        ident = c[0]
        assert isinstance(ident, Token)
        tag: RawTok | None = None
        block: RawBlock | None = None
        end = ident.end_pos or 0
        for x in c[1:]:
            if isinstance(x, tuple):
                if len(x) == 2:
                    tag = x[1]
                    end = tag[2]
                else:
                    block = x  # type: ignore[assignment]
        attrs = _attrs(c)
        if attrs:
            end = attrs[-1][3]
        if block is not None:
            end = block[2] + 1
        return (_tok(ident), tag, attrs, block, end)

    def xml_tag(self, c: list[Token]) -> tuple[str, RawTok]:
        return ("tag", _tok(c[0]))

    def block(self, c: list[object]) -> RawBlock:
        lb, rb = c[0], c[-1]
        assert isinstance(lb, Token) and isinstance(rb, Token)
        return (lb.start_pos or 0, c[1:-1], rb.start_pos or 0)  # type: ignore[return-value]

    def models(self, c: list[object]) -> RawItem:
        kw, lb, rb = c[0], c[1], c[-1]
        assert isinstance(kw, Token) and isinstance(lb, Token) and isinstance(rb, Token)
        return ("models", kw.start_pos, rb.end_pos, (lb.start_pos, c[2:-1], rb.start_pos))

    def model(self, c: list[object]) -> RawModel:
        kind, ident = c[0], c[1]
        assert isinstance(kind, Token) and isinstance(ident, Token)
        editable = next((_tok(x) for x in c if isinstance(x, Token) and x.type == "EDITABLE"), None)
        body = next((x for x in c if isinstance(x, tuple)), None)
        attrs = _attrs(c)
        end = ident.end_pos or 0
        if editable is not None:
            end = editable[2]
        if attrs:
            end = attrs[-1][3]
        if body is not None:
            end = body[2] + 1  # type: ignore[operator]
        return (_tok(kind), _tok(ident), editable, attrs, body, end)  # type: ignore[return-value]

    def model_body(self, c: list[object]) -> tuple[int, list[RawPort], int]:
        lb, rb = c[0], c[-1]
        assert isinstance(lb, Token) and isinstance(rb, Token)
        return (lb.start_pos or 0, c[1:-1], rb.start_pos or 0)  # type: ignore[return-value]

    def port(self, c: list[object]) -> RawPort:
        direction, ident = c[0], c[1]
        assert isinstance(direction, Token) and isinstance(ident, Token)
        type_: RawTok | None = None
        default: RawTok | None = None
        description: RawTok | None = None
        end = ident.end_pos or 0
        for x in c[2:]:
            if isinstance(x, tuple):
                if x[0] == "type":
                    type_ = x[1]
                else:
                    default = x[1]
                end = x[1][2]
            elif isinstance(x, Token):
                description = _tok(x)
                end = description[2]
        return ("port", _tok(direction), _tok(ident), type_, default, description, end)

    def port_type(self, c: list[Token]) -> tuple[str, RawTok]:
        return ("type", _tok(c[0]))

    def port_default(self, c: list[Token]) -> tuple[str, RawTok]:
        return ("default", _tok(c[0]))

    def metadata(self, c: list[Token]) -> RawPort:
        return ("metadata", _tok(c[0]), str(c[1]), c[1].start_pos or 0, str(c[2]), c[2].end_pos or 0)

    def task(self, c: list[object]) -> RawItem:
        kw, fields = c[0], c[-1]
        assert isinstance(kw, Token) and isinstance(fields, tuple)
        ident = _tok(c[1]) if len(c) == 3 and isinstance(c[1], Token) else None
        return ("task", kw.start_pos, fields[2] + 1, ident, fields)

    def cost_model(self, c: list[object]) -> RawItem:
        kw, fields = c[0], c[-1]
        assert isinstance(kw, Token) and isinstance(fields, tuple)
        return ("cost", kw.start_pos, fields[2] + 1, fields)

    def weights(self, c: list[object]) -> RawItem:
        kw, lb, rb = c[0], c[1], c[-1]
        assert isinstance(kw, Token) and isinstance(lb, Token) and isinstance(rb, Token)
        return ("weights", kw.start_pos, rb.end_pos, (lb.start_pos, c[2:-1], rb.start_pos))

    def rule(self, c: list[object]) -> tuple[RawTok, RawFields]:
        kind, fields = c[0], c[1]
        assert isinstance(kind, Token) and isinstance(fields, tuple)
        return (_tok(kind), fields)  # type: ignore[return-value]

    def ros_settings(self, c: list[object]) -> RawItem:
        kw, word, fields = c[0], c[1], c[-1]
        assert isinstance(kw, Token) and isinstance(word, Token) and isinstance(fields, tuple)
        return ("ros_settings", kw.start_pos, fields[2] + 1, _tok(word), fields)

    def ros_leaf(self, c: list[object]) -> RawItem:
        kw, kind, ident, name, type_, body = c
        assert isinstance(kw, Token) and isinstance(body, tuple)
        assert isinstance(kind, Token) and isinstance(ident, Token) and isinstance(name, Token)
        assert isinstance(type_, Token)
        return ("ros_leaf", kw.start_pos, body[2] + 1, _tok(kind), _tok(ident), _tok(name), _tok(type_), body)

    def ros_body(self, c: list[object]) -> RawRosBody:
        lb, rb = c[0], c[-1]
        assert isinstance(lb, Token) and isinstance(rb, Token)
        items: list[RawRosItem] = []
        for x in c[1:-1]:
            assert isinstance(x, tuple)
            items.append(x if x[0] == "port" else ("field", x))
        return (lb.start_pos or 0, items, rb.start_pos or 0)

    def ros_port(self, c: list[object]) -> RawRosItem:
        role, ident, field = c[0], c[1], c[2]
        assert isinstance(role, Token) and isinstance(ident, Token) and isinstance(field, Token)
        default: RawTok | None = None
        end = field.end_pos or 0
        if len(c) > 3:
            d = c[3]
            assert isinstance(d, tuple)
            default = d[1]
            end = d[1][2]
        return ("port", _tok(role), _tok(ident), _tok(field), default, end)

    def ros_default(self, c: list[Token]) -> tuple[str, RawTok]:
        return ("default", _tok(c[1]))

    def fields(self, c: list[object]) -> RawFields:
        lb, rb = c[0], c[-1]
        assert isinstance(lb, Token) and isinstance(rb, Token)
        return (lb.start_pos or 0, c[1:-1], rb.start_pos or 0)  # type: ignore[return-value]

    def field(self, c: list[object]) -> RawField:
        name = c[0]
        assert isinstance(name, Token)
        return (str(name), name.start_pos or 0, _value(c[1]))

    def vlist(self, c: list[object]) -> RawValue:
        lb, rb = c[0], c[-1]
        assert isinstance(lb, Token) and isinstance(rb, Token)
        return ("list", [_value(x) for x in c[1:-1]], lb.start_pos or 0, rb.end_pos or 0)

    def vmap(self, c: list[object]) -> RawValue:
        lb, rb = c[0], c[-1]
        assert isinstance(lb, Token) and isinstance(rb, Token)
        return ("map", c[1:-1], lb.start_pos or 0, rb.end_pos or 0)

    def entry(self, c: list[object]) -> tuple[RawTok, RawValue]:
        key = c[0]
        assert isinstance(key, Token)
        return (_tok(key), _value(c[1]))


def grammar_text() -> str:
    """The text of ``grammars/cbt.lark``."""
    return files("costbt_dsl.grammars").joinpath("cbt.lark").read_text(encoding="utf-8")


@cache
def lark_parser() -> Lark:
    """The compiled grammar with the raw Transformer inline (built once per process)."""
    return Lark(
        grammar_text(),
        parser="lalr",
        lexer="contextual",
        maybe_placeholders=False,
        transformer=_ToRaw(),
    )


def parse_raw(text: str) -> list[RawItem]:
    """Parse ``text`` with lark; raises lark's ``UnexpectedInput`` on a syntax error."""
    items: list[RawItem] = lark_parser().parse(text)  # type: ignore[assignment]
    return items
