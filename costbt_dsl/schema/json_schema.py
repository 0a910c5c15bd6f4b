"""The JSON Schema (draft-07) of costbt's YAML syntax, generated from the node catalogue and the IR.

The shape is the one :mod:`costbt_dsl.frontends.yaml_frontend` reads and
:mod:`costbt_dsl.frontends.writers.yaml_writer` writes. A node is a mapping with one key, its ID; every
node type of the catalogue has its own entry there (its ports as properties, with their type, default
and description, for an editor's completion and hover), while any other key stays allowed as a custom
node whose attributes are free, since BT.CPP accepts node types registered in C++ without a model.
The explicit forms (``Action: {ID: …}`` …) and ``SubTree`` take free attributes too.

Scalars are checked the way the front end reads them: every attribute is text, so ``4``, ``true`` and
``"4"`` are all accepted; a port of type int, unsigned, double, bool or NodeStatus takes a
``{reference}`` or a literal BT.CPP converts (``costbt validate``'s PORT203). Numbers of the cost
model may be written as numbers or as numeric text.

>>> schema = json_schema()
>>> schema["$schema"], sorted(schema["required"])
('http://json-schema.org/draft-07/schema#', ['trees'])
>>> "SequenceCosts" in schema["definitions"]["node"]["properties"]
True
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

from costbt_dsl.ir.catalogue import Catalogue, NodeSpec, PortSpec
from costbt_dsl.ir.document import Document
from costbt_dsl.ir.ros import DISTROS, NAME_KEYS, NUMBER_OPTIONS, QOS_PROFILES, ROS_OPTIONS
from costbt_dsl.ir.tasks import AGENTS, ERGONOMICS_METHODS, HORIZONTAL_CATEGORIES, TERMS, WEIGHT_NAMES
from costbt_dsl.runtime.status import STATUS_NAMES
from costbt_dsl.schema.sources import (
    INSTANCE_NAME_DOC,
    LITERAL_PATTERNS,
    REFERENCE_PATTERN,
    SCRIPT_DOCS,
    declared_ports,
    document_catalogue,
    node_specs,
    port_doc,
    subtree_specs,
)

__all__ = [
    "MODELINE",
    "SCHEMA_URL",
    "document_json_schema",
    "json_schema",
    "render_json_schema",
]

JSON_SCHEMA_DRAFT = "http://json-schema.org/draft-07/schema#"
#: Where the generic schema is published (its ``$id``); the YAML writer's first line points here.
SCHEMA_URL = "https://costbt.dev/schemas/costbt-document.schema.json"
#: The first line of a YAML document, for editors that run yaml-language-server (VS Code's YAML extension).
MODELINE = f"# yaml-language-server: $schema={SCHEMA_URL}"

#: A number as the front end reads it from text (Python's float syntax without inf/nan).
NUMBER_PATTERN = r"^\s*[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?\s*$"
#: An attribute name BT.CPP does not take as a port: editor metadata (``_description``) and the like.
NOT_A_PORT_PATTERN = r"^([^A-Za-z]|.*[\u0000-\u001f <>&\"'/\\:*?|.])"
_TRUE_TEXTS = ("true", "True", "TRUE", "1", "yes", "Yes")
_FALSE_TEXTS = ("false", "False", "FALSE", "0", "no", "No")
_MODEL_KINDS = ("action", "condition", "control", "decorator", "subtree")
_DIRECTIONS = ("input", "output", "inout")
_WEIGHT_DOCS = {
    "eta": "η, weight of the human-proximity term H",
    "rho": "ρ, weight of the robot-distance term R",
    "xi": "ξ, weight of the ergonomics term E",
    "upsilon": "υ, weight of the duration term T",
}

Schema = dict[str, Any]

_VALUE: Schema = {"type": ["string", "number", "boolean", "null"]}
#: A name or text the front end reads as written (``ID: 42`` is the text "42").
_TEXT: Schema = {"type": ["string", "number", "boolean"]}


def _ref(name: str) -> Schema:
    return {"$ref": f"#/definitions/{name}"}


def _value(description: str, default: str | None = None) -> Schema:
    """A scalar (read as its text), with a description and, for completion, a default."""
    out: Schema = {**_VALUE, "description": description}
    if default is not None:
        out["default"] = default
    return out


def _number(description: str, **bounds: float) -> Schema:
    """A number, or text that reads as one; ``bounds`` (JSON Schema's minimum …) apply to numbers."""
    return {
        "description": description,
        "anyOf": [{"type": "number", **bounds}, {"type": "string", "pattern": NUMBER_PATTERN}],
    }


def _flag(description: str) -> Schema:
    return {"description": description, "enum": [True, False, 0, 1, *_TRUE_TEXTS, *_FALSE_TEXTS]}


def _object(properties: Schema, required: tuple[str, ...] = (), description: str = "") -> Schema:
    out: Schema = {"type": "object", "properties": properties, "additionalProperties": False}
    if required:
        out["required"] = list(required)
    if description:
        out["description"] = description
    return out


def _list(items: Schema, description: str, **extra: Any) -> Schema:
    return {"type": "array", "items": items, "description": description, **extra}


# -- nodes -------------------------------------------------------------------------------------


def _common_node_properties(name: str) -> Schema:
    """Keys every node body may have: instance name, scripts, comments and the XML tag."""
    props: Schema = {
        "name": _value(INSTANCE_NAME_DOC),
        "comments": {**_ref("comments"), "description": f"comments before this {name} node"},
        "comments_end": {**_ref("comments"), "description": f"comments after the last child of this {name} node"},
        "xml": _ref("xmlTag"),
    }
    props.update({k: _value(doc) for k, doc in SCRIPT_DOCS.items()})
    return props


def _children(lo: int, hi: int | None, description: str) -> Schema:
    out = _list(_ref("node"), description, minItems=lo)
    if hi is not None:
        out["maxItems"] = hi
    return out


def _child_text(lo: int, hi: int | None) -> str:
    if hi == lo:
        return f"the child nodes (exactly {lo})"
    return f"the child nodes (at least {lo})" if hi is None else f"the child nodes ({lo} to {hi})"


_JSON_TYPES: dict[str, Schema] = {
    "int": {"type": "integer"},
    "unsigned": {"type": "integer", "minimum": 0},
    "double": {"type": "number"},
    "bool": {"type": "boolean"},
    "NodeStatus": {"enum": list(STATUS_NAMES)},
}


def _port(port: PortSpec) -> Schema:
    """A port's value: any scalar, or for a converted type a ``{reference}`` or a literal that converts."""
    if port.type not in LITERAL_PATTERNS:
        return _value(port_doc(port), port.default)
    text = {"type": "string", "pattern": f"^(?:{REFERENCE_PATTERN}|{LITERAL_PATTERNS[port.type]})$"}
    out: Schema = {"description": port_doc(port), "anyOf": [_JSON_TYPES[port.type], text]}
    if port.default is not None:
        out["default"] = port.default
    return out


def _node_body(spec: NodeSpec) -> Schema:
    """The body of a node of a known type: its ports, and children as many as the type takes."""
    props = _common_node_properties(spec.id)
    for p in declared_ports(spec):
        props[p.name] = _port(p)
    body: Schema = {
        "description": f"{spec.id} ({spec.kind}, {spec.origin}): {spec.doc}" if spec.doc else spec.id,
        "properties": props,
        "patternProperties": {NOT_A_PORT_PATTERN: _value("editor metadata, ignored when the tree runs")},
        "additionalProperties": False,
    }
    hi = spec.max_children
    if hi == 0:
        body["type"] = ["object", "null"]
        return body
    props["children"] = _children(spec.min_children, hi, _child_text(spec.min_children, hi))
    body["type"] = "object"
    if spec.min_children > 0:
        body["required"] = ["children"]
    return body


def _subtree_ports(subtrees: Sequence[NodeSpec]) -> list[Schema]:
    """For a SubTree whose ID has a model, its ports (described, for completion; other keys stay allowed)."""
    out: list[Schema] = []
    for spec in subtrees:
        ports = {p.name: _value(port_doc(p), p.default) for p in declared_ports(spec)}
        if ports:
            condition = {"properties": {"ID": {"const": spec.id}}, "required": ["ID"]}
            out.append({"if": condition, "then": {"properties": ports}})
    return out


def _explicit_body(tag: str, lo: int, hi: int | None) -> Schema:
    """``Action: {ID: MyAction, …}`` and the like: an ID and free attributes (the type's ports)."""
    what = "the tree to instantiate" if tag == "SubTree" else f"the {tag.lower()} node type"
    props = _common_node_properties(tag)
    props["ID"] = {**_TEXT, "description": what}
    if tag == "SubTree":
        props["_autoremap"] = _value("remap every port to the entry of the same name", "false")
    if hi != 0:
        props["children"] = _children(lo, hi, _child_text(lo, hi))
    required = ["ID", "children"] if lo > 0 else ["ID"]
    doc = f"{tag} written explicitly: ID names the type, the other keys are its ports"
    if tag == "SubTree":
        doc = "a SubTree: ID names the tree, the other keys remap its ports"
    return {
        "type": "object",
        "description": doc,
        "properties": props,
        "required": required,
        "additionalProperties": _value("a port (or a SubTree remapping)"),
    }


def _custom_body() -> Schema:
    """A node type the schema does not know (registered in C++ without a model): free attributes."""
    props = _common_node_properties("custom")
    props["ID"] = False
    props["children"] = _list(_ref("node"), "the child nodes")
    return {
        "type": ["object", "null"],
        "description": "a node type without a model: its keys are ports",
        "properties": props,
        "additionalProperties": _value("a port"),
    }


def _node(catalogue: Catalogue, subtrees: Sequence[NodeSpec]) -> Schema:
    props: Schema = {spec.id: _node_body(spec) for spec in node_specs(catalogue)}
    props["Action"] = _explicit_body("Action", 0, 0)
    props["Condition"] = _explicit_body("Condition", 0, 0)
    props["Control"] = _explicit_body("Control", 1, None)
    props["Decorator"] = _explicit_body("Decorator", 1, 1)
    props["SubTree"] = _explicit_body("SubTree", 0, 0)
    if conditions := _subtree_ports(subtrees):
        props["SubTree"]["allOf"] = conditions
    return {
        "type": "object",
        "description": "a node: one key, its ID (or Action/Condition/Control/Decorator/SubTree with an ID)",
        "minProperties": 1,
        "maxProperties": 1,
        "properties": props,
        "additionalProperties": _ref("customNode"),
    }


# -- the rest of the document ------------------------------------------------------------------


def _tree() -> Schema:
    return _object(
        {
            "ID": {**_TEXT, "description": "the tree ID (default BehaviorTree_N)"},
            "attributes": {**_ref("attributes"), "description": "other attributes of <BehaviorTree>"},
            "root": {**_ref("node"), "description": "the tree's one root node"},
            "comments": {**_ref("comments"), "description": "comments before the tree"},
        },
        ("root",),
        "a <BehaviorTree>",
    )


def _include() -> Schema:
    return _object(
        {
            "path": {**_TEXT, "minLength": 1, "description": "the file, relative to this one"},
            "ros_pkg": {**_TEXT, "description": "a ROS package (only with an absolute path)"},
            "comments": {**_ref("comments"), "description": "comments before the include"},
        },
        ("path",),
        "an included file (.xml, .yaml or .yml)",
    )


def _model() -> Schema:
    port = _object(
        {
            "name": {**_TEXT, "description": "the port name"},
            "direction": {"enum": list(_DIRECTIONS), "description": "input (default), output or inout"},
            "type": _value("the C++ type (int, double, bool, std::string, …)"),
            "default": _value("the default value"),
            "description": _value("what the port is for"),
        },
        ("name",),
        "a port of the node type",
    )
    metadata_pair = {"type": "array", "items": _VALUE, "minItems": 2, "maxItems": 2}
    return _object(
        {
            "kind": {"enum": list(_MODEL_KINDS), "description": "the node kind (default action)"},
            "ID": {**_TEXT, "description": "the node type (or the SubTree's tree ID)"},
            "editable": _flag("whether Groot2 may edit the model"),
            "attributes": {**_ref("attributes"), "description": "other attributes of the model entry"},
            "metadata": _list(metadata_pair, "<MetadataFields>: [key, value] pairs"),
            "ports": _list(port, "the ports"),
            "comments": {**_ref("comments"), "description": "comments before the model"},
        },
        ("ID",),
        "a <TreeNodesModel> entry: a custom node type for editors and checks",
    )


def _task() -> Schema:
    agents = {"enum": list(AGENTS)}
    horizontal = {
        "description": f"the hands' horizontal distance: {', '.join(HORIZONTAL_CATEGORIES)}, or metres",
        "anyOf": [
            {"enum": list(HORIZONTAL_CATEGORIES)},
            {"type": "number", "minimum": 0},
            {"type": "string", "pattern": NUMBER_PATTERN},
        ],
    }
    return _object(
        {
            "id": {**_TEXT, "minLength": 1, "description": "the task id (used in SequenceCosts tasks)"},
            "position": _list(_number("metres"), "the object's position [x, y, z], metres", minItems=3, maxItems=3),
            "weight": _number("the object's weight, kg", minimum=0, exclusiveMaximum=1000),
            "duration": _number("τ_des, the nominal duration, s", exclusiveMinimum=0),
            "mean_duration": {
                "type": "object",
                "description": "τ̄ per agent, s (measured on the last shift)",
                "propertyNames": agents,
                "additionalProperties": _number("s", exclusiveMinimum=0),
            },
            "horizontal": horizontal,
            "twist": _flag("whether the lift twists the trunk"),
            "lifts_per_minute": _number("lifts per minute", minimum=0),
            "hours_per_day": _number("hours per day", minimum=0, maximum=24),
            "agents": _list(agents, "who may do the task"),
            "description": _value("what the task is"),
            "comments": {**_ref("comments"), "description": "comments before the task"},
        },
        ("id", "position", "weight", "duration"),
        "a task of the paper's cost model",
    )


def _cost_model() -> Schema:
    return _object(
        {
            "terms": _list({"enum": list(TERMS)}, "which cost terms C_i sums (H, R, E, T)"),
            "epsilon": _number("ε, the smallest cost", minimum=1e-9, maximum=1e6),
            "ergonomics": {"enum": list(ERGONOMICS_METHODS), "description": "the ergonomics method"},
            "duration_agent": {"enum": list(AGENTS), "description": "whose mean duration T uses"},
        },
        description="which cost terms, ε and ergonomics method",
    )


def _rule(is_default: bool) -> Schema:
    props: Schema = {"name": _value("the rule's name")}
    if not is_default:
        props["when"] = {**_TEXT, "description": "the condition (a script over the blackboard)"}
    props.update({w: _number(_WEIGHT_DOCS[w], minimum=0, maximum=1e6) for w in WEIGHT_NAMES})
    if is_default:
        return _object(props, description="the weights when no rule applies (default ρ = 1)")
    return _object(props, ("when",), "weights that apply while the condition is true")


_ROS_ROLES = {
    "action": ("input", "output", "feedback"),
    "service": ("input", "output"),
    "publisher": ("input",),
    "subscriber": ("output",),
}
_ROS_ROLE_DOCS = {
    "input": "an input port: the name trees use; it sets the goal, request or message field",
    "output": "an output port: the name trees use; it gets the result, response or received-message field",
    "feedback": "an output port: the name trees use; it gets the action feedback field",
}
_FIELD_PATH = r"^[A-Za-z][A-Za-z0-9_]*(\[[0-9]+\])?(\.[A-Za-z][A-Za-z0-9_]*(\[[0-9]+\])?)*$"
_TYPE_FOLDERS = {"action": "action", "service": "srv", "publisher": "msg", "subscriber": "msg"}


def _ros_port(role: str) -> Schema:
    props: Schema = {
        "comments": {**_ref("comments"), "description": "comments before the port"},
        role: {**_TEXT, "description": _ROS_ROLE_DOCS[role]},
        "field": {"type": "string", "pattern": _FIELD_PATH, "description": "the field's dotted path"},
    }
    if role == "input":
        props["default"] = _value("the value when the tree does not set the port")
    return _object(props, (role, "field"), f"a port mapped to a field ({role})")


def _ros_leaf(kind: str) -> Schema:
    folder = _TYPE_FOLDERS[kind]
    props: Schema = {
        "comments": {**_ref("comments"), "description": "comments before the leaf"},
        "ID": {**_TEXT, "minLength": 1, "description": "the node ID trees use"},
        "kind": {"const": kind, "description": "the leaf's kind"},
        NAME_KEYS[kind]: {**_TEXT, "minLength": 1, "description": f"the {kind}'s ROS name"},
        "type": {
            "type": "string",
            "pattern": f"^[a-z][a-z0-9_]*/({folder}/)?[A-Z][A-Za-z0-9]*$",
            "description": f"the interface type: pkg/{folder}/Name or pkg/Name",
        },
        "description": _value("what the leaf does"),
        "ports": _list({"oneOf": [_ref(f"rosPort_{r}") for r in _ROS_ROLES[kind]]}, "the port mappings, in order"),
    }
    for option, doc in ROS_OPTIONS[kind].items():
        if option in NUMBER_OPTIONS:
            props[option] = _number(doc, minimum=0)
        elif option == "qos":
            props[option] = {"enum": list(QOS_PROFILES), "description": doc}
        else:
            props[option] = {"type": "string", "pattern": _FIELD_PATH, "description": doc}
    return _object(props, ("ID", "kind", NAME_KEYS[kind], "type"), f"a declared ROS {kind} leaf")


def _ros_definitions() -> Schema:
    out: Schema = {f"rosPort_{role}": _ros_port(role) for role in _ROS_ROLE_DOCS}
    out.update({f"ros_{kind}": _ros_leaf(kind) for kind in _ROS_ROLES})
    out["rosLeaf"] = {"oneOf": [_ref(f"ros_{kind}") for kind in _ROS_ROLES], "description": "a declared ROS leaf"}
    folders = _list({"type": "string", "minLength": 1}, "folders of interface packages, relative to this file")
    out["rosInterfaces"] = _object(
        {
            "path": {"anyOf": [folders, {"type": "string", "minLength": 1}], "description": folders["description"]},
            "distro": {"enum": list(DISTROS), "description": "whose standard interface types"},
        },
        description="where the document's ROS interface packages are, and which distribution",
    )
    return out


def _definitions(catalogue: Catalogue, subtrees: Sequence[NodeSpec]) -> Schema:
    return {
        "attributes": {"type": "object", "additionalProperties": _VALUE, "description": "name: value pairs"},
        "comments": _list(_VALUE, "comments, one string each (kept on conversion)"),
        "costModel": _cost_model(),
        "customNode": _custom_body(),
        "include": _include(),
        "model": _model(),
        "node": _node(catalogue, subtrees),
        "rule": _rule(False),
        "defaultRule": _rule(True),
        "schedule": _object(
            {"rules": _list(_ref("rule"), "the rules, first match wins"), "default": _ref("defaultRule")},
            description="the weight schedule",
        ),
        "task": _task(),
        "tree": _tree(),
        **_ros_definitions(),
        "xmlTag": _object(
            {"tag": {**_TEXT, "description": "the XML element name (v3 names such as SequenceStar)"}},
            description="how the node was written in XML, when it differs from the key",
        ),
    }


def json_schema(
    catalogue: Catalogue | None = None, title: str | None = None, subtrees: Sequence[NodeSpec] = ()
) -> Schema:
    """The draft-07 JSON Schema of a costbt YAML document.

    Args:
        catalogue: the node types with entries of their own; default the built-ins (the generic
            schema, whose ``$id`` is :data:`SCHEMA_URL`).
        title: the schema's title; default one naming the generic schema.
        subtrees: SubTree models whose ports a ``SubTree: {ID: …}`` of their ID describes.

    Returns:
        The schema as JSON-ready data.
    """
    generic = catalogue is None and not subtrees
    cat = Catalogue.builtin() if catalogue is None else catalogue
    schema: Schema = {
        "$schema": JSON_SCHEMA_DRAFT,
        "title": title or "costbt document (YAML syntax), BehaviorTree.CPP v4 nodes and costbt's",
        "description": "A behavior-tree document: trees, node models, includes, the paper's tasks, "
        "cost model and weight schedule, and declared ROS leaves. Generated by `costbt schema --json-schema`.",
        "type": "object",
        "required": ["trees"],
        "additionalProperties": False,
        "properties": {
            "comments": {**_ref("comments"), "description": "comments before the document (before <root> in XML)"},
            "BTCPP_format": {"type": ["string", "number"], "description": "the BT.CPP format version ('4')"},
            "main_tree_to_execute": {**_TEXT, "description": "the ID of the tree that runs"},
            "root_attributes": {**_ref("attributes"), "description": "other attributes of <root>"},
            "includes": _list(_ref("include"), "files whose trees and models this document uses"),
            "trees": _list(_ref("tree"), "the behavior trees"),
            "models": _list(_ref("model"), "<TreeNodesModel>: custom node types"),
            "comments_before_models": {**_ref("comments"), "description": "comments before <TreeNodesModel>"},
            "comments_end": {**_ref("comments"), "description": "comments at the end of the document"},
            "tasks": _list(_ref("task"), "the tasks of the paper's cost model"),
            "cost_model": _ref("costModel"),
            "schedule": _ref("schedule"),
            "ros_interfaces": _ref("rosInterfaces"),
            "ros_nodes": _list(_ref("rosLeaf"), "the ROS leaves declared in the document"),
        },
        "definitions": _definitions(cat, subtrees),
    }
    if generic:
        schema["$id"] = SCHEMA_URL
    return schema


def document_json_schema(document: Document, base: Catalogue | None = None) -> Schema:
    """The schema for one document: ``base`` (default: the built-ins) plus the node models of the document
    and its includes."""
    title = f"costbt document (YAML syntax) with the models of {_name(document)}"
    return json_schema(document_catalogue(document, base), title, subtree_specs(document))


def _name(document: Document) -> str:
    return document.path.replace("\\", "/").rsplit("/", 1)[-1]


def render_json_schema(schema: Schema) -> str:
    """``schema`` as text: keys sorted, two-space indentation, a final newline (the same bytes every time)."""
    return json.dumps(schema, indent=2, sort_keys=True, ensure_ascii=False) + "\n"
