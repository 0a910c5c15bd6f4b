"""The YAML front end: costbt's YAML syntax to the IR, every value located, every problem a diagnostic.

The document is read with ``yaml.compose`` (``SafeLoader``): the composed node graph keeps the line
and column of every key and value, so every IR object gets a real :class:`SourceSpan`. Scalars are
taken as written (their text), never as YAML's guessed types: ``4``, ``true`` and ``1.0`` are the
strings BT.CPP would see in an XML attribute; numbers and flags of the cost model are read from
their text here. Nothing raises: every problem, including an unexpected internal one, is a
:class:`~costbt_dsl.diagnostics.Diagnostic` with a ``YAML0xx`` code (:data:`CODES`).

The format mirrors BT.CPP's XML: node IDs, port names and attribute names are the same. A node is a
mapping with one key, the XML element name (the node ID in compact form; ``Action``, ``Condition``,
``Control``, ``Decorator`` or ``SubTree`` with an ``ID`` in explicit form); its value maps attribute
names to scalars, in source order. Keys whose value is a sequence or a mapping are structure, never
attributes: ``children`` (the child nodes), ``comments`` (comments before the node), ``comments_end``
(comments after the last child) and ``xml`` (``{tag: …}``, the element name when it differs from the
key: v3 names such as ``SequenceStar``). Comments are data (lists of strings), so they survive a round
trip exactly; ``#`` lines are YAML's own comments and are not kept. ::

    # yaml-language-server: $schema=../schemas/document.schema.json
    comments: [" Boxing the parts of a motor "]  # the comments before <root> in XML
    BTCPP_format: "4"
    main_tree_to_execute: Boxing
    root_attributes: {}                  # other <root> attributes, rarely used
    includes:
      - path: common.xml                 # .xml, .yaml and .yml files are read by their own front end
        comments: [" shared subtrees "]
    trees:
      - ID: Boxing
        comments: [" the main tree "]
        root:
          SequenceCosts:
            name: boxing
            tasks: gear1;gear2
            children:
              - ReactiveFallback:
                  children:
                    - IsHumanDoing: {name: human_does_gear1, task: gear1}
                    - SubTree: {ID: PickAndPlace, object: gear1, _autoremap: "false"}
              - Action: {ID: MoveTo, target: box}
    models:                              # <TreeNodesModel>; `models: []` for an empty one
      - kind: action                     # action, condition, control, decorator, subtree
        ID: MoveTo
        editable: false
        attributes: {}
        metadata: [[key, value]]
        comments: []
        ports:
          - {name: target, direction: input, type: std::string, default: home, description: where}
    comments_before_models: [" Groot's palette "]
    comments_end: []
    tasks:
      - id: gear1
        position: [2.0, 1.0, 1.5]        # metres
        weight: 0.5                      # kg
        duration: 20                     # τ_des, s
        mean_duration: {robot: 24, human: 15}
        horizontal: moderate             # close / moderate / far, or metres
        twist: false
        lifts_per_minute: 1
        hours_per_day: 2
        agents: [robot, human]
        description: ""
    cost_model: {terms: [H, R, E, T], epsilon: 0.001, ergonomics: wisha, duration_agent: robot}
    schedule:
      rules:
        - {name: worker in the cell, when: human_present, eta: 0.51, rho: 0.49, xi: 0.6, upsilon: 0}
      default: {eta: 0, rho: 1, xi: 0, upsilon: 0}
    ros_interfaces: {path: [interfaces], distro: jazzy}   # docs/ros2-leaves.md
    ros_nodes:
      - ID: NavigateToPose
        kind: action                     # action, service, publisher, subscriber
        action_name: navigate_to_pose    # service_name / topic_name for the other kinds
        type: nav2_msgs/action/NavigateToPose
        result_timeout: 120              # any other key is an option (raw text)
        comments: []
        ports:                           # a list: the order of the mappings is kept
          - {input: x, field: pose.pose.position.x, default: "0"}
          - {output: error_code, field: error_code}
          - {feedback: left, field: distance_remaining, comments: []}

Only ``trees`` is required. A tree without ``ID`` gets BT.CPP's ``BehaviorTree_N``; a weight not
written is 0, as in the XML extension elements; an absent ``default`` is the rule ρ = 1.
"""

from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass, field

import yaml
from yaml.nodes import MappingNode, ScalarNode, SequenceNode
from yaml.nodes import Node as YamlNode

from costbt_dsl.diagnostics import Diagnostic, SourceSpan, error
from costbt_dsl.frontends._construct import frozen_constructor, paused_gc
from costbt_dsl.frontends._yaml_fast import NotInSubset, fast_compose
from costbt_dsl.frontends._yaml_policy import reader_problem
from costbt_dsl.frontends.includes import LOADING, implicit_tree_count, include_problem, joined_include_path
from costbt_dsl.frontends.node_identity import is_explicit_element, node_identity
from costbt_dsl.frontends.sources import remember_source
from costbt_dsl.frontends.task_fields import COST_MODEL_FIELDS, TASK_FIELDS, WEIGHT_FIELDS
from costbt_dsl.frontends.text_input import InputCodes, internal_error, parse_file_with, parse_text_with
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
from costbt_dsl.ir.ros import NAME_KEYS, RosLeaf, RosPortMap, RosRole, RosSettings
from costbt_dsl.ir.tasks import CostModel, Task, WeightRule, Weights, WeightSchedule

