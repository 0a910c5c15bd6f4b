"""A hand-written reader of the DSL that gives the same raw tuples as the lark grammar, several times faster.

lark's LALR parser and lexer spend a few microseconds on every token, too slow for a 100,000-node
file. This reader matches one regular expression per node header and per attribute, and keeps open
nodes on its own stack (any depth). It reads exactly the language of ``grammars/cbt.lark``, with the
same contextual token rules; at anything it does not expect it raises :class:`Fallback`, and the text
goes to lark, which reads it or reports the syntax error. The test suite checks that both readers give
the same result, on every test document and on generated ones.
"""

from __future__ import annotations

import re

from costbt_dsl.frontends._cbt_raw import (
    ATTR,
    BLOCK_COMMENT,
    FIELD,
    KEYWORD_END,
    LINE_COMMENT,
    NAME,
    NODE_ID,
    NUMBER,
    QATTR,
    ROS_TYPE,
    STRING,
    TYPE,
    WS,
    Fallback,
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

__all__ = ["parse_raw_fast"]

# Blanks and comments, matched as a possessive ``(?:...)*+`` would (Python 3.10 has no possessive
# quantifiers): each item must end where it cannot go on, so the engine never tries a shorter split.
_SKIP = rf"(?:{WS}(?![ \t\f\r\n\ufeff])|{LINE_COMMENT}(?![^\n])|{BLOCK_COMMENT})*"
_SKIP_RE = re.compile(_SKIP)
# A node starts with its ID, bare or quoted, unless that is an attribute name (an `=` follows).
_NODE_START = re.compile(
    rf"{_SKIP}(?:({NODE_ID})(?![ \t]*=)|({STRING})(?![ \t]*=))(?:{_SKIP}<{_SKIP}({NODE_ID}){_SKIP}>)?"
)
_ATTR_PAIR = re.compile(rf"{_SKIP}((?:{ATTR}|{QATTR})){_SKIP}({STRING})")
_LBRACE = re.compile(rf"{_SKIP}\{{")
_RBRACE = re.compile(rf"{_SKIP}\}}")
_TOP = re.compile(rf"{_SKIP}(root|include|tree|models|task|cost|weights|ros){KEYWORD_END}")
_IDENT = re.compile(rf"{_SKIP}(?:({NAME})|({STRING}))")
_STRING = re.compile(rf"{_SKIP}({STRING})")
_KIND = re.compile(rf"{_SKIP}((?:action|condition|control|decorator|subtree){KEYWORD_END})")
_EDITABLE = re.compile(rf"{_SKIP}(editable{KEYWORD_END})")
_PORT_ITEM = re.compile(rf"{_SKIP}((?:inout|in|out|metadata){KEYWORD_END})")
_TYPE = re.compile(rf"{_SKIP}(?:({TYPE})|({STRING}))")
_PUNCT = {c: re.compile(rf"{_SKIP}{re.escape(c)}") for c in ":=,[]<>"}
_MODEL_KW = re.compile(rf"{_SKIP}(model{KEYWORD_END})")
_RULE_KIND = re.compile(rf"{_SKIP}((?:rule|default){KEYWORD_END})")
_FIELD = re.compile(rf"{_SKIP}({FIELD})")
_VALUE = re.compile(rf"{_SKIP}(?:({NUMBER})|({NAME})|({STRING}))")
_END = re.compile(rf"{_SKIP}\Z")
_NAME_TOK = re.compile(rf"{_SKIP}({NAME})")
_ROS_TYPE = re.compile(rf"{_SKIP}(?:({ROS_TYPE})|({STRING}))")
_ROS_ROLE = re.compile(rf"{_SKIP}((?:feedback|in|out){KEYWORD_END})")
_ROS_FIELD = re.compile(rf"{_SKIP}(?:({NAME})|({STRING}))")
_ROS_DEFAULT = re.compile(rf"{_SKIP}(default{KEYWORD_END})")


class _Reader:
    def __init__(self, text: str) -> None:
        self.text = text
        self.pos = 0

    def need(self, pattern: re.Pattern[str]) -> re.Match[str]:
        m = pattern.match(self.text, self.pos)
        if m is None:
            raise Fallback
        self.pos = m.end()
        return m

    def want(self, pattern: re.Pattern[str]) -> re.Match[str] | None:
        m = pattern.match(self.text, self.pos)
        if m is not None:
            self.pos = m.end()
        return m

    def attrs(self) -> list[RawAttr]:
        out: list[RawAttr] = []
        text, match = self.text, _ATTR_PAIR.match
        m = match(text, self.pos)
        while m is not None:
            out.append((m.group(1), m.start(1), m.group(2), m.end(2)))
            self.pos = m.end()
            m = match(text, self.pos)
        return out

    def ident(self) -> RawTok | None:
        m = self.want(_IDENT)
        if m is None:
            return None
        g = 1 if m.group(1) is not None else 2
        return (m.group(g), m.start(g), m.end(g))

    # -- document ------------------------------------------------------------------------
    def document(self) -> list[RawItem]:
        items: list[RawItem] = []
        while self.want(_END) is None:
            m = self.need(_TOP)
            kw, start = m.group(1), m.start(1)
            if kw == "root":
                attrs = self.attrs()
                items.append(("header", start, attrs[-1][3] if attrs else m.end(1), attrs))
            elif kw == "include":
                p = self.need(_STRING)
                attrs = self.attrs()
                path = (p.group(1), p.start(1), p.end(1))
                items.append(("include", start, attrs[-1][3] if attrs else p.end(1), path, attrs))
            elif kw == "tree":
                ident = self.ident()
                attrs = self.attrs()
                lb = self.need(_LBRACE).end() - 1
                nodes, rb = self.nodes()
                items.append(("tree", start, rb + 1, ident, attrs, (lb, nodes, rb)))
            elif kw == "models":
                lb = self.need(_LBRACE).end() - 1
                models, rb = self.models()
                items.append(("models", start, rb + 1, (lb, models, rb)))
            elif kw == "task":
                ident = self.ident()
                fields = self.fields()
                items.append(("task", start, fields[2] + 1, ident, fields))
            elif kw == "cost":
                self.need(_MODEL_KW)
                fields = self.fields()
                items.append(("cost", start, fields[2] + 1, fields))
            elif kw == "ros":
                items.append(self.ros(start))
            else:
                lb = self.need(_LBRACE).end() - 1
                rules: list[tuple[RawTok, RawFields]] = []
                while (k := self.want(_RULE_KIND)) is not None:
                    rules.append(((k.group(1), k.start(1), k.end(1)), self.fields()))
                rb = self.need(_RBRACE).end() - 1
                items.append(("weights", start, rb + 1, (lb, rules, rb)))
        return items

    # -- ROS leaves ----------------------------------------------------------------------
    def ros(self, start: int) -> RawItem:
        """A ``ros`` item after its keyword: the interface settings or a declared leaf."""
        w = self.need(_NAME_TOK)
        word: RawTok = (w.group(1), w.start(1), w.end(1))
        if _LBRACE.match(self.text, self.pos) is not None:
            fields = self.fields()
            return ("ros_settings", start, fields[2] + 1, word, fields)
        ident = self.ident()
        if ident is None:
            raise Fallback
        n = self.need(_STRING)
        name: RawTok = (n.group(1), n.start(1), n.end(1))
        t = self.need(_ROS_TYPE)
        g = 1 if t.group(1) is not None else 2
        type_: RawTok = (t.group(g), t.start(g), t.end(g))
        lb = self.need(_LBRACE).end() - 1
        items: list[RawRosItem] = []
        while True:
            if (f := self.want(_FIELD)) is not None:  # first, as the grammar's FIELD.2 wins over ROS_ROLE
                items.append(("field", (f.group(1), f.start(1), self.value())))
            elif (r := self.want(_ROS_ROLE)) is not None:
                items.append(self.ros_port((r.group(1), r.start(1), r.end(1))))
            else:
                break
        rb = self.need(_RBRACE).end() - 1
        body: RawRosBody = (lb, items, rb)
        return ("ros_leaf", start, rb + 1, word, ident, name, type_, body)

    def ros_port(self, role: RawTok) -> RawRosItem:
        port = self.ident()
        if port is None:
            raise Fallback
        self.need(_PUNCT["="])
        f = self.need(_ROS_FIELD)
        g = 1 if f.group(1) is not None else 2
        field: RawTok = (f.group(g), f.start(g), f.end(g))
        default: RawTok | None = None
        end = field[2]
        if self.want(_ROS_DEFAULT) is not None:
            d = self.need(_STRING)
            default = (d.group(1), d.start(1), d.end(1))
            end = default[2]
        return ("port", role, port, field, default, end)

    # -- nodes ---------------------------------------------------------------------------
    def nodes(self) -> tuple[list[RawNode], int]:
        """The nodes of a block whose ``{`` was read, and the offset of its ``}``."""
        text = self.text
        pos = self.pos
        node_start, attr_pair, lbrace, rbrace = _NODE_START.match, _ATTR_PAIR.match, _LBRACE.match, _RBRACE.match
        children: list[RawNode] = []
        open_nodes: list[tuple[list[RawNode], RawTok, RawTok | None, list[RawAttr], int]] = []
        while True:
            m = node_start(text, pos)
            if m is not None:
                g = 1 if m.group(1) is not None else 2
                ident: RawTok = (m.group(g), m.start(g), m.end(g))
                pos = m.end()
                end = m.end(g)
                tag: RawTok | None = None
                if m.group(3) is not None:
                    tag = (m.group(3), m.start(3), m.end(3))
                    end = tag[2]
                attrs: list[RawAttr] = []
                a = attr_pair(text, pos)
                while a is not None:
                    attrs.append((a.group(1), a.start(1), a.group(2), a.end(2)))
                    pos = end = a.end()
                    a = attr_pair(text, pos)
                b = lbrace(text, pos)
                if b is not None:
                    pos = b.end()
                    open_nodes.append((children, ident, tag, attrs, pos - 1))
                    children = []
                else:
                    children.append((ident, tag, attrs, None, end))
                continue
            m = rbrace(text, pos)
            if m is None:
                self.pos = pos
                raise Fallback
            pos = m.end()
            if not open_nodes:
                self.pos = pos
                return children, pos - 1
            parent, ident, tag, attrs, lb = open_nodes.pop()
            block: RawBlock = (lb, children, pos - 1)
            parent.append((ident, tag, attrs, block, pos))
            children = parent

    # -- models --------------------------------------------------------------------------
    def models(self) -> tuple[list[RawModel], int]:
        models: list[RawModel] = []
        while (k := self.want(_KIND)) is not None:
            kind = (k.group(1), k.start(1), k.end(1))
            ident = self.ident()
            if ident is None:
                raise Fallback
            end = ident[2]
            e = self.want(_EDITABLE)
            editable = (e.group(1), e.start(1), e.end(1)) if e is not None else None
            if editable is not None:
                end = editable[2]
            attrs = self.attrs()
            if attrs:
                end = attrs[-1][3]
            body: tuple[int, list[RawPort], int] | None = None
            b = self.want(_LBRACE)
            if b is not None:
                items: list[RawPort] = []
                while (p := self.want(_PORT_ITEM)) is not None:
                    items.append(self.port_item(p))
                rb = self.need(_RBRACE).end() - 1
                body = (b.end() - 1, items, rb)
                end = rb + 1
            models.append((kind, ident, editable, attrs, body, end))
        return models, self.need(_RBRACE).end() - 1

    def port_item(self, p: re.Match[str]) -> RawPort:
        word: RawTok = (p.group(1), p.start(1), p.end(1))
        if word[0] == "metadata":
            a = self.need(_ATTR_PAIR)
            return ("metadata", word, a.group(1), a.start(1), a.group(2), a.end(2))
        name = self.ident()
        if name is None:
            raise Fallback
        end = name[2]
        type_: RawTok | None = None
        default: RawTok | None = None
        description: RawTok | None = None
        if self.want(_PUNCT[":"]) is not None:
            t = self.need(_TYPE)
            g = 1 if t.group(1) is not None else 2
            type_ = (t.group(g), t.start(g), t.end(g))
            end = type_[2]
        if self.want(_PUNCT["="]) is not None:
            d = self.need(_STRING)
            default = (d.group(1), d.start(1), d.end(1))
            end = default[2]
        s = self.want(_STRING)
        if s is not None:
            description = (s.group(1), s.start(1), s.end(1))
            end = description[2]
        return ("port", word, name, type_, default, description, end)

    # -- fields --------------------------------------------------------------------------
    def fields(self) -> RawFields:
        lb = self.need(_LBRACE).end() - 1
        out: list[RawField] = []
        while (f := self.want(_FIELD)) is not None:
            out.append((f.group(1), f.start(1), self.value()))
        return (lb, out, self.need(_RBRACE).end() - 1)

    def value(self) -> RawValue:
        m = self.want(_VALUE)
        if m is not None:
            g = m.lastindex or 1
            kind = ("num", "name", "str")[g - 1]
            return (kind, m.group(g), m.start(g), m.end(g))
        if (b := self.want(_PUNCT["["])) is not None:
            items: list[RawValue] = []
            if self.want(_PUNCT["]"]) is None:
                items.append(self.value())
                while self.want(_PUNCT[","]) is not None:
                    if self.want(_PUNCT["]"]) is not None:
                        return ("list", items, b.end() - 1, self.pos)
                    items.append(self.value())
                self.need(_PUNCT["]"])
            return ("list", items, b.end() - 1, self.pos)
        b = self.need(_LBRACE)
        entries: list[tuple[RawTok, RawValue]] = []
        if self.want(_RBRACE) is None:
            entries.append(self.entry())
            while self.want(_PUNCT[","]) is not None:
                if self.want(_RBRACE) is not None:
                    return ("map", entries, b.end() - 1, self.pos)
                entries.append(self.entry())
            self.need(_RBRACE)
        return ("map", entries, b.end() - 1, self.pos)

    def entry(self) -> tuple[RawTok, RawValue]:
        key = self.ident()
        if key is None:
            raise Fallback
        self.need(_PUNCT[":"])
        return (key, self.value())


def parse_raw_fast(text: str) -> list[RawItem]:
    """Read ``text`` into raw tuples; raises :class:`Fallback` at anything unexpected."""
    return _Reader(text).document()
