"""Graph files (``NAME.graph.json``) back into a checked document: :func:`load_graph`.

A graph file is self-contained: besides the instance nodes and edges that diagrams and other tools
read, its ``graph.document`` attribute holds the whole IR document (trees, node models, includes,
tasks, cost model, weight schedule, every attribute and span as written), encoded by
:func:`encode_document`. Loading decodes that document and runs the same validation as a source,
so every backend receives the same :class:`~costbt_dsl.loader.Loaded` as from the source and a run
writes the same trace, byte for byte. The nodes and edges are checked against the tree the document
expands to, so a graph edited by hand is refused rather than run differently from what it shows.

The encoding: every IR object is a JSON object ``{"$": "ClassName", field: value, …}`` listing the
fields that differ from their defaults; tuples are JSON arrays; strings, numbers, booleans and null
are themselves. Decoding accepts only the IR's classes and checks every field against its type.
Problems are located diagnostics (:data:`CODES`) at the offending place of the JSON text.
"""

from __future__ import annotations

import bisect
import contextlib
import dataclasses
import json
import math
import sys
import types
import typing
from collections.abc import Callable, Collection, Iterator, Mapping
from functools import cache
from typing import Any, Literal, Union

import networkx as nx

from costbt_dsl.compile.graph import FORMAT, FORMAT_VERSION, graph_from_loaded, to_node_link
from costbt_dsl.diagnostics import Diagnostic, DiagnosticError, SourceSpan, error
from costbt_dsl.frontends.json_depth import JsonLimit, loads_located
from costbt_dsl.frontends.text_input import read_regular_text
from costbt_dsl.ir import document as ir_document
from costbt_dsl.ir import ros as ir_ros
from costbt_dsl.ir import tasks as ir_tasks
from costbt_dsl.ir.catalogue import Catalogue

if typing.TYPE_CHECKING:
    from costbt_dsl.loader import Loaded

__all__ = [
    "CODES",
    "IR_CLASSES",
    "GraphFormatError",
    "decode_document",
    "dump_graph",
    "encode_document",
    "load_graph",
]

#: Diagnostic codes of graph files.
CODES: dict[str, str] = {
    "GRAPH001": "error: the graph file cannot be read",
    "GRAPH002": "error: the graph file is not JSON",
    "GRAPH003": "error: the file is not a costbt tree graph (a required field is missing or has the wrong type)",
    "GRAPH004": "error: the graph's format version is not one this costbt reads",
    "GRAPH005": "error: the embedded document is malformed (an unknown class, a missing field, a wrong type)",
    "GRAPH006": "error: the graph's nodes or edges differ from the tree its embedded document expands to",
    "GRAPH007": "error: the graph's main tree is not the main tree of its embedded document",
}

#: The IR classes a graph's document may contain, by name.
IR_CLASSES: dict[str, type] = {
    cls.__name__: cls
    for cls in (
        SourceSpan,
        ir_document.Attribute,
        ir_document.Node,
        ir_document.TreeDef,
        ir_document.PortModel,
        ir_document.NodeModel,
        ir_document.Include,
        ir_document.Document,
        ir_tasks.Task,
        ir_tasks.CostModel,
        ir_tasks.Weights,
        ir_tasks.WeightRule,
        ir_tasks.WeightSchedule,
        ir_ros.RosPortMap,
        ir_ros.RosLeaf,
        ir_ros.RosSettings,
    )
}
_TAG = "$"
#: The recursion limit while a document is decoded (see :func:`_deeper_recursion`).
_DECODE_RECURSION = 8000
#: The node attributes compared with the tree the document expands to.
_NODE_FIELDS = ("type", "kind", "name", "path", "tree", "subtree", "ports", "scripts")

Pointer = tuple[str | int, ...]