__all__ = ["CODES", "parse_yaml_file", "parse_yaml_string"]

CODES: dict[str, str] = {
    "YAML001": "malformed YAML (syntax, indentation)",
    "YAML002": "a value has the wrong type (mapping, list or scalar expected)",
    "YAML003": "an unknown key",
    "YAML004": "a required key is missing",
    "YAML005": "a number, flag or choice cannot be read",
    "YAML006": "a key is written twice",
    "YAML007": "an included file cannot be read, or files include each other in a cycle",
    "YAML008": "a node is not a mapping with exactly one key",
    "YAML009": "the file is empty, holds several documents, or is too large",
    "YAML010": "anchors and aliases are not supported",
    "YAML011": "the document is nested too deeply",
    "YAML012": "a node key, attribute name or XML tag that is not an XML name (BT.CPP reads them as XML)",
}

_INPUT_CODES = InputCodes(not_utf8="YAML001", too_large="YAML009")
_NULL_TAG = "tag:yaml.org,2002:null"
_STR_TAG = "tag:yaml.org,2002:str"
_NULLS = frozenset({"", "~", "null", "Null", "NULL"})
_MAX_DEPTH = 400
_TRUE = frozenset({"true", "True", "TRUE", "1", "yes", "Yes"})
_FALSE = frozenset({"false", "False", "FALSE", "0", "no", "No"})
_KINDS: tuple[Kind, ...] = ("action", "condition", "control", "decorator", "subtree")
_DIRECTIONS: tuple[PortDirection, ...] = ("input", "output", "inout")

_DOC_KEYS = (
    "comments",
    "BTCPP_format",
    "main_tree_to_execute",
    "root_attributes",
    "includes",
    "trees",
    "models",
    "comments_before_models",
    "comments_end",
    "tasks",
    "cost_model",
    "schedule",
    "ros_interfaces",
    "ros_nodes",
)
_TREE_KEYS = ("ID", "attributes", "root", "comments")
_INCLUDE_KEYS = ("path", "ros_pkg", "comments")
_MODEL_KEYS = ("kind", "ID", "editable", "attributes", "metadata", "ports", "comments")
_PORT_KEYS = ("name", "direction", "type", "default", "description")
_TASK_KEYS = (*TASK_FIELDS, "comments")
_COST_KEYS = COST_MODEL_FIELDS
_SCHEDULE_KEYS = ("rules", "default")
_RULE_KEYS = ("name", "when", *WEIGHT_FIELDS)
_ROS_SETTINGS_KEYS = ("path", "distro")
_ROS_PORT_KEYS = ("comments", "input", "output", "feedback", "field", "default")
_ROS_NAME_KEYS = ("action_name", "service_name", "topic_name")
_NODE_STRUCTURE = ("children", "comments", "comments_end", "xml")

_make_span = frozen_constructor(SourceSpan)
_make_node = frozen_constructor(Node)
_make_attribute = frozen_constructor(Attribute)

#: The files being read, of every syntax (outermost first): an include that returns to one is a cycle.
_LOADING = LOADING


class _Abort(Exception):
    """Raised inside the reader to stop at a problem already reported."""


class _AliasMet(Exception):
    """Raised inside the reader when it meets a node twice: the text has an alias."""


