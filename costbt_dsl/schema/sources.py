"""What both schema generators read: the catalogue of a document, and the node types worth declaring.

A schema is generated from a :class:`~costbt_dsl.ir.catalogue.Catalogue`: the built-ins (BT.CPP's and
the paper's) for the generic, committed schemas, plus a document's own ``<TreeNodesModel>`` entries
(and those of the files it includes) for the schema of one document.
"""

from __future__ import annotations

from costbt_dsl.ir.catalogue import Catalogue, NodeSpec, PortSpec, spec_from_model
from costbt_dsl.ir.document import AUTOREMAP, EXPLICIT_TAGS, Document, is_port_name
from costbt_dsl.runtime.status import STATUS_NAMES

#: Script attributes every node may carry, with what they do (BT.CPP's pre/post-conditions).
SCRIPT_DOCS: dict[str, str] = {
    "_failureIf": "pre-condition script: if true, return FAILURE without ticking the node",
    "_successIf": "pre-condition script: if true, return SUCCESS without ticking the node",
    "_skipIf": "pre-condition script: if true, return SKIPPED without ticking the node",
    "_while": "pre-condition script: tick only while true, else SKIPPED (halt if RUNNING)",
    "_onSuccess": "post-condition script run when the node returns SUCCESS",
    "_onFailure": "post-condition script run when the node returns FAILURE",
    "_onHalted": "post-condition script run when the node is halted",
    "_post": "post-condition script run when the node returns SUCCESS or FAILURE",
}

#: Attributes no port can be named: the instance name, the explicit form's type, scripts, remapping flag.
RESERVED_ATTRIBUTES: frozenset[str] = frozenset({"name", "ID", AUTOREMAP, *SCRIPT_DOCS})

#: Element names under ``<root>`` and the explicit wrappers: never a node type's element.
RESERVED_ELEMENTS: frozenset[str] = frozenset({"root", "BehaviorTree", "TreeNodesModel", "include", *EXPLICIT_TAGS})

_INTEGER = r"([0-9]+|0[xX][0-9a-fA-F]+)"
#: The literals BT.CPP converts at load time on a typed port (:mod:`costbt_dsl.runtime.convert`), as
#: regular expressions matching the whole value, in the syntax XSD, Python and ECMA-262 share.
LITERAL_PATTERNS: dict[str, str] = {
    "int": rf"\s*[+\-]?{_INTEGER}\s*",
    "unsigned": rf"\s*(\+?{_INTEGER}|-(0+|0[xX]0+))\s*",
    "double": r"\s*[+\-]?(([0-9]+\.?[0-9]*|\.[0-9]+)([eE][+\-]?[0-9]+)?"
    r"|[iI][nN][fF]([iI][nN][iI][tT][yY])?|[nN][aA][nN])\s*",
    "bool": r"\s*(true|TRUE|True|1|false|FALSE|False|0)\s*",
    "NodeStatus": r"\s*(" + "|".join(STATUS_NAMES) + r")\s*",
}
#: A raw blackboard reference (``{`` first, ``}`` last, 3+ characters): never converted at load time.
REFERENCE_PATTERN = r"\{.+\}"

INSTANCE_NAME_DOC = "the instance name (shown in traces and editors; default: the node ID)"


def document_catalogue(document: Document | None, base: Catalogue | None = None) -> Catalogue:
    """``base`` (default: the built-ins; a factory's catalogue adds the node types registered in Python),
    plus the node models of ``document`` and its includes when given."""
    catalogue = base if base is not None else Catalogue.builtin()
    if document is None:
        return catalogue
    return catalogue.with_document(document.model_list(), document.ros_leaf_list())


def subtree_specs(document: Document | None) -> list[NodeSpec]:
    """The SubTree models of ``document`` and its includes (ports: remappings), sorted; the last of an ID wins."""
    if document is None:
        return []
    specs = {m.id: spec_from_model(m) for m in document.model_list() if m.kind == "subtree"}
    return [specs[k] for k in sorted(specs)]


def node_specs(catalogue: Catalogue) -> list[NodeSpec]:
    """The catalogue's node types that get a schema entry of their own, sorted by ID.

    ``SubTree`` is left out (it is an explicit form with free remapping ports); so are custom IDs
    that clash with a structural element name.
    """
    return [catalogue[k] for k in sorted(catalogue) if k not in RESERVED_ELEMENTS]


def declared_ports(spec: NodeSpec) -> list[PortSpec]:
    """The ports of ``spec`` an attribute can set: valid port names, reserved names and repeats left out."""
    seen: set[str] = set()
    out: list[PortSpec] = []
    for p in spec.ports:
        if p.name in seen or p.name in RESERVED_ATTRIBUTES or not is_port_name(p.name):
            continue
        seen.add(p.name)
        out.append(p)
    return out


def port_doc(port: PortSpec) -> str:
    """One line describing a port: direction, type, default and its own text."""
    text = f"{port.direction} port ({port.cpp_type or port.type})"
    text += "; required" if port.default is None else f"; default {port.default!r}"
    return f"{text}. {port.doc}" if port.doc else text
