"""The raw parse of a ``.cbt`` text (:mod:`costbt_dsl.frontends._cbt_raw`) to the IR, every value located.

Both parsers hand their tuples here, so the IR, its spans and the checks that need more than the
grammar (a field written twice, a number that is not finite, an explicit node without ``ID`` …) are
the same whichever parser read the text. Comments are not in the grammar: they are found in the text
and attached by position to the item that follows them (the ``root`` header, a node, tree, include,
node model or task), or, after the last child of a node, to that node's end; a comment anywhere else
has no place in the IR and is not kept, as YAML's ``#`` comments are not.
"""

from __future__ import annotations

import bisect
import math
import operator
import os
import re
from collections.abc import Callable
from contextlib import AbstractContextManager
from itertools import accumulate, repeat
from typing import cast

from costbt_dsl.diagnostics import Diagnostic, SourceSpan, error
from costbt_dsl.frontends._cbt_raw import (
    BLOCK_COMMENT,
    LINE_COMMENT,
    STRING,
    RawAttr,
    RawFields,
    RawItem,
    RawModel,
    RawNode,
    RawPort,
    RawRosBody,
    RawTok,
    RawValue,
)
from costbt_dsl.frontends._construct import frozen_constructor
from costbt_dsl.frontends.includes import LOADING, implicit_tree_count, include_problem, joined_include_path
from costbt_dsl.frontends.node_identity import is_explicit_element, node_identity
from costbt_dsl.frontends.task_fields import COST_MODEL_FIELDS, TASK_FIELDS, WEIGHT_FIELDS
from costbt_dsl.frontends.xml_names import is_xml_name
from costbt_dsl.ir.document import (
    Attribute,
    Document,
    Include,
    Kind,
    Node,
    NodeModel,
    PortDirection,
    PortModel,
    TreeDef,
)
from costbt_dsl.ir.ros import RosLeaf, RosPortMap, RosRole, RosSettings
from costbt_dsl.ir.tasks import CostModel, Task, WeightRule, Weights, WeightSchedule

__all__ = ["MAX_DEPTH", "build_document", "decode_comment"]

#: Nodes nested deeper than this are refused (CBT010): the writers and validators recurse.
MAX_DEPTH = 400

_make_span = frozen_constructor(SourceSpan)
_make_node = frozen_constructor(Node)
_make_attribute = frozen_constructor(Attribute)

# Everything up to the next comment (strings skipped whole), then the comment: one match per comment.
# Only run on text that parsed, so every quote opens a complete string.
_COMMENT_SCAN = re.compile(rf'(?:[^"/]+(?![^"/])|{STRING}|/(?![/*]))*({LINE_COMMENT}|{BLOCK_COMMENT})')
_ESCAPE = re.compile(r"\\(u\{([0-9a-fA-F]{1,6})\}|.)", re.DOTALL)
_SIMPLE_ESCAPES = {'"': '"', "\\": "\\", "n": "\n", "r": "\r", "t": "\t"}
_DIRECTIONS: dict[str, PortDirection] = {"in": "input", "out": "output", "inout": "inout"}
_ROS_ROLES: dict[str, RosRole] = {"in": "input", "out": "output", "feedback": "feedback"}
_ROS_SETTINGS_FIELDS = ("path", "distro")

#: The files being read, of every syntax (outermost first): an include that returns to one is a cycle.
_LOADING = LOADING


class Abort(Exception):
    """Raised inside the builder to stop at a problem already reported."""


def decode_comment(raw: str) -> str:
    """The IR text of a comment: ``/*X*/`` is ``X``; ``//X`` is ``X`` plus a space (as ``<!--X -->``)."""
    if raw.startswith("/*"):
        return raw[2:-2]
    return raw[2:].removesuffix("\r") + " "


def loading(real: str | None, shown: str | None = None) -> AbstractContextManager[None]:
    """Mark ``real`` (shown as ``shown``) as being read (for include cycles) inside the ``with`` block."""
    return _LOADING.loading(real, shown)


def _describe(value: RawValue) -> str:
    kind = value[0]
    if kind == "list":
        return "a list"
    if kind == "map":
        return "a map"
    text = str(value[1])
    shown = text if len(text) <= 30 else text[:27] + "..."
    return {"num": f"the number {shown}", "name": f"the name {shown}"}.get(kind, f"the string {shown}")