@dataclass
class _Reader:
    path: str
    base_dir: str
    diagnostics: list[Diagnostic] = field(default_factory=list)
    seen: set[int] = field(default_factory=set)
    tree_counter: int = 0

    # -- places and problems -------------------------------------------------------------
    def span(self, node: YamlNode, end: YamlNode | None = None) -> SourceSpan:
        s = node.start_mark
        e = (end if end is not None else node).end_mark
        return _make_span(self.path, s.line + 1, s.column + 1, e.line + 1, e.column + 1)

    def report(self, code: str, message: str, node: YamlNode) -> None:
        self.diagnostics.append(error(code, message, self.span(node)))

    def xml_name(self, key: YamlNode, what: str) -> bool:
        """Whether ``key`` can be written as an XML name; reports YAML012 when it cannot."""
        if is_xml_name(str(key.value)):
            return True
        msg = f"'{key.value}' cannot be the name of {what}: BT.CPP reads it as an XML name (letters, digits, _ - .)"
        self.report("YAML012", msg, key)
        return False

    def visit(self, node: YamlNode) -> None:
        """Refuse a node met twice (an alias): walking it again could take exponential time."""
        if id(node) in self.seen:
            raise _AliasMet
        self.seen.add(id(node))

    # -- shapes --------------------------------------------------------------------------
    def mapping(self, node: YamlNode, what: str, keys: tuple[str, ...] | None) -> list[tuple[ScalarNode, YamlNode]]:
        """The (key, value) pairs of a mapping, keys checked against ``keys`` (None: any)."""
        self.visit(node)
        if not isinstance(node, MappingNode):
            self.report("YAML002", f"{what} must be a mapping (key: value lines), not {_describe(node)}", node)
            return []
        out: list[tuple[ScalarNode, YamlNode]] = []
        names: set[str] = set()
        for k, v in node.value:
            self.visit(k)
            if not isinstance(k, ScalarNode):
                self.report("YAML002", f"a key in {what} must be a plain name, not {_describe(k)}", k)
                continue
            if k.value in names:
                self.report("YAML006", f"'{k.value}' is written twice in {what}; keep one", k)
                continue
            names.add(k.value)
            if keys is not None and k.value not in keys:
                known = ", ".join(keys)
                self.report("YAML003", f"unknown key '{k.value}' in {what} (known: {known})", k)
                continue
            out.append((k, v))
        return out

    def sequence(self, node: YamlNode, what: str) -> list[YamlNode]:
        self.visit(node)
        if not isinstance(node, SequenceNode):
            self.report("YAML002", f"{what} must be a list ('- item' lines or [a, b]), not {_describe(node)}", node)
            return []
        return list(node.value)

    def scalar(self, node: YamlNode, what: str) -> str | None:
        self.visit(node)
        if not isinstance(node, ScalarNode):
            self.report("YAML002", f"{what} must be a single value, not {_describe(node)}", node)
            return None
        return str(node.value)

    def number(self, node: YamlNode, what: str) -> float | None:
        text = self.scalar(node, what)
        if text is None:
            return None
        try:
            value = float(text.strip())
        except ValueError:
            value = math.nan
        if not math.isfinite(value):
            self.report("YAML005", f"{what} '{text}' is not a number", node)
            return None
        return value

    def flag(self, node: YamlNode, what: str) -> bool | None:
        text = self.scalar(node, what)
        if text is None:
            return None
        if text.strip() in _TRUE:
            return True
        if text.strip() in _FALSE:
            return False
        self.report("YAML005", f"{what} '{text}' is not true or false", node)
        return None

    def strings(self, node: YamlNode, what: str) -> tuple[str, ...]:
        out: list[str] = []
        for item in self.sequence(node, what):
            text = self.scalar(item, f"an item of {what}")
            if text is not None:
                out.append(text)
        return tuple(out)

    def attributes(self, node: YamlNode, what: str) -> tuple[Attribute, ...]:
        out: list[Attribute] = []
        for k, v in self.mapping(node, what, None):
            text = self.scalar(v, f"attribute '{k.value}' of {what}")
            if text is not None and self.xml_name(k, f"an attribute in {what}"):
                out.append(Attribute(k.value, text, self.span(k, v)))
        return tuple(out)

    # -- document ------------------------------------------------------------------------
    def document(self, root: YamlNode) -> Document | None:
        pairs = dict((k.value, (k, v)) for k, v in self.mapping(root, "the document", _DOC_KEYS))
        if not isinstance(root, MappingNode):
            return None
        fmt = main = None
        main_span = None
        if "BTCPP_format" in pairs:
            fmt = self.scalar(pairs["BTCPP_format"][1], "BTCPP_format")
        if "main_tree_to_execute" in pairs:
            k, v = pairs["main_tree_to_execute"]
            main = self.scalar(v, "main_tree_to_execute")
            main_span = self.span(k, v)
        attributes: tuple[Attribute, ...] = ()
        if "root_attributes" in pairs:
            attributes = self.attributes(pairs["root_attributes"][1], "root_attributes")
        includes: list[Include] = []
        if "includes" in pairs:
            for item in self.sequence(pairs["includes"][1], "includes"):
                inc = self.include(item)
                if inc is not None:
                    includes.append(inc)
        self.tree_counter = implicit_tree_count(includes)
        trees: list[TreeDef] = []
        if "trees" not in pairs:
            self.report("YAML004", "the document has no 'trees' list; add 'trees:' with at least one tree", root)
        else:
            for item in self.sequence(pairs["trees"][1], "trees"):
                tree = self.tree(item)
                if tree is not None:
                    trees.append(tree)
        models: list[NodeModel] = []
        if "models" in pairs:
            for item in self.sequence(pairs["models"][1], "models"):
                model = self.model(item)
                if model is not None:
                    models.append(model)
        tasks: list[Task] = []
        if "tasks" in pairs:
            for item in self.sequence(pairs["tasks"][1], "tasks"):
                task = self.task(item)
                if task is not None:
                    tasks.append(task)
        cost_model = self.cost_model(pairs["cost_model"][1]) if "cost_model" in pairs else None
        schedule = self.schedule(pairs["schedule"][1]) if "schedule" in pairs else None
        ros_settings = self.ros_settings(pairs["ros_interfaces"][1]) if "ros_interfaces" in pairs else None
        ros_leaves: list[RosLeaf] = []
        if "ros_nodes" in pairs:
            for item in self.sequence(pairs["ros_nodes"][1], "ros_nodes"):
                leaf = self.ros_leaf(item)
                if leaf is not None:
                    ros_leaves.append(leaf)
        return Document(
            path=self.path,
            format_version=fmt,
            main_tree=main,
            trees=tuple(trees),
            models=tuple(models),
            includes=tuple(includes),
            span=self.span(root.value[0][0]) if root.value else self.span(root),
            attributes=attributes,
            main_tree_span=main_span,
            comments_before=self.comments(pairs, "comments"),
            comments_before_models=self.comments(pairs, "comments_before_models"),
            comments_end=self.comments(pairs, "comments_end"),
            source_syntax="yaml",
            has_models_element="models" in pairs,
            tasks=tuple(tasks),
            cost_model=cost_model,
            schedule=schedule,
            ros_leaves=tuple(ros_leaves),
            ros_settings=ros_settings,
        )

    def comments(self, pairs: dict[str, tuple[ScalarNode, YamlNode]], key: str) -> tuple[str, ...]:
        return self.strings(pairs[key][1], key) if key in pairs else ()

    def include(self, node: YamlNode) -> Include | None:
        pairs = dict((k.value, (k, v)) for k, v in self.mapping(node, "an include", _INCLUDE_KEYS))
        if not isinstance(node, MappingNode):
            return None
        span = self.span(node)
        comments = self.comments(pairs, "comments")
        ros_pkg = self.scalar(pairs["ros_pkg"][1], "ros_pkg") if "ros_pkg" in pairs else None
        value = self.scalar(pairs["path"][1], "the include path") if "path" in pairs else None
        if value is None or not value.strip():
            if "path" not in pairs:
                self.report("YAML004", "an include needs a 'path' (the file, relative to this one)", node)
            return Include("", span, ros_pkg, None, None, comments)
        if ros_pkg is not None and not os.path.isabs(value):
            msg = f"include ros_pkg '{ros_pkg}' needs ROS, which costbt does not have: use a relative path"
            self.report("YAML007", msg, pairs["ros_pkg"][1])
            return Include(value, span, ros_pkg, None, None, comments)
        joined = joined_include_path(self.base_dir, value)
        document = self.load_include(joined, pairs["path"][1])
        return Include(value, span, ros_pkg, os.path.abspath(joined), document, comments)

    def load_include(self, joined: str, where: YamlNode) -> Document | None:
        problem = include_problem(joined, _LOADING)
        if problem is not None:
            self.report("YAML007", problem, where)
            return None
        from costbt_dsl.frontends import load_document  # late: the package imports this module

        document, diagnostics = load_document(joined)
        self.diagnostics.extend(diagnostics)
        return document

    # -- trees and nodes -----------------------------------------------------------------
    def tree(self, node: YamlNode) -> TreeDef | None:
        pairs = dict((k.value, (k, v)) for k, v in self.mapping(node, "a tree", _TREE_KEYS))
        if not isinstance(node, MappingNode):
            return None
        tree_id = self.scalar(pairs["ID"][1], "the tree ID") if "ID" in pairs else None
        implicit = tree_id is None and "ID" not in pairs
        if tree_id is None:
            tree_id = f"BehaviorTree_{self.tree_counter}"
            self.tree_counter += 1
        root: Node | None = None
        if "root" not in pairs:
            self.report("YAML004", f"tree '{tree_id}' has no 'root' node; add 'root:' with one node", node)
        else:
            root = self.node(pairs["root"][1], 1)
        attributes = self.attributes(pairs["attributes"][1], "the tree's attributes") if "attributes" in pairs else ()
        return TreeDef(
            id=tree_id,
            root=root,
            span=self.span(node.value[0][0]) if node.value else self.span(node),
            attributes=attributes,
            implicit_id=implicit,
            comments_before=self.comments(pairs, "comments"),
        )

    def node(self, node: YamlNode, depth: int) -> Node | None:
        if depth > _MAX_DEPTH:
            self.report("YAML011", f"nodes are nested more than {_MAX_DEPTH} levels deep", node)
            raise _Abort
        self.visit(node)
        if not isinstance(node, MappingNode) or len(node.value) != 1:
            got = f"a mapping with {len(node.value)} keys" if isinstance(node, MappingNode) else _describe(node)
            msg = f"a node must be a mapping with one key, its ID ('- Sequence:', '- MyAction: {{port: 1}}'), not {got}"
            self.report("YAML008", msg, node)
            return None
        key, body = node.value[0]
        self.visit(key)
        if not isinstance(key, ScalarNode) or not key.value:
            self.report("YAML008", f"a node's key must be its ID, not {_describe(key)}", key)
            return None
        tag = str(key.value)
        span = self.span(key)
        attrs: list[Attribute] = []
        children: list[Node] = []
        comments: tuple[str, ...] = ()
        comments_end: tuple[str, ...] = ()
        xml_tag: str | None = None
        id_attr: Attribute | None = None
        name: str | None = None
        is_null = isinstance(body, ScalarNode) and body.tag == _NULL_TAG
        if not is_null:
            for k, v in self.mapping(body, f"node {tag}", None):
                if isinstance(v, ScalarNode):
                    if not self.xml_name(k, f"an attribute of node {tag}"):
                        continue
                    a = _make_attribute(k.value, str(v.value), self.span(k, v))
                    if k.value == "ID":
                        id_attr = a
                    elif k.value == "name":
                        name = a.value
                    else:
                        attrs.append(a)
                    self.seen.add(id(v))
                elif k.value == "children":
                    for item in self.sequence(v, f"the children of {tag}"):
                        child = self.node(item, depth + 1)
                        if child is not None:
                            children.append(child)
                elif k.value == "comments":
                    comments = self.strings(v, f"the comments before {tag}")
                elif k.value == "comments_end":
                    comments_end = self.strings(v, f"the comments at the end of {tag}")
                elif k.value == "xml":
                    for _, xv in self.mapping(v, f"the xml settings of {tag}", ("tag",)):
                        xml_tag = self.scalar(xv, "the XML tag")
                        if xml_tag and not self.xml_name(xv, "an XML element"):
                            xml_tag = None
                else:
                    msg = f"attribute '{k.value}' of node {tag} must be a single value, not {_describe(v)}"
                    self.report("YAML002", msg, v)
        if not xml_tag:
            self.xml_name(key, "an XML element (a node's key is its element name)")
        element = xml_tag if xml_tag else tag
        explicit = is_explicit_element(element)

        def missing_id() -> None:
            msg = f"node {tag} needs an ID naming the node type (as '- {tag}: {{ID: MyNode}}')"
            self.diagnostics.append(error("YAML004", msg, span))

        def unexpected_id(a: Attribute) -> None:
            msg = f"node {tag} must not have an ID: its key is its ID (or write '- Action: {{ID: {tag}}}')"
            self.diagnostics.append(error("YAML003", msg, a.span))

        node_id, subtree_id = node_identity(tag, id_attr, missing_id, unexpected_id)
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
            comments_end,
        )

    # -- models --------------------------------------------------------------------------
    def model(self, node: YamlNode) -> NodeModel | None:
        pairs = dict((k.value, (k, v)) for k, v in self.mapping(node, "a node model", _MODEL_KEYS))
        if not isinstance(node, MappingNode):
            return None
        kind_text = self.scalar(pairs["kind"][1], "the model kind") if "kind" in pairs else "action"
        if kind_text not in _KINDS:
            self.report("YAML005", f"model kind '{kind_text}' is not one of {', '.join(_KINDS)}", pairs["kind"][1])
            return None
        if "ID" not in pairs:
            self.report("YAML004", "a node model needs an 'ID'", node)
            return None
        model_id = self.scalar(pairs["ID"][1], "the model ID")
        if model_id is None:
            return None
        ports = (
            [p for item in self.sequence(pairs["ports"][1], "ports") if (p := self.port(item)) is not None]
            if "ports" in pairs
            else []
        )
        metadata: list[tuple[str, str]] = []
        if "metadata" in pairs:
            for item in self.sequence(pairs["metadata"][1], "metadata"):
                entry = self.strings(item, "a metadata entry ([key, value])")
                if len(entry) != 2:
                    self.report("YAML002", "a metadata entry must be a pair [key, value]", item)
                    continue
                if not is_xml_name(entry[0]):
                    key = item.value[0] if isinstance(item, SequenceNode) and item.value else item
                    self.xml_name(key, "a metadata entry (BT.CPP writes it as an XML attribute)")
                    continue
                metadata.append((entry[0], entry[1]))
        editable = self.flag(pairs["editable"][1], "editable") if "editable" in pairs else False
        return NodeModel(
            kind=kind_text,  # type: ignore[arg-type]
            id=model_id,
            ports=tuple(ports),
            span=self.span(node.value[0][0]) if node.value else self.span(node),
            editable=bool(editable),
            metadata=tuple(metadata),
            attributes=self.attributes(pairs["attributes"][1], "the model's attributes")
            if "attributes" in pairs
            else (),
            comments_before=self.comments(pairs, "comments"),
        )

    def port(self, node: YamlNode) -> PortModel | None:
        pairs = dict((k.value, (k, v)) for k, v in self.mapping(node, "a port", _PORT_KEYS))
        if not isinstance(node, MappingNode):
            return None
        if "name" not in pairs:
            self.report("YAML004", "a port needs a 'name'", node)
            return None
        values = {k: self.scalar(v, f"the port's {k}") for k, (_, v) in pairs.items()}
        direction = values.get("direction") or "input"
        if direction not in _DIRECTIONS:
            msg = f"port direction '{direction}' is not one of input, output, inout"
            self.report("YAML005", msg, pairs["direction"][1])
            return None
        return PortModel(
            name=values["name"] or "",
            direction=direction,  # type: ignore[arg-type]
            type=values.get("type"),
            default=values.get("default"),
            description=values.get("description") or "",
            span=self.span(node),
        )

    # -- cost model ----------------------------------------------------------------------
    def task(self, node: YamlNode) -> Task | None:
        found = self.mapping(node, "a task", _TASK_KEYS)
        if not isinstance(node, MappingNode):
            return None
        pairs = dict((k.value, (k, v)) for k, v in found)
        missing = [k for k in ("id", "position", "weight", "duration") if k not in pairs]
        for k in missing:
            self.report("YAML004", f"a task needs '{k}'", node)
        if missing:
            return None
        ok = True
        task_id = self.scalar(pairs["id"][1], "the task id")
        position_node = pairs["position"][1]
        position = [self.number(v, "position") for v in self.sequence(position_node, "position")]
        if len(position) != 3:
            ok = False
            if isinstance(position_node, SequenceNode):
                self.report("YAML005", "position must be three numbers [x, y, z] (metres)", position_node)
        weight = self.number(pairs["weight"][1], "weight (kg)")
        duration = self.number(pairs["duration"][1], "duration (s)")
        means: list[tuple[str, float]] = []
        if "mean_duration" in pairs:
            for agent, value in self.mapping(pairs["mean_duration"][1], "mean_duration", None):
                d = self.number(value, "mean_duration (s)")
                if d is not None:
                    means.append((agent.value, d))
        kw: dict[str, object] = {}
        if "horizontal" in pairs:
            text = self.scalar(pairs["horizontal"][1], "horizontal")
            if text is not None:
                try:
                    metres = float(text.strip())
                except ValueError:
                    kw["horizontal"] = text.strip()
                else:
                    if math.isfinite(metres):
                        kw["horizontal"] = metres
                    else:
                        msg = f"horizontal '{text}' is not a finite distance (metres)"
                        self.report("YAML005", msg, pairs["horizontal"][1])
                        ok = False
        for key in ("lifts_per_minute", "hours_per_day"):
            if key in pairs:
                n = self.number(pairs[key][1], key)
                if n is not None:
                    kw[key] = n
        if "twist" in pairs:
            t = self.flag(pairs["twist"][1], "twist")
            if t is not None:
                kw["twist"] = t
        if "agents" in pairs:
            kw["agents"] = tuple(a.strip() for a in self.strings(pairs["agents"][1], "agents") if a.strip())
        if "description" in pairs:
            desc = self.scalar(pairs["description"][1], "description")
            kw["description"] = desc or ""
        if "comments" in pairs:
            kw["comments_before"] = self.strings(pairs["comments"][1], "comments")
        if not ok or task_id is None or weight is None or duration is None or any(p is None for p in position):
            return None
        x, y, z = (float(p) for p in position if p is not None)
        return Task(
            id=task_id.strip(),
            position=(x, y, z),
            weight=weight,
            duration_nominal=duration,
            duration_mean=tuple(means),
            span=self.span(node),
            field_spans=tuple((k.value, self.span(k, v)) for k, v in found if k.value != "comments"),
            **kw,  # type: ignore[arg-type]
        )

    def cost_model(self, node: YamlNode) -> CostModel | None:
        found = self.mapping(node, "cost_model", _COST_KEYS)
        kw: dict[str, object] = {}
        for k, v in found:
            if k.value == "terms":
                kw["terms"] = tuple(t.strip() for t in self.strings(v, "terms") if t.strip())
            elif k.value == "epsilon":
                e = self.number(v, "epsilon")
                if e is not None:
                    kw["epsilon"] = e
            else:
                text = self.scalar(v, k.value)
                if text is not None:
                    kw[k.value] = text.strip()
        spans = tuple((k.value, self.span(k, v)) for k, v in found)
        return CostModel(span=self.span(node), field_spans=spans, **kw)  # type: ignore[arg-type]

    def rule(self, node: YamlNode, is_default: bool) -> WeightRule:
        what = "the default rule" if is_default else "a rule"
        keys = tuple(k for k in _RULE_KEYS if not (is_default and k == "when"))
        found = self.mapping(node, what, keys)
        values = {k: 0.0 for k in ("eta", "rho", "xi", "upsilon")}
        when: str | None = None
        when_span: SourceSpan | None = None
        name = ""
        for k, v in found:
            if k.value == "when":
                when, when_span = self.scalar(v, "when"), self.span(v)
            elif k.value == "name":
                name = self.scalar(v, "the rule's name") or ""
            else:
                n = self.number(v, k.value)
                if n is not None:
                    values[k.value] = n
        if not is_default and when is None and not any(k.value == "when" for k, _ in found):
            self.report("YAML004", "a rule needs a 'when' condition (a script)", node)
        return WeightRule(
            when=when,
            weights=Weights(**values),
            name=name,
            span=self.span(node),
            when_span=when_span,
            field_spans=tuple((k.value, self.span(k, v)) for k, v in found),
        )

    def schedule(self, node: YamlNode) -> WeightSchedule | None:
        pairs = dict((k.value, (k, v)) for k, v in self.mapping(node, "schedule", _SCHEDULE_KEYS))
        rules = (
            [self.rule(item, False) for item in self.sequence(pairs["rules"][1], "rules")] if "rules" in pairs else []
        )
        if "default" in pairs:
            default = self.rule(pairs["default"][1], True)
        else:
            default = WeightRule(None, Weights(), "default", self.span(node))
        return WeightSchedule(tuple(rules), default, self.span(node))

    # -- ROS leaves ----------------------------------------------------------------------
    def ros_settings(self, node: YamlNode) -> RosSettings:
        found = dict((k.value, (k, v)) for k, v in self.mapping(node, "ros_interfaces", _ROS_SETTINGS_KEYS))
        paths: tuple[str, ...] = ()
        distro: str | None = None
        if "path" in found:
            value = found["path"][1]
            if isinstance(value, ScalarNode):  # one folder may be written without a list
                text = self.scalar(value, "path")
                paths = (text,) if text else ()
            else:
                paths = self.strings(value, "path")
        if "distro" in found:
            distro = self.scalar(found["distro"][1], "distro")
        spans = tuple((k, self.span(*found[k])) for k in _ROS_SETTINGS_KEYS if k in found)
        return RosSettings(paths, distro, self.span(node), spans)

    def ros_leaf(self, node: YamlNode) -> RosLeaf | None:
        found = self.mapping(node, "a ROS leaf", None)
        if not isinstance(node, MappingNode):
            return None
        pairs = dict((k.value, (k, v)) for k, v in found)
        kind = self.scalar(pairs["kind"][1], "kind") if "kind" in pairs else None
        name_key = NAME_KEYS.get(kind or "")
        if name_key is None:  # an unknown kind (the validator reports it): the first *_name is its name
            name_key = next((n for n in _ROS_NAME_KEYS if n in pairs), "action_name")
        fixed = {"comments", "ID", "kind", name_key, "type", "description", "ports"}
        missing = [k for k in ("ID", "kind", name_key, "type") if k not in pairs]
        for key in missing:
            self.report("YAML004", f"a ROS leaf needs '{key}'", node)
        if missing or kind is None:
            return None
        texts: dict[str, str] = {}
        for key in ("ID", name_key, "type", "description"):
            if key in pairs:
                text = self.scalar(pairs[key][1], key)
                if text is None:
                    return None
                texts[key] = text
        options: list[tuple[str, str]] = []
        option_spans: list[tuple[str, SourceSpan]] = []
        for k, v in found:
            if k.value in fixed:
                continue
            text = self.scalar(v, f"option '{k.value}'")
            if text is not None:
                options.append((k.value, text))
                option_spans.append((k.value, self.span(k, v)))
        ports: list[RosPortMap] = []
        if "ports" in pairs:
            for item in self.sequence(pairs["ports"][1], "ports"):
                port = self.ros_port(item)
                if port is not None:
                    ports.append(port)
        spans = [("id", self.span(*pairs["ID"])), ("ros_name", self.span(*pairs[name_key]))]
        spans.append(("type", self.span(*pairs["type"])))
        if "description" in pairs:
            spans.append(("description", self.span(*pairs["description"])))
        return RosLeaf(
            id=texts["ID"],
            kind=kind,  # type: ignore[arg-type]  # the validator reports a kind that is not one
            ros_name=texts[name_key],
            type=texts["type"],
            ports=tuple(ports),
            options=tuple(options),
            description=texts.get("description", ""),
            span=self.span(node),
            field_spans=tuple(spans + option_spans),
            comments_before=self.comments(pairs, "comments"),
        )

    def ros_port(self, node: YamlNode) -> RosPortMap | None:
        found = self.mapping(node, "a ROS port", _ROS_PORT_KEYS)
        if not isinstance(node, MappingNode):
            return None
        pairs = dict((k.value, (k, v)) for k, v in found)
        roles = [r for r in ("input", "output", "feedback") if r in pairs]
        if len(roles) != 1:
            msg = "a ROS port needs one of 'input', 'output', 'feedback' (the port's name)"
            if roles:
                msg = f"a ROS port has one role, not {len(roles)} ({', '.join(roles)}); keep one"
            self.report("YAML004" if not roles else "YAML003", msg, node)
            return None
        if "field" not in pairs:
            self.report("YAML004", "a ROS port needs 'field' (the message field's dotted path)", node)
            return None
        role: RosRole = roles[0]  # type: ignore[assignment]
        port = self.scalar(pairs[role][1], role)
        field_path = self.scalar(pairs["field"][1], "field")
        default = self.scalar(pairs["default"][1], "default") if "default" in pairs else None
        if port is None or field_path is None or ("default" in pairs and default is None):
            return None
        spans = [("port", self.span(*pairs[role])), ("field", self.span(*pairs["field"]))]
        if "default" in pairs:
            spans.append(("default", self.span(*pairs["default"])))
        return RosPortMap(
            port=port,
            field=field_path,
            role=role,
            default=default,
            span=self.span(node),
            field_spans=tuple(spans),
            comments_before=self.comments(pairs, "comments"),
        )


