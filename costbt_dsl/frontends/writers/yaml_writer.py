"""The IR to costbt's YAML syntax (the format is described in :mod:`costbt_dsl.frontends.yaml_frontend`).

>>> from costbt_dsl.frontends.xml import parse_xml_string
>>> doc, _ = parse_xml_string('<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence><AlwaysSuccess/>'
...                           '</Sequence></BehaviorTree></root>')
>>> print(write_yaml(doc), end="")
BTCPP_format: '4'
trees:
- ID: T
  root:
    Sequence:
      children:
      - AlwaysSuccess: {}

Every attribute value is written as a string (quoted where YAML would read another type), numbers of
the cost model as numbers; keys keep the source's order. Reading the output gives the same IR as the
document written, spans aside.
"""

from __future__ import annotations

import re
from typing import Any

import yaml

from costbt_dsl.frontends.writers.xml_writer import (
    cost_model_field_names,
    rule_field_names,
    task_field_names,
    written_default,
)
from costbt_dsl.ir.document import EXPLICIT_TAGS, Attribute, Document, Include, Node, NodeModel, TreeDef
from costbt_dsl.ir.ros import RosLeaf, RosPortMap, RosSettings
from costbt_dsl.ir.tasks import CostModel, Task, WeightRule, WeightSchedule

__all__ = ["write_yaml"]


#: libyaml's emitter when PyYAML has it (several times faster); the pure-Python one otherwise.
_Dumper: type = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


def _number(value: float) -> int | float:
    return int(value) if value == int(value) and abs(value) < 1e15 else value


def _attributes(attributes: tuple[Attribute, ...]) -> dict[str, str]:
    return {a.name: a.value for a in attributes}


def _node(node: Node) -> dict[str, Any]:
    tag = node.tag or ("SubTree" if node.id == "SubTree" else node.id)
    body: dict[str, Any] = {}
    if node.comments_before:
        body["comments"] = list(node.comments_before)
    if tag in EXPLICIT_TAGS:
        key = tag
        ref = node.subtree_id if node.id == "SubTree" else node.id
        if ref is not None and not (node.id == "" and tag != "SubTree"):
            body["ID"] = ref
    elif tag == "SubTreePlus":
        key = "SubTree"
        body["xml"] = {"tag": tag}
        if node.subtree_id is not None:
            body["ID"] = node.subtree_id
    else:
        key = node.id
        if tag != node.id:
            body["xml"] = {"tag": tag}
    if node.name is not None:
        body["name"] = node.name
    body.update(_attributes(node.attributes))
    if node.children:
        body["children"] = [_node(c) for c in node.children]
    if node.comments_inside:
        body["comments_end"] = list(node.comments_inside)
    return {key: body}


def _tree(tree: TreeDef) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if tree.comments_before:
        out["comments"] = list(tree.comments_before)
    if not tree.implicit_id:
        out["ID"] = tree.id
    if tree.attributes:
        out["attributes"] = _attributes(tree.attributes)
    if tree.root is not None:
        out["root"] = _node(tree.root)
    return out


def _include(inc: Include) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if inc.comments_before:
        out["comments"] = list(inc.comments_before)
    if inc.path:
        out["path"] = inc.path
    if inc.ros_pkg is not None:
        out["ros_pkg"] = inc.ros_pkg
    return out


def _model(model: NodeModel) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if model.comments_before:
        out["comments"] = list(model.comments_before)
    out["kind"] = model.kind
    out["ID"] = model.id
    if model.editable:
        out["editable"] = True
    if model.attributes:
        out["attributes"] = _attributes(model.attributes)
    if model.metadata:
        out["metadata"] = [[k, v] for k, v in model.metadata]
    if model.ports:
        ports = []
        for p in model.ports:
            port: dict[str, Any] = {"name": p.name, "direction": p.direction}
            if p.type is not None:
                port["type"] = p.type
            if p.default is not None:
                port["default"] = p.default
            if p.description:
                port["description"] = p.description
            ports.append(port)
        out["ports"] = ports
    return out


def _task(task: Task) -> dict[str, Any]:
    values: dict[str, Any] = {
        "id": task.id,
        "position": [_number(v) for v in task.position],
        "weight": _number(task.weight),
        "duration": _number(task.duration_nominal),
        "mean_duration": {a: _number(v) for a, v in task.duration_mean},
        "horizontal": task.horizontal if isinstance(task.horizontal, str) else _number(task.horizontal),
        "twist": task.twist,
        "lifts_per_minute": _number(task.lifts_per_minute),
        "hours_per_day": _number(task.hours_per_day),
        "agents": list(task.agents),
        "description": task.description,
    }
    out: dict[str, Any] = {}
    if task.comments_before:
        out["comments"] = list(task.comments_before)
    out.update((n, values[n]) for n in task_field_names(task))
    return out