class GraphFormatError(ValueError):
    """A malformed graph file or embedded document: a GRAPH0xx ``code``, a one-line ``message`` and the
    ``pointer`` (keys and indexes from the top of the JSON value) to what is wrong.

    :func:`load_graph` turns it into a diagnostic located at that place of the JSON text.
    """

    def __init__(self, code: str, message: str, pointer: Pointer) -> None:
        super().__init__(message)
        self.code = code
        self.message = message
        self.pointer = pointer


# --- encoding -------------------------------------------------------------------------------------


def encode_document(document: ir_document.Document) -> dict[str, Any]:
    """The JSON-ready encoding of ``document`` (see the module docstring)."""
    encoded = _encode(document)
    assert isinstance(encoded, dict)
    return encoded


def _encode(value: object) -> object:
    if isinstance(value, tuple):
        return [_encode(v) for v in value]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        out: dict[str, object] = {_TAG: type(value).__name__}
        for f in _fields(type(value)):
            v = getattr(value, f.name)
            if f.default is not dataclasses.MISSING and v == f.default and type(v) is type(f.default):
                continue
            out[f.name] = _encode(v)
        return out
    return value


def dump_graph(graph: nx.DiGraph, document: ir_document.Document) -> dict[str, Any]:
    """The content of a graph file: :func:`~costbt_dsl.compile.graph.to_node_link` plus the document."""
    data = to_node_link(graph)
    data["graph"]["document"] = encode_document(document)
    return data


# --- decoding -------------------------------------------------------------------------------------


@cache
def _fields(cls: type) -> tuple[dataclasses.Field[Any], ...]:
    return dataclasses.fields(cls)


@cache
def _hints(cls: type) -> dict[str, Any]:
    namespace = {**vars(ir_tasks), **vars(ir_ros), **vars(ir_document), "SourceSpan": SourceSpan}
    return typing.get_type_hints(cls, globalns=namespace)


def decode_document(data: object, pointer: Pointer = ()) -> ir_document.Document:
    """The document encoded in ``data`` by :func:`encode_document`.

    Args:
        data: the decoded JSON value.
        pointer: where ``data`` sits in the file (prefixed to the pointer of an error).

    Raises:
        GraphFormatError: GRAPH005, an unknown class, an unknown or missing field, a wrong type.
    """
    doc = _decode(data, ir_document.Document, pointer)
    assert isinstance(doc, ir_document.Document)
    return doc


def _type_name(tp: object) -> str:
    if isinstance(tp, type):
        return tp.__name__
    return str(tp).replace("typing.", "").replace("costbt_dsl.ir.document.", "").replace("costbt_dsl.ir.tasks.", "")