def _describe(node: YamlNode) -> str:
    if isinstance(node, MappingNode):
        return "a mapping"
    if isinstance(node, SequenceNode):
        return "a list"
    if isinstance(node, ScalarNode):
        if node.tag == _NULL_TAG:
            return "nothing"
        shown = node.value if len(node.value) <= 30 else node.value[:27] + "..."
        return f"the value '{' '.join(shown.split())}'"
    return "a value"


class _AliasFound(yaml.MarkedYAMLError):
    """An alias (``*name``): refused where it is written, since walking shared nodes can explode."""


class _Loader(yaml.SafeLoader):
    """SafeLoader whose composer refuses aliases at their position."""

    def compose_node(self, parent: YamlNode | None, index: int) -> YamlNode | None:  # noqa: D102
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            raise _AliasFound(problem="alias", problem_mark=event.start_mark)
        return super().compose_node(parent, index)  # type: ignore[no-any-return,arg-type]


def _resolve(self: object, kind: type, value: object, implicit: tuple[bool, bool]) -> str:
    """Tag a node without YAML's type guessing: the reader takes every scalar as its text.

    Only nulls matter (``AlwaysSuccess:`` with nothing after it); the regular-expression resolver
    PyYAML runs on every scalar would be most of the reading time.
    """
    if kind is ScalarNode:
        return _NULL_TAG if implicit[0] and value in _NULLS else _STR_TAG
    return "tag:yaml.org,2002:seq" if kind is SequenceNode else "tag:yaml.org,2002:map"