class Builder:
    """Turns the raw items of one text into a :class:`Document`, reporting into ``diagnostics``."""

    def __init__(
        self,
        text: str,
        path: str,
        base_dir: str,
        diagnostics: list[Diagnostic],
        load: Callable[[str], tuple[Document | None, list[Diagnostic]]],
    ) -> None:
        self.text = text
        self.path = path
        self.base_dir = base_dir
        self.diagnostics = diagnostics
        self.load = load
        self.starts = [0, *accumulate(map(operator.add, map(len, text.split("\n")), repeat(1)))][:-1]
        self.comments: list[tuple[int, int, str]] = []
        if "//" in text or "/*" in text:
            # Anchored matches, each from the end of the last: one pass over the text. (finditer would
            # retry at every offset after the last comment, which is quadratic and starts inside strings.)
            pos = 0
            match = _COMMENT_SCAN.match
            while (m := match(text, pos)) is not None:
                self.comments.append((m.start(1), m.end(1), decode_comment(m.group(1))))
                pos = m.end()
        self.comment_starts = [c[0] for c in self.comments]
        self.tree_counter = 0

    # -- places and problems -------------------------------------------------------------
    def position(self, offset: int) -> tuple[int, int]:
        """1-based (line, column) of ``offset``."""
        i = bisect.bisect_right(self.starts, offset) - 1
        return i + 1, offset - self.starts[i] + 1

    def span(self, start: int, end: int) -> SourceSpan:
        """The span of characters ``start``..``end``."""
        starts = self.starts
        i = bisect.bisect_right(starts, start) - 1
        if i + 1 >= len(starts) or end < starts[i + 1]:
            return _make_span(self.path, i + 1, start - starts[i] + 1, i + 1, end - starts[i] + 1)
        end_line, end_column = self.position(end)
        return _make_span(self.path, i + 1, start - starts[i] + 1, end_line, end_column)

    def tok_span(self, tok: RawTok) -> SourceSpan:
        return self.span(tok[1], tok[2])

    def report(self, code: str, message: str, start: int, end: int | None = None) -> None:
        self.diagnostics.append(error(code, message, self.span(start, start + 1 if end is None else end)))

    def not_xml_name(self, name: str, what: str, start: int, end: int) -> None:
        """Report (CBT013) a quoted name that XML cannot spell, so no writer meets it."""
        msg = f'"{name}" cannot be the name of {what}: BT.CPP reads it as an XML name (letters, digits, _ - .)'
        self.report("CBT013", msg, start, end)

    def gap(self, start: int, end: int) -> tuple[str, ...]:
        """The comments that lie between offsets ``start`` and ``end``."""
        if not self.comments:
            return ()
        i = bisect.bisect_left(self.comment_starts, start)
        out: list[str] = []
        while i < len(self.comments) and self.comments[i][1] <= end:
            out.append(self.comments[i][2])
            i += 1
        return tuple(out)

    # -- scalars -------------------------------------------------------------------------
    def string(self, raw: str, start: int) -> str:
        """The text of a quoted string (escapes decoded; a bad escape is reported)."""
        body = raw[1:-1]
        if "\\" not in body:
            return body

        def replace(m: re.Match[str]) -> str:
            if m.group(2) is not None:
                code = int(m.group(2), 16)
                if code <= 0x10FFFF and not 0xD800 <= code <= 0xDFFF:
                    return chr(code)
            elif m.group(1) in _SIMPLE_ESCAPES:
                return _SIMPLE_ESCAPES[m.group(1)]
            at = start + 1 + m.start()
            msg = f"unknown escape '\\{m.group(1)}' in a string (known: \\\" \\\\ \\n \\r \\t \\u{{hex}})"
            self.report("CBT005", msg, at, at + len(m.group()))
            return m.group()

        return _ESCAPE.sub(replace, body)

    def ident(self, tok: RawTok) -> str:
        return self.string(tok[0], tok[1]) if tok[0].startswith('"') else tok[0]

    def attr_name(self, raw: str, start: int) -> str:
        if raw.startswith('"'):
            return self.string(raw[: raw.rindex('"') + 1], start)
        return raw[:-1].rstrip(" \t")

    def attributes(self, raw: list[RawAttr], what: str) -> list[Attribute]:
        out: list[Attribute] = []
        seen: set[str] = set()
        for name_raw, start, value_raw, end in raw:
            name = self.attr_name(name_raw, start)
            if name in seen:
                self.report("CBT006", f"attribute '{name}' is written twice in {what}; keep one", start)
                continue
            seen.add(name)
            if name_raw.startswith('"') and not is_xml_name(name):
                self.not_xml_name(name, f"an attribute of {what}", start, start + len(name_raw.rstrip(" \t=")))
                continue
            value = value_raw[1:-1]
            if "\\" in value:
                value = self.string(value_raw, end - len(value_raw))
            out.append(_make_attribute(name, value, self.span(start, end)))
        return out

    # -- document ------------------------------------------------------------------------
    def document(self, items: list[RawItem]) -> Document:
        header: RawItem | None = None
        models_item: RawItem | None = None
        cost_item: RawItem | None = None
        weights_item: RawItem | None = None
        once = {
            "header": "root",
            "models": "models",
            "cost": "cost model",
            "weights": "weights",
            "ros_settings": "ros interfaces",
        }
        firsts: dict[str, RawItem] = {}
        includes: list[Include] = []
        comments_before: dict[int, tuple[str, ...]] = {}
        previous_end = 0
        for item in items:
            kind, start, end = str(item[0]), int(item[1]), int(item[2])  # type: ignore[call-overload]
            if kind in ("header", "include", "tree", "task", "models", "ros_leaf"):
                comments_before[id(item)] = self.gap(previous_end, start)
            previous_end = end
            if kind in once:
                if kind in firsts:
                    line, column = self.position(int(firsts[kind][1]))  # type: ignore[call-overload]
                    msg = f"a second '{once[kind]}' block; the document has one already (at {line}:{column})"
                    self.report("CBT006", msg, start, start + len(once[kind].split()[0]))
                    continue
                firsts[kind] = item
            if kind == "include":
                includes.append(self.include(item, comments_before[id(item)]))
        comments_end = self.gap(previous_end, len(self.text) + 1)
        header = firsts.get("header")
        models_item = firsts.get("models")
        cost_item = firsts.get("cost")
        weights_item = firsts.get("weights")
        fmt: str | None = None
        main: str | None = None
        main_span: SourceSpan | None = None
        root_attributes: list[Attribute] = []
        if header is not None:
            for a in self.attributes(header[3], "root"):  # type: ignore[arg-type]
                if a.name == "BTCPP_format":
                    fmt = a.value
                elif a.name == "main_tree_to_execute":
                    main, main_span = a.value, a.span
                else:
                    root_attributes.append(a)
        self.tree_counter = implicit_tree_count(includes)
        trees: list[TreeDef] = []
        tasks: list[Task] = []
        ros_leaves: list[RosLeaf] = []
        for item in items:
            if item[0] == "ros_leaf":
                leaf = self.ros_leaf(item, comments_before[id(item)])
                if leaf is not None:
                    ros_leaves.append(leaf)
            elif item[0] == "tree":
                trees.append(self.tree(item, comments_before[id(item)]))
            elif item[0] == "task":
                task = self.task(item, comments_before[id(item)])
                if task is not None:
                    tasks.append(task)
        models: list[NodeModel] = []
        comments_before_models: tuple[str, ...] = ()
        if models_item is not None:
            comments_before_models = comments_before[id(models_item)]
            models = self.models(models_item)
        leading: tuple[str, ...] = ()
        if header is not None:
            leading = comments_before[id(header)]
            header_start = cast(int, header[1])
            doc_span = self.span(header_start, header_start + len("root"))
        else:
            doc_span = _make_span(self.path, 1, 1, 1, 1)
        return Document(
            path=self.path,
            format_version=fmt,
            main_tree=main,
            trees=tuple(trees),
            models=tuple(models),
            includes=tuple(includes),
            span=doc_span,
            attributes=tuple(root_attributes),
            main_tree_span=main_span,
            comments_before=leading,
            comments_before_models=comments_before_models,
            comments_end=comments_end,
            source_syntax="cbt",
            has_models_element=models_item is not None,
            tasks=tuple(tasks),
            cost_model=self.cost_model(cost_item) if cost_item is not None else None,
            schedule=self.schedule(weights_item) if weights_item is not None else None,
            ros_leaves=tuple(ros_leaves),
            ros_settings=self.ros_settings(firsts["ros_settings"]) if "ros_settings" in firsts else None,
        )

    def include(self, item: RawItem, comments: tuple[str, ...]) -> Include:
        _, start, _, path_tok, raw_attrs = item
        assert isinstance(start, int) and isinstance(path_tok, tuple) and isinstance(raw_attrs, list)
        span = self.span(start, start + len("include"))
        ros_pkg: str | None = None
        for a in self.attributes(raw_attrs, "an include"):
            if a.name == "ros_pkg":
                ros_pkg = a.value
            else:
                self.diagnostics.append(
                    error("CBT004", f"an include has no attribute '{a.name}' (known: ros_pkg)", a.span)
                )
        value = self.ident(path_tok)
        if not value.strip():
            self.report("CBT007", "an include needs a path (the file, relative to this one)", path_tok[1], path_tok[2])
            return Include("", span, ros_pkg, None, None, comments)
        if ros_pkg is not None and not os.path.isabs(value):
            msg = f"include ros_pkg '{ros_pkg}' needs ROS, which costbt does not have: use a relative path"
            self.report("CBT008", msg, path_tok[1], path_tok[2])
            return Include(value, span, ros_pkg, None, None, comments)
        joined = joined_include_path(self.base_dir, value)
        document: Document | None = None
        problem = include_problem(joined, _LOADING)
        if problem is not None:
            self.report("CBT008", problem, path_tok[1], path_tok[2])
        else:
            document, diagnostics = self.load(joined)
            self.diagnostics.extend(diagnostics)
        return Include(value, span, ros_pkg, os.path.abspath(joined), document, comments)

    # -- trees and nodes -----------------------------------------------------------------
    def tree(self, item: RawItem, comments: tuple[str, ...]) -> TreeDef:
        _, start, _, ident, raw_attrs, block = item
        assert isinstance(start, int) and isinstance(raw_attrs, list) and isinstance(block, tuple)
        if ident is None:
            tree_id = f"BehaviorTree_{self.tree_counter}"
            self.tree_counter += 1
            span = self.span(start, start + 4)
        else:
            assert isinstance(ident, tuple)
            tree_id = self.ident(ident)
            span = self.tok_span(ident)
        attributes = self.attributes(raw_attrs, f"tree {tree_id}")
        for a in attributes:
            if a.name == "ID":
                msg = f"write the tree's ID after the keyword ('tree {a.value} {{'), not as an attribute"
                self.diagnostics.append(error("CBT011", msg, a.span))
        attributes = [a for a in attributes if a.name != "ID"]
        lb, nodes, rb = block
        root: Node | None = None
        if not nodes:
            self.report("CBT012", f"tree '{tree_id}' has no root node; write one node inside its braces", lb, lb + 1)
        else:
            for extra in nodes[1:]:
                msg = f"tree '{tree_id}' has more than one root node; wrap them in a control node such as Sequence"
                self.report("CBT012", msg, extra[0][1], extra[0][2])
            root = self.node(nodes[0], self.gap(lb + 1, nodes[0][0][1]), 1)
        return TreeDef(tree_id, root, span, tuple(attributes), ident is None, comments)

    def node(self, raw: RawNode, comments: tuple[str, ...], depth: int) -> Node:
        ident, tag_tok, raw_attrs, block, _ = raw
        if depth > MAX_DEPTH:
            self.report("CBT010", f"nodes are nested more than {MAX_DEPTH} levels deep", ident[1], ident[2])
            raise Abort
        key = ident[0] if ident[0][0] != '"' else self.ident(ident)
        span = self.span(ident[1], ident[2])
        name: str | None = None
        id_attr: Attribute | None = None
        attrs: list[Attribute] = []
        if raw_attrs:
            for a in self.attributes(raw_attrs, f"node {key}"):
                if a.name == "name":
                    name = a.value
                elif a.name == "ID":
                    id_attr = a
                else:
                    attrs.append(a)
        children: list[Node] = []
        comments_inside: tuple[str, ...] = ()
        if block is not None:
            lb, raw_children, rb = block
            previous = lb + 1
            gap = self.gap
            for child in raw_children:
                children.append(self.node(child, gap(previous, child[0][1]), depth + 1))
                previous = child[4]
            comments_inside = gap(previous, rb)
        element = key if tag_tok is None else self.ident(tag_tok)
        element_tok = ident if tag_tok is None else tag_tok
        if element_tok[0].startswith('"') and not is_xml_name(element):
            msg = "an XML element (a node's first word, or the name in <…>, is its element name)"
            self.not_xml_name(element, msg, element_tok[1], element_tok[2])

        def missing_id() -> None:
            msg = f'node {key} needs an ID naming the node type ({key} ID="MyNode")'
            self.diagnostics.append(error("CBT007", msg, span))

        def unexpected_id(a: Attribute) -> None:
            msg = f'node {key} must not have an ID: its first word is its ID (or write Action ID="{key}")'
            self.diagnostics.append(error("CBT011", msg, a.span))

        node_id, subtree_id = node_identity(key, id_attr, missing_id, unexpected_id)
        explicit = is_explicit_element(element)
        return _make_node(
            node_id,
            name,
            tuple(attrs),
            tuple(children),
            span,
            "explicit" if explicit else "compact",
            element,
            subtree_id,
            comments,
            comments_inside,
        )

    # -- models --------------------------------------------------------------------------
    def models(self, item: RawItem) -> list[NodeModel]:
        lb, raw_models, _ = cast(tuple[int, list[RawModel], int], item[3])
        out: list[NodeModel] = []
        previous = lb + 1
        for raw in raw_models:
            out.append(self.model(raw, self.gap(previous, raw[0][1])))
            previous = raw[5]
        return out

    def model(self, raw: RawModel, comments: tuple[str, ...]) -> NodeModel:
        kind_tok, ident, editable, raw_attrs, body, _ = raw
        model_id = self.ident(ident)
        attributes = self.attributes(raw_attrs, f"model {model_id}")
        for a in attributes:
            if a.name in ("ID", "editable"):
                hint = "after the kind" if a.name == "ID" else "as the word 'editable' after the ID"
                msg = f"a node model's {a.name} is written {hint}, not as an attribute"
                self.diagnostics.append(error("CBT011", msg, a.span))
        ports: list[PortModel] = []
        metadata: list[tuple[str, str]] = []
        if body is not None:
            for entry in body[1]:
                if entry[0] == "metadata":
                    port = self.metadata(entry)
                    metadata.append(port)
                else:
                    ports.append(self.port(entry))
        kind: Kind = kind_tok[0]  # type: ignore[assignment]
        return NodeModel(
            kind=kind,
            id=model_id,
            ports=tuple(ports),
            span=self.span(kind_tok[1], ident[2]),
            editable=editable is not None,
            metadata=tuple(metadata),
            attributes=tuple(a for a in attributes if a.name not in ("ID", "editable")),
            comments_before=comments,
        )

    def metadata(self, entry: RawPort) -> tuple[str, str]:
        _, _, name_raw, start, value_raw, end = entry
        assert isinstance(name_raw, str) and isinstance(start, int) and isinstance(value_raw, str)
        assert isinstance(end, int)
        name = self.attr_name(name_raw, start)
        if name_raw.startswith('"') and not is_xml_name(name):
            what = "a metadata entry (BT.CPP writes it as an XML attribute)"
            self.not_xml_name(name, what, start, start + len(name_raw.rstrip(" \t=")))
        return (name, self.string(value_raw, end - len(value_raw)))

    def port(self, entry: RawPort) -> PortModel:
        _, direction, name, type_tok, default, description, end = entry
        assert isinstance(direction, tuple) and isinstance(name, tuple) and isinstance(end, int)
        return PortModel(
            name=self.ident(name),
            direction=_DIRECTIONS[direction[0]],
            type=self.ident(type_tok) if isinstance(type_tok, tuple) else None,
            default=self.ident(default) if isinstance(default, tuple) else None,
            description=self.ident(description) if isinstance(description, tuple) else "",
            span=self.span(direction[1], end),
        )

    # -- fields --------------------------------------------------------------------------
    def fields(self, raw: RawFields, what: str, known: tuple[str, ...]) -> list[tuple[str, SourceSpan, RawValue]]:
        """The ``(name, span, value)`` of each field, unknown and repeated ones reported."""
        out: list[tuple[str, SourceSpan, RawValue]] = []
        seen: set[str] = set()
        for name_raw, start, value in raw[1]:
            name = name_raw[:-1].rstrip(" \t")
            if name not in known:
                msg = f"{what} has no field '{name}' (known: {', '.join(known)})"
                self.report("CBT004", msg, start, start + len(name))
                continue
            if name in seen:
                self.report("CBT006", f"field '{name}' is written twice in {what}; keep one", start, start + len(name))
                continue
            seen.add(name)
            out.append((name, self.span(start, value[3]), value))
        return out

    def bad(self, value: RawValue, expected: str) -> None:
        self.report("CBT005", f"{expected} expected, not {_describe(value)}", value[2], value[3])

    def number(self, value: RawValue, what: str) -> float | None:
        if value[0] != "num":
            self.bad(value, f"a number for {what}")
            return None
        n = float(str(value[1]))
        if not math.isfinite(n):
            self.report("CBT005", f"{what} {value[1]} is too large to be a number", value[2], value[3])
            return None
        return n

    def text_value(self, value: RawValue, what: str) -> str | None:
        if value[0] == "name":
            return str(value[1])
        if value[0] == "str":
            return self.string(str(value[1]), value[2])
        self.bad(value, f"a name or a quoted string for {what}")
        return None

    def texts(self, value: RawValue, what: str) -> tuple[str, ...] | None:
        if value[0] != "list":
            self.bad(value, f"a list [a, b] for {what}")
            return None
        items = [self.text_value(v, f"an item of {what}") for v in value[1]]  # type: ignore[attr-defined]
        return tuple(i for i in items if i is not None)

    def task(self, item: RawItem, comments: tuple[str, ...]) -> Task | None:
        _, start, _, ident, raw_fields = item
        assert isinstance(start, int) and isinstance(raw_fields, tuple)
        kw_span = self.span(start, start + 4)
        found = self.fields(raw_fields, "a task", TASK_FIELDS)
        spans: list[tuple[str, SourceSpan]] = [(n, s) for n, s, _ in found]
        values = {n: v for n, _, v in found}
        task_id: str | None = None
        if isinstance(ident, tuple):
            task_id = self.ident(ident)
            if "id" in values:
                id_span = next(s for n, s, _ in found if n == "id")
                msg = "the task's id is written twice (after 'task' and as a field); keep one"
                self.diagnostics.append(error("CBT006", msg, id_span))
                return None
            spans.insert(0, ("id", self.tok_span(ident)))
        elif "id" in values:
            task_id = self.text_value(values["id"], "the task id")
        missing = [k for k in ("id", "position", "weight", "duration") if k != "id" and k not in values]
        if task_id is None and "id" not in values:
            missing.insert(0, "id")
        for k in missing:
            hint = " (task NAME { … })" if k == "id" else f" ({k} = …)"
            self.diagnostics.append(error("CBT007", f"a task needs '{k}'{hint}", kw_span))
        if missing or task_id is None:
            return None
        ok = True
        position: list[float] = []
        raw_position = values["position"]
        if raw_position[0] != "list" or len(raw_position[1]) != 3:  # type: ignore[arg-type]
            self.bad(raw_position, "three numbers [x, y, z] (metres) for position")
            ok = False
        else:
            for v in raw_position[1]:  # type: ignore[attr-defined]
                n = self.number(v, "position")
                ok = ok and n is not None
                position.append(n if n is not None else 0.0)
        weight = self.number(values["weight"], "weight (kg)")
        duration = self.number(values["duration"], "duration (s)")
        kw: dict[str, object] = {}
        means: list[tuple[str, float]] = []
        if "mean_duration" in values:
            md = values["mean_duration"]
            if md[0] != "map":
                self.bad(md, "a map {robot: 24, human: 15} for mean_duration")
            else:
                for key, v in md[1]:  # type: ignore[attr-defined]
                    d = self.number(v, "mean_duration (s)")
                    if d is not None:
                        means.append((self.ident(key), d))
        if "horizontal" in values:
            h = values["horizontal"]
            text = str(h[1]) if h[0] == "num" else self.text_value(h, "horizontal")
            if text is not None:
                try:
                    metres = float(text.strip())
                except ValueError:
                    kw["horizontal"] = text.strip()
                else:
                    if math.isfinite(metres):
                        kw["horizontal"] = metres
                    else:
                        self.report("CBT005", f"horizontal {text} is not a finite distance (metres)", h[2], h[3])
        for key in ("lifts_per_minute", "hours_per_day"):
            if key in values:
                n = self.number(values[key], key)
                if n is not None:
                    kw[key] = n
        if "twist" in values:
            t = values["twist"]
            if t[0] == "name" and t[1] in ("true", "false"):
                kw["twist"] = t[1] == "true"
            else:
                self.bad(t, "true or false for twist")
        if "agents" in values:
            agents = self.texts(values["agents"], "agents")
            if agents is not None:
                kw["agents"] = tuple(a.strip() for a in agents if a.strip())
        if "description" in values:
            kw["description"] = self.text_value(values["description"], "description") or ""
        if not ok or weight is None or duration is None:
            return None
        return Task(
            id=task_id.strip(),
            position=(position[0], position[1], position[2]),
            weight=weight,
            duration_nominal=duration,
            duration_mean=tuple(means),
            span=self.tok_span(ident) if isinstance(ident, tuple) else kw_span,
            field_spans=tuple(spans),
            comments_before=comments,
            **kw,  # type: ignore[arg-type]
        )

    def cost_model(self, item: RawItem) -> CostModel:
        _, start, _, raw_fields = item
        assert isinstance(start, int) and isinstance(raw_fields, tuple)
        found = self.fields(raw_fields, "the cost model", COST_MODEL_FIELDS)
        kw: dict[str, object] = {}
        for name, _, value in found:
            if name == "terms":
                terms = self.texts(value, "terms")
                if terms is not None:
                    kw["terms"] = tuple(t.strip() for t in terms if t.strip())
            elif name == "epsilon":
                e = self.number(value, "epsilon")
                if e is not None:
                    kw["epsilon"] = e
            else:
                text = self.text_value(value, name)
                if text is not None:
                    kw[name] = text.strip()
        return CostModel(
            span=self.span(start, start + 4),
            field_spans=tuple((n, s) for n, s, _ in found),
            **kw,  # type: ignore[arg-type]
        )

    def rule(self, kind: RawTok, raw_fields: RawFields) -> WeightRule:
        is_default = kind[0] == "default"
        what = "the default rule" if is_default else "a rule"
        known = ("name", *WEIGHT_FIELDS) if is_default else ("name", "when", *WEIGHT_FIELDS)
        found = self.fields(raw_fields, what, known)
        weights = dict.fromkeys(WEIGHT_FIELDS, 0.0)
        when: str | None = None
        when_span: SourceSpan | None = None
        name = ""
        for field_name, _, value in found:
            if field_name == "when":
                when = self.text_value(value, "when")
                when_span = self.span(value[2], value[3])
            elif field_name == "name":
                name = self.text_value(value, "the rule's name") or ""
            else:
                n = self.number(value, field_name)
                if n is not None:
                    weights[field_name] = n
        if not is_default and not any(n == "when" for n, _, _ in found):
            self.report("CBT007", "a rule needs a 'when' condition (when = \"a script\")", kind[1], kind[2])
        return WeightRule(
            when=when,
            weights=Weights(**weights),
            name=name,
            span=self.tok_span(kind),
            when_span=when_span,
            field_spans=tuple((n, s) for n, s, _ in found),
        )

    def schedule(self, item: RawItem) -> WeightSchedule:
        start = cast(int, item[1])
        raw_rules = cast(tuple[int, list[tuple[RawTok, RawFields]], int], item[3])[1]
        span = self.span(start, start + len("weights"))
        rules: list[WeightRule] = []
        default: WeightRule | None = None
        for kind, raw_fields in raw_rules:
            rule = self.rule(kind, raw_fields)
            if rule.when is None and kind[0] == "default":
                if default is not None:
                    self.report("CBT006", "only one default rule per schedule", kind[1], kind[2])
                else:
                    default = rule
            else:
                rules.append(rule)
        if default is None:
            default = WeightRule(None, Weights(), "default", span)
        return WeightSchedule(tuple(rules), default, span)

    # -- ROS leaves ----------------------------------------------------------------------
    def ros_settings(self, item: RawItem) -> RosSettings | None:
        _, start, _, word, raw_fields = item
        assert isinstance(start, int) and isinstance(word, tuple) and isinstance(raw_fields, tuple)
        if word[0] != "interfaces":
            msg = (
                f"'ros {word[0]} {{' is not a ROS block: "
                "write 'ros interfaces { … }' or 'ros KIND ID \"name\" type { … }'"
            )
            self.report("CBT007", msg, word[1], word[2])
            return None
        found = self.fields(raw_fields, "ros interfaces", _ROS_SETTINGS_FIELDS)
        paths: tuple[str, ...] = ()
        distro: str | None = None
        for name, _, value in found:
            if name == "path":
                if value[0] in ("name", "str"):
                    text = self.text_value(value, "path")
                    paths = (text,) if text else ()
                else:
                    paths = self.texts(value, "path") or ()
            else:
                distro = self.text_value(value, "distro")
        spans = {n: sp for n, sp, _ in found}
        ordered = tuple((n, spans[n]) for n in _ROS_SETTINGS_FIELDS if n in spans)
        return RosSettings(paths, distro, self.span(start, start + len("ros")), ordered)

    def ros_leaf(self, item: RawItem, comments: tuple[str, ...]) -> RosLeaf | None:
        _, start, _, kind_tok, ident, name_tok, type_tok, body = item
        assert isinstance(start, int) and isinstance(kind_tok, tuple) and isinstance(ident, tuple)
        assert isinstance(name_tok, tuple) and isinstance(type_tok, tuple) and isinstance(body, tuple)
        kind = str(kind_tok[0])
        raw_body = cast(RawRosBody, body)
        spans: list[tuple[str, SourceSpan]] = [
            ("id", self.tok_span(ident)),
            ("ros_name", self.tok_span(name_tok)),
            ("type", self.tok_span(type_tok)),
        ]
        option_spans: list[tuple[str, SourceSpan]] = []
        options: list[tuple[str, str]] = []
        description = ""
        ports: list[RosPortMap] = []
        seen: set[str] = set()
        previous = raw_body[0] + 1
        for entry in raw_body[1]:
            if entry[0] == "port":
                port = self.ros_port(entry, self.gap(previous, cast(RawTok, entry[1])[1]))
                previous = cast(int, entry[5])
                if port is not None:
                    ports.append(port)
                continue
            name_raw, field_start, value = cast(tuple[str, int, RawValue], entry[1])
            previous = value[3]
            name = name_raw[:-1].rstrip(" \t")
            if name in seen:
                msg = f"'{name}' is written twice in ros {kind} {ident[0]}; keep one"
                self.report("CBT006", msg, field_start, field_start + len(name))
                continue
            seen.add(name)
            if value[0] == "num":
                text: str | None = str(value[1])
            else:
                text = self.text_value(value, f"'{name}'")
            if text is None:
                continue
            if name == "description":
                description = text
                spans.append(("description", self.span(field_start, value[3])))
            else:
                options.append((name, text))
                option_spans.append((name, self.span(field_start, value[3])))
        return RosLeaf(
            id=self.ident(cast(RawTok, ident)),
            kind=kind,  # type: ignore[arg-type]  # the validator reports a kind that is not one
            ros_name=self.ident(cast(RawTok, name_tok)),
            type=self.ident(cast(RawTok, type_tok)),
            ports=tuple(ports),
            options=tuple(options),
            description=description,
            span=self.span(start, cast(int, ident[2])),
            field_spans=tuple(spans + option_spans),
            comments_before=comments,
        )

    def ros_port(self, entry: tuple[object, ...], comments: tuple[str, ...]) -> RosPortMap:
        _, role_tok, port_tok, field_tok, default_tok, end = entry
        role, port, field = cast(RawTok, role_tok), cast(RawTok, port_tok), cast(RawTok, field_tok)
        spans = [("port", self.tok_span(port)), ("field", self.tok_span(field))]
        default: str | None = None
        if default_tok is not None:
            d = cast(RawTok, default_tok)
            default = self.ident(d)
            spans.append(("default", self.tok_span(d)))
        return RosPortMap(
            port=self.ident(port),
            field=self.ident(field),
            role=_ROS_ROLES[role[0]],
            default=default,
            span=self.span(role[1], cast(int, end)),
            field_spans=tuple(spans),
            comments_before=comments,
        )


def build_document(
    items: list[RawItem],
    text: str,
    path: str,
    base_dir: str,
    diagnostics: list[Diagnostic],
    load: Callable[[str], tuple[Document | None, list[Diagnostic]]],
) -> Document:
    """The IR of ``text`` from its raw parse; problems go to ``diagnostics`` (raises :class:`Abort`)."""
    return Builder(text, path, base_dir, diagnostics, load).document(items)


def loading_paths() -> tuple[str, ...]:
    """The real paths of the files being read now, of every syntax (outermost first)."""
    return _LOADING.paths()