def _json_name(value: object) -> str:
    """What a JSON value is, in a message (an integer and another number are told apart)."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, int):
        return "an integer"
    if isinstance(value, float):
        return "a number" if math.isfinite(value) else f"{json.dumps(value)} (not a JSON number)"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "an array"
    return "an object"


#: The IR's scalar types: whether a JSON value is one, and what an error says was expected.
_SCALARS: dict[type, tuple[Callable[[object], bool], str]] = {
    type(None): (lambda v: v is None, "null"),
    bool: (lambda v: isinstance(v, bool), "a boolean"),
    int: (lambda v: isinstance(v, int) and not isinstance(v, bool), "an integer"),
    float: (lambda v: isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v), "a number"),
    str: (lambda v: isinstance(v, str), "a string"),
}


def _decode(value: object, tp: object, at: Pointer) -> object:
    """``value`` decoded as type ``tp``, or ``GraphFormatError`` at ``at``."""
    origin = typing.get_origin(tp)
    if origin is Union or isinstance(tp, types.UnionType):
        args = typing.get_args(tp)
        for arg in args:
            if _shape_fits(value, arg):
                return _decode(value, arg, at)
        raise GraphFormatError("GRAPH005", f"expected {_type_name(tp)}, found {_json_name(value)}", at)
    if origin is Literal:
        if value not in typing.get_args(tp) or not isinstance(value, str):
            choices = ", ".join(repr(a) for a in typing.get_args(tp))
            raise GraphFormatError("GRAPH005", f"expected one of {choices}, found {json.dumps(value)}", at)
        return value
    if origin is tuple:
        if not isinstance(value, list):
            raise GraphFormatError("GRAPH005", f"expected an array ({_type_name(tp)}), found {_json_name(value)}", at)
        args = typing.get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_decode(v, args[0], (*at, i)) for i, v in enumerate(value))
        if len(value) != len(args):
            raise GraphFormatError("GRAPH005", f"expected an array of {len(args)} items, found {len(value)}", at)
        return tuple(_decode(v, a, (*at, i)) for i, (v, a) in enumerate(zip(value, args, strict=True)))
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        return _decode_object(value, tp, at)
    scalar = _SCALARS.get(tp) if isinstance(tp, type) else None
    if scalar is not None:
        fits, expected = scalar
        if not fits(value):
            raise GraphFormatError("GRAPH005", f"expected {expected}, found {_json_name(value)}", at)
        return value
    # not reached for the IR's own types
    raise GraphFormatError("GRAPH005", f"cannot decode a value of type {_type_name(tp)}", at)


def _shape_fits(value: object, tp: object) -> bool:
    """Whether ``value``'s JSON shape matches ``tp`` (to pick the branch of a union)."""
    scalar = _SCALARS.get(tp) if isinstance(tp, type) else None
    if scalar is not None:
        return scalar[0](value)
    if typing.get_origin(tp) is Literal:
        return isinstance(value, str)
    if typing.get_origin(tp) is tuple:
        return isinstance(value, list)
    return isinstance(value, dict)


def _decode_object(value: object, cls: type, at: Pointer) -> object:
    if not isinstance(value, dict):
        raise GraphFormatError("GRAPH005", f"expected a {cls.__name__} object, found {_json_name(value)}", at)
    tag = value.get(_TAG)
    if tag != cls.__name__:
        found = f"'{tag}'" if isinstance(tag, str) else "no class"
        where = (*at, _TAG) if _TAG in value else at
        raise GraphFormatError("GRAPH005", f'expected an object with "$": "{cls.__name__}", found {found}', where)
    hints = _hints(cls)
    known = {f.name for f in _fields(cls)}
    for key in value:
        if key != _TAG and key not in known:
            raise GraphFormatError("GRAPH005", f"{cls.__name__} has no field '{key}'", (*at, key))
    kwargs: dict[str, object] = {}
    for f in _fields(cls):
        if f.name in value:
            kwargs[f.name] = _decode(value[f.name], hints[f.name], (*at, f.name))
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise GraphFormatError("GRAPH005", f"{cls.__name__} lacks its field '{f.name}'", at)
    return cls(**kwargs)


# --- locating a JSON pointer in the text ----------------------------------------------------------


def _skip_ws(text: str, i: int) -> int:
    while i < len(text) and text[i] in " \t\r\n":
        i += 1
    return i


def _offset(text: str, pointer: Pointer) -> int:
    """The character offset where the value at ``pointer`` starts (as far as the pointer resolves)."""
    decoder = json.JSONDecoder()
    i = _skip_ws(text, 0)
    for step in pointer:
        if i >= len(text) or text[i] not in "{[":
            return i
        is_object = text[i] == "{"
        i = _skip_ws(text, i + 1)
        index = 0
        while i < len(text) and text[i] not in "}]":
            if is_object:
                key, i = decoder.raw_decode(text, i)
                i = _skip_ws(text, _skip_ws(text, i) + 1)  # past ':'
                found = key == step
            else:
                found = index == step
            if found:
                break
            _, i = decoder.raw_decode(text, i)
            i = _skip_ws(text, i)
            if i < len(text) and text[i] == ",":
                i = _skip_ws(text, i + 1)
            index += 1
        else:
            return i
    return i