#: libyaml's composer when PyYAML has it (about five times faster); the pure-Python one otherwise.
_FAST_LOADER: type = type("_FastLoader", (getattr(yaml, "CSafeLoader", _Loader),), {"resolve": _resolve})
#: The front end's resolver as :func:`~costbt_dsl.frontends._yaml_fast.fast_compose` calls it.
_FAST_RESOLVE = functools.partial(_resolve, None)


def _compose(text: str, path: str, diagnostics: list[Diagnostic], fast: bool = True) -> YamlNode | None:
    """The one document of ``text``, or None with the problem in ``diagnostics``.

    The YAML costbt's writer produces is composed by :func:`~costbt_dsl.frontends._yaml_fast.fast_compose`
    (the same node graph, several times faster); anything outside that subset, invalid YAML included,
    goes to PyYAML, which reports problems. The fast loader resolves aliases silently (the walk then
    meets a node twice and asks for the slow one, which reports the alias where it is written).
    """
    if fast:
        try:
            return fast_compose(text, _FAST_RESOLVE)
        except NotInSubset:
            pass  # outside the writer's subset, or not valid YAML: PyYAML composes it and reports
    try:
        nodes = list(yaml.compose_all(text, Loader=_FAST_LOADER if fast else _Loader))
    except _AliasFound as exc:
        mark = exc.problem_mark
        span = SourceSpan(path, mark.line + 1, mark.column + 1) if mark is not None else SourceSpan(path, 1, 1)
        msg = "anchors and aliases (&name, *name) are not supported; write the value out"
        diagnostics.append(error("YAML010", msg, span))
        return None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        line, column = (mark.line + 1, mark.column + 1) if mark is not None else (1, 1)
        problem = " ".join(f"{exc.context or ''} {exc.problem or ''}".split()) or "malformed YAML"
        if "nesting depth" in problem:  # libyaml's own limit
            diagnostics.append(error("YAML011", "the document is nested too deeply", SourceSpan(path, line, column)))
            return None
        diagnostics.append(error("YAML001", f"malformed YAML: {problem}", SourceSpan(path, line, column)))
        return None
    except yaml.reader.ReaderError as exc:
        msg, line, column = reader_problem(exc, text, byte_offset=fast and hasattr(yaml, "CSafeLoader"))
        diagnostics.append(error("YAML001", f"malformed YAML: {msg}", SourceSpan(path, line, column)))
        return None
    except yaml.YAMLError as exc:
        msg = " ".join(str(exc).split())
        diagnostics.append(error("YAML001", f"malformed YAML: {msg}", SourceSpan(path, 1, 1)))
        return None
    if not nodes:
        msg = "the file is empty; a document needs at least 'trees:'"
        diagnostics.append(error("YAML009", msg, SourceSpan(path, 1, 1)))
        return None
    if len(nodes) > 1:
        mark = nodes[1].start_mark
        msg = "the file holds several YAML documents (---); keep one"
        diagnostics.append(error("YAML009", msg, SourceSpan(path, mark.line + 1, mark.column + 1)))
        return None
    return nodes[0]