def _cost_model(model: CostModel) -> dict[str, Any]:
    values: dict[str, Any] = {
        "terms": list(model.terms),
        "epsilon": _number(model.epsilon),
        "ergonomics": model.ergonomics,
        "duration_agent": model.duration_agent,
    }
    return {n: values[n] for n in cost_model_field_names(model)}


def _rule(rule: WeightRule) -> dict[str, Any]:
    values: dict[str, Any] = {"name": rule.name, "when": rule.when}
    values.update({k: _number(v) for k, v in rule.weights.as_dict().items()})
    return {n: values[n] for n in rule_field_names(rule)}


def _schedule(schedule: WeightSchedule) -> dict[str, Any]:
    out: dict[str, Any] = {"rules": [_rule(r) for r in schedule.rules]}
    default = written_default(schedule)
    if default is not None:
        out["default"] = _rule(default)
    return out


_INT_TEXT = re.compile(r"-?(?:0|[1-9][0-9]*)\Z")
_FLOAT_TEXT = re.compile(r"-?(?:0|[1-9][0-9]*)\.[0-9]+\Z")


def _option_value(text: str) -> int | float | str:
    """An option's raw text as YAML data: a plain number when it reads back as the same text."""
    if _INT_TEXT.match(text):
        return int(text)
    if _FLOAT_TEXT.match(text) and repr(float(text)) == text:
        return float(text)
    return text


def _ros_port(port: RosPortMap) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if port.comments_before:
        out["comments"] = list(port.comments_before)
    out[port.role] = port.port
    out["field"] = port.field
    if port.default is not None:
        out["default"] = port.default
    return out


def _ros_leaf(leaf: RosLeaf) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if leaf.comments_before:
        out["comments"] = list(leaf.comments_before)
    out["ID"] = leaf.id
    out["kind"] = leaf.kind
    out[leaf.name_port] = leaf.ros_name
    out["type"] = leaf.type
    if leaf.description or any(n == "description" for n, _ in leaf.field_spans):
        out["description"] = leaf.description
    for name, value in leaf.options:
        out[name] = _option_value(value)
    if leaf.ports:
        out["ports"] = [_ros_port(p) for p in leaf.ports]
    return out


def _ros_settings(settings: RosSettings) -> dict[str, Any]:
    out: dict[str, Any] = {}
    if settings.interfaces or any(n == "path" for n, _ in settings.field_spans):
        out["path"] = list(settings.interfaces)
    if settings.distro is not None:
        out["distro"] = settings.distro
    return out


def document_data(doc: Document) -> dict[str, Any]:
    """The document as plain YAML data (mappings in the order they are written)."""
    out: dict[str, Any] = {}
    if doc.comments_before:
        out["comments"] = list(doc.comments_before)
    if doc.format_version is not None:
        out["BTCPP_format"] = doc.format_version
    if doc.main_tree is not None:
        out["main_tree_to_execute"] = doc.main_tree
    if doc.attributes:
        out["root_attributes"] = _attributes(doc.attributes)
    if doc.includes:
        out["includes"] = [_include(i) for i in doc.includes]
    out["trees"] = [_tree(t) for t in doc.trees]
    if doc.comments_before_models:
        out["comments_before_models"] = list(doc.comments_before_models)
    if doc.models or doc.has_models_element:
        out["models"] = [_model(m) for m in doc.models]
    if doc.tasks:
        out["tasks"] = [_task(t) for t in doc.tasks]
    if doc.cost_model is not None:
        out["cost_model"] = _cost_model(doc.cost_model)
    if doc.schedule is not None:
        out["schedule"] = _schedule(doc.schedule)
    if doc.ros_settings is not None:
        out["ros_interfaces"] = _ros_settings(doc.ros_settings)
    if doc.ros_leaves:
        out["ros_nodes"] = [_ros_leaf(leaf) for leaf in doc.ros_leaves]
    if doc.comments_end:
        out["comments_end"] = list(doc.comments_end)
    return out


def write_yaml(doc: Document) -> str:
    """Write ``doc`` in costbt's YAML syntax (included documents are referenced, not written).

    Args:
        doc: the document, from any front end.

    Returns:
        The YAML text, ending with a newline.
    """
    text: str = yaml.dump(
        document_data(doc),
        Dumper=_Dumper,
        sort_keys=False,
        allow_unicode=True,
        width=100_000,
        default_flow_style=None,
    )
    return text