def _span(path: str, text: str, pointer: Pointer) -> SourceSpan:
    try:
        offset = _offset(text, pointer)
    except ValueError:  # pragma: no cover - the text parsed as JSON before
        offset = 0
    starts = [0] + [i + 1 for i, c in enumerate(text) if c == "\n"]
    line = bisect.bisect_right(starts, offset)
    return SourceSpan(path, line, offset - starts[line - 1] + 1)


# --- loading --------------------------------------------------------------------------------------


def _field(data: Mapping[str, Any], key: str, kind: type, at: Pointer) -> Any:
    value = data.get(key)
    if not isinstance(value, kind) or isinstance(value, bool) is not (kind is bool):
        what = "missing" if key not in data else f"{_json_name(value)}, not {_json_name(kind())}"
        where = (*at, key) if key in data else at
        raise GraphFormatError("GRAPH003", f"not a {FORMAT} file: field '{key}' is {what}", where)
    return value


def _parse(path: str, text: str) -> tuple[dict[str, Any], ir_document.Document]:
    """The JSON data and the decoded document; ``GraphFormatError`` for anything malformed."""
    data = loads_located(text)
    if not isinstance(data, dict):
        top = _json_name(data)
        raise GraphFormatError("GRAPH003", f"not a {FORMAT} file: the top level is {top}, not an object", ())
    attrs = _field(data, "graph", dict, ())
    fmt = attrs.get("format")
    if fmt != FORMAT:
        where: Pointer = ("graph", "format") if "format" in attrs else ("graph",)
        raise GraphFormatError("GRAPH003", f"not a {FORMAT} file: graph.format is {json.dumps(fmt)}", where)
    version = attrs.get("format_version")
    if version != FORMAT_VERSION:
        where = ("graph", "format_version") if "format_version" in attrs else ("graph",)
        raise GraphFormatError(
            "GRAPH004",
            f"graph format version {json.dumps(version)} is not supported: this costbt reads version "
            f"{FORMAT_VERSION}; compile the source again",
            where,
        )
    _field(attrs, "main_tree", str, ("graph",))
    if "document" not in attrs:
        raise GraphFormatError(
            "GRAPH003",
            f"not a runnable {FORMAT} file: graph.document is missing; compile the source again",
            ("graph",),
        )
    for key in ("nodes", "edges"):
        items = _field(data, key, list, ())
        for i, item in enumerate(items):
            if not isinstance(item, dict):
                raise GraphFormatError("GRAPH003", f"{key}[{i}] is {_json_name(item)}, not an object", (key, i))
            needed = ("id",) if key == "nodes" else ("source", "target", "order")
            for name in needed:
                _field(item, name, int, (key, i))
    with _deeper_recursion():
        document = decode_document(attrs["document"], ("graph", "document"))
    return data, document


@contextlib.contextmanager
def _deeper_recursion() -> Iterator[None]:
    """Room for the decoder's recursion (a few frames per JSON level) over JSON the decoder could read.

    ``json.loads`` succeeded under the normal limit, so the JSON is less than about a thousand
    levels deep; decoding a tree 256 nodes deep (which the validator accepts) takes some four
    thousand frames.
    """
    old = sys.getrecursionlimit()
    sys.setrecursionlimit(max(old, _DECODE_RECURSION))
    try:
        yield
    finally:
        sys.setrecursionlimit(old)