def _alias_refused(text: str, path: str) -> Diagnostic:
    """YAML010 at the first alias of ``text``, found in the event stream (no composing, no recursion).

    Composing again with the alias-refusing loader would recurse once per nesting level of what comes
    before the alias, which is as deep as libyaml allows.
    """
    span = SourceSpan(path, 1, 1)
    for event in yaml.parse(text, Loader=_FAST_LOADER):
        if isinstance(event, yaml.AliasEvent):
            mark = event.start_mark
            if mark is not None:
                span = SourceSpan(path, mark.line + 1, mark.column + 1)
            break
    msg = "anchors and aliases (&name, *name) are not supported; write the value out"
    return error("YAML010", msg, span)


def _parse(text: str, path: str, base_dir: str, real: str | None) -> tuple[Document | None, list[Diagnostic]]:
    diagnostics: list[Diagnostic] = []
    reader = _Reader(path, base_dir, diagnostics)
    try:
        with paused_gc():  # composing makes millions of objects the cyclic GC need not scan
            root = _compose(text, path, diagnostics)
            if root is None:
                return None, diagnostics
            remember_source(path, text)
            with _LOADING.loading(real, path):
                document = reader.document(root)
            # Free the composed graph by reference counting while the collector is still paused, so
            # that its first run afterwards does not scan millions of dead nodes and marks.
            del root
        return document, diagnostics
    except _Abort:
        return None, diagnostics
    except _AliasMet:
        del diagnostics[:]
        diagnostics.append(_alias_refused(text, path))
        return None, diagnostics
    except RecursionError:
        diagnostics.append(error("YAML011", "the document is nested too deeply to read", SourceSpan(path, 1, 1)))
        return None, diagnostics
    except Exception as exc:  # noqa: BLE001 - a user's file must never crash the reader
        diagnostics.append(internal_error(path, exc))
        return None, diagnostics


def parse_yaml_string(
    text: str | bytes, path: str = "<string>", base_dir: str | None = None
) -> tuple[Document | None, list[Diagnostic]]:
    """Read a costbt YAML document given as text.

    Args:
        text: the document (bytes are read as UTF-8).
        path: the name diagnostics and spans use.
        base_dir: directory for relative include paths; default the current directory.

    Returns:
        The document (None when nothing usable could be read) and every diagnostic found.
    """
    return parse_text_with(_parse, _INPUT_CODES, text, path, base_dir)


def parse_yaml_file(path: str) -> tuple[Document | None, list[Diagnostic]]:
    """Read a costbt YAML file and every file it includes.

    Args:
        path: the file; diagnostics use it as given.

    Returns:
        The document (None when the file could not be read) and every diagnostic found.
    """
    return parse_file_with(_parse, _INPUT_CODES, path)