def _compare(data: Mapping[str, Any], graph: nx.DiGraph) -> None:
    """``GraphFormatError`` (GRAPH006) at the first node or edge of ``data`` that ``graph`` does not have."""
    expected = to_node_link(graph)
    for i, node in enumerate(data["nodes"]):
        uid = node["id"]
        if uid not in graph.nodes:
            message = f"node {uid} is not in the tree the embedded document expands to"
            raise GraphFormatError("GRAPH006", message, ("nodes", i))
        want = graph.nodes[uid]
        for name in _NODE_FIELDS:
            if node.get(name) != want[name]:
                raise GraphFormatError(
                    "GRAPH006",
                    f"node {uid}: {name} is {json.dumps(node.get(name))} but the embedded document gives "
                    f"{json.dumps(want[name])}",
                    ("nodes", i, name) if name in node else ("nodes", i),
                )
    if len(data["nodes"]) != len(expected["nodes"]):
        raise GraphFormatError(
            "GRAPH006",
            f"the graph has {len(data['nodes'])} nodes but the embedded document expands to {len(expected['nodes'])}",
            ("nodes",),
        )
    want_edges = {(e["source"], e["target"], e["order"]) for e in expected["edges"]}
    for i, edge in enumerate(data["edges"]):
        if (edge["source"], edge["target"], edge["order"]) not in want_edges:
            raise GraphFormatError(
                "GRAPH006",
                f"edge {edge['source']} -> {edge['target']} (order {edge['order']}) is not in the tree the "
                "embedded document expands to",
                ("edges", i),
            )
    if len(data["edges"]) != len(want_edges):
        raise GraphFormatError(
            "GRAPH006",
            f"the graph has {len(data['edges'])} edges but the embedded document expands to {len(want_edges)}",
            ("edges",),
        )


def load_graph(
    path: str,
    allow_unknown: bool = False,
    known_leaves: Collection[str] | None = None,
    warn_unknown: bool | None = None,
    catalogue: Catalogue | None = None,
) -> Loaded:
    """Read a graph file written by ``costbt compile`` and check it as :func:`costbt_dsl.loader.load` does.

    Args:
        path: the ``.graph.json`` file.
        allow_unknown: as for :func:`costbt_dsl.loader.load`.
        known_leaves: as for :func:`costbt_dsl.loader.load`.
        warn_unknown: as for :func:`costbt_dsl.loader.load`.
        catalogue: as for :func:`costbt_dsl.loader.load`.

    Returns:
        A :class:`~costbt_dsl.loader.Loaded` for the embedded document (whose spans point at the source
        the graph was compiled from), or one with GRAPH0xx diagnostics located in ``path``. It never
        raises for a user's mistake.
    """
    from costbt_dsl.loader import Loaded, load_checked

    builtin = catalogue if catalogue is not None else Catalogue.builtin()

    def refused(diag: Diagnostic) -> Loaded:
        return Loaded(None, builtin, None, [diag], False)

    text, problem = read_regular_text(path)
    if text is None:
        return refused(error("GRAPH001", f"cannot read the graph file: {problem}", SourceSpan(path, 1, 1)))
    try:
        data, document = _parse(path, text)
    except json.JSONDecodeError as exc:
        return refused(error("GRAPH002", f"not JSON: {exc.msg}", SourceSpan(path, exc.lineno, exc.colno)))
    except JsonLimit as exc:
        return refused(error("GRAPH002", f"not JSON costbt can read: {exc}", SourceSpan(path, exc.line, exc.column)))
    except GraphFormatError as bad:
        return refused(error(bad.code, bad.message, _span(path, text, bad.pointer)))
    loaded = load_checked(document, [], allow_unknown, known_leaves, warn_unknown, builtin)
    if not loaded.ok or loaded.main_tree is None:
        return loaded
    stated = data["graph"]["main_tree"]
    if stated != loaded.main_tree:
        message = f"graph.main_tree is '{stated}' but its document runs '{loaded.main_tree}'"
        return refused(error("GRAPH007", message, _span(path, text, ("graph", "main_tree"))))
    try:
        graph = graph_from_loaded(document, loaded.catalogue, loaded.main_tree)
        _compare(data, graph)
    except DiagnosticError as exc:  # pragma: no cover - a document that validated expands
        return Loaded(None, builtin, None, list(exc.diagnostics), False)
    except GraphFormatError as bad:
        return refused(error(bad.code, bad.message, _span(path, text, bad.pointer)))
    return loaded
