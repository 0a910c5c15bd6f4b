"""The IR to costbt's DSL (``.cbt``; the syntax is described in :mod:`costbt_dsl.frontends.cbt_frontend`).

>>> from costbt_dsl.frontends.xml import parse_xml_string
>>> doc, _ = parse_xml_string('<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence><AlwaysSuccess/>'
...                           '</Sequence></BehaviorTree></root>')
>>> print(write_cbt(doc), end="")
root BTCPP_format="4"
<BLANKLINE>
tree T {
  Sequence {
    AlwaysSuccess
  }
}

The output is canonical: one item per line, two spaces of indentation, top-level items in a fixed
order (the leading comments and root, includes, trees, models, tasks, cost model, weights) separated by
blank lines, a bare ``root`` header only when there are leading comments to hold, attributes in
the source's order after ``ID`` and ``name``, fields in the order the source wrote them. Writing the
IR read from the output gives the same bytes, and reading it gives the same IR, spans aside.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

from costbt_dsl.frontends._cbt_raw import ATTR, NAME, NODE_ID, NUMBER, ROS_TYPE, TYPE
from costbt_dsl.frontends.writers.xml_writer import (
    cost_model_fields,
    format_number,
    rule_fields,
    task_fields,
    written_default,
)
from costbt_dsl.ir.document import EXPLICIT_TAGS, Document, Include, Node, NodeModel, PortModel, TreeDef
from costbt_dsl.ir.ros import RosLeaf, RosPortMap, RosSettings
from costbt_dsl.ir.tasks import CostModel, Task, WeightRule, WeightSchedule

__all__ = ["write_cbt"]

_INDENT = "  "
_NAME = re.compile(rf"{NAME}\Z")
_NODE_ID = re.compile(rf"{NODE_ID}\Z")
_ATTR_NAME = re.compile(ATTR.removesuffix(r"[ \t]*=") + r"\Z")
_TYPE = re.compile(rf"{TYPE}\Z")
_CONTROL = re.compile(r"[\x00-\x08\x0b\x0c\x0e-\x1f\x7f]")
_DIRECTIONS = {"input": "in", "output": "out", "inout": "inout"}
_ROS_ROLES = {"input": "in", "output": "out", "feedback": "feedback"}
_ROS_TYPE = re.compile(rf"{ROS_TYPE}\Z")
_NUMBER = re.compile(rf"{NUMBER}\Z")


def quote(value: str) -> str:
    """``value`` as a DSL string literal (``"…"`` with escapes)."""
    out = value.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n").replace("\r", "\\r").replace("\t", "\\t")
    if _CONTROL.search(out):
        out = _CONTROL.sub(lambda m: f"\\u{{{ord(m.group()):x}}}", out)
    return f'"{out}"'


def _name(value: str) -> str:
    """A name: bare when it is a word, else quoted."""
    return value if _NAME.match(value) else quote(value)


def _attr(name: str, value: str) -> str:
    key = name if _ATTR_NAME.match(name) else quote(name)
    return f"{key}={quote(value)}"


def comment_lines(text: str) -> list[str]:
    """The DSL form of one IR comment: ``// text`` for `` text `` on one line, else ``/*text*/``."""
    body = text[:-1]
    if text.endswith(" ") and "\n" not in text and "\r" not in text and body == body.rstrip():
        return ["//" + body]
    return ("/*" + text.replace("*/", "* /") + "*/").split("\n")


class _Writer:
    def __init__(self) -> None:
        self.lines: list[str] = []

    def emit(self, depth: int, text: str) -> None:
        self.lines.append(_INDENT * depth + text)

    def comments(self, depth: int, comments: Iterable[str]) -> None:
        for c in comments:
            first, *rest = comment_lines(c)
            self.emit(depth, first)
            self.lines.extend(rest)  # the inside of a block comment is kept exactly

    def blank(self) -> None:
        if self.lines and self.lines[-1] != "":
            self.lines.append("")

    # -- document ------------------------------------------------------------------------
    def document(self, doc: Document) -> str:
        header: list[str] = []
        if doc.format_version is not None:
            header.append(_attr("BTCPP_format", doc.format_version))
        if doc.main_tree is not None:
            header.append(_attr("main_tree_to_execute", doc.main_tree))
        header.extend(_attr(a.name, a.value) for a in doc.attributes)
        self.comments(0, doc.comments_before)
        if header or doc.comments_before:
            # The leading comments belong to the header: without one they would be read as the first item's.
            self.emit(0, " ".join(["root", *header]))
        if doc.includes:
            self.blank()
            for inc in doc.includes:
                self.include(inc)
        for tree in doc.trees:
            self.blank()
            self.tree(tree)
        if doc.models or doc.has_models_element:
            self.blank()
            self.comments(0, doc.comments_before_models)
            self.models(doc.models)
        for task in doc.tasks:
            self.blank()
            self.task(task)
        if doc.cost_model is not None:
            self.blank()
            self.cost_model(doc.cost_model)
        if doc.schedule is not None:
            self.blank()
            self.schedule(doc.schedule)
        if doc.ros_settings is not None:
            self.blank()
            self.ros_settings(doc.ros_settings)
        for leaf in doc.ros_leaves:
            self.blank()
            self.ros_leaf(leaf)
        if doc.comments_end:
            self.blank()
            self.comments(0, doc.comments_end)
        while self.lines and self.lines[-1] == "":
            self.lines.pop()
        return "\n".join(self.lines) + "\n" if self.lines else ""

    def include(self, inc: Include) -> None:
        self.comments(0, inc.comments_before)
        parts = ["include", quote(inc.path)]
        if inc.ros_pkg is not None:
            parts.append(_attr("ros_pkg", inc.ros_pkg))
        self.emit(0, " ".join(parts))

    def tree(self, tree: TreeDef) -> None:
        self.comments(0, tree.comments_before)
        parts = ["tree"] if tree.implicit_id else ["tree", _name(tree.id)]
        parts.extend(_attr(a.name, a.value) for a in tree.attributes)
        if tree.root is None:
            self.emit(0, " ".join(parts) + " {}")
            return
        self.emit(0, " ".join(parts) + " {")
        self.node(tree.root, 1)
        self.emit(0, "}")

    def node(self, node: Node, depth: int) -> None:
        self.comments(depth, node.comments_before)
        tag = node.tag or ("SubTree" if node.id == "SubTree" else node.id)
        xml_tag: str | None = None
        ref: str | None = None
        if tag in EXPLICIT_TAGS:
            key = tag
            candidate = node.subtree_id if node.id == "SubTree" else node.id
            if candidate is not None and not (node.id == "" and tag != "SubTree"):
                ref = candidate
        elif tag == "SubTreePlus":
            key, xml_tag, ref = "SubTree", tag, node.subtree_id
        else:
            key = node.id
            if tag != node.id:
                xml_tag = tag
        parts = [key if _NODE_ID.match(key) else quote(key)]
        if xml_tag is not None:
            parts.append(f"<{xml_tag}>")
        if ref is not None:
            parts.append(_attr("ID", ref))
        if node.name is not None:
            parts.append(_attr("name", node.name))
        parts.extend(_attr(a.name, a.value) for a in node.attributes)
        head = " ".join(parts)
        if not node.children and not node.comments_inside:
            self.emit(depth, head)
            return
        self.emit(depth, head + " {")
        for child in node.children:
            self.node(child, depth + 1)
        self.comments(depth + 1, node.comments_inside)
        self.emit(depth, "}")

    # -- models --------------------------------------------------------------------------
    def models(self, models: tuple[NodeModel, ...]) -> None:
        if not models:
            self.emit(0, "models {}")
            return
        self.emit(0, "models {")
        for m in models:
            self.comments(1, m.comments_before)
            parts = [m.kind, _name(m.id)]
            if m.editable:
                parts.append("editable")
            parts.extend(_attr(a.name, a.value) for a in m.attributes)
            head = " ".join(parts)
            if not m.ports and not m.metadata:
                self.emit(1, head)
                continue
            self.emit(1, head + " {")
            for p in m.ports:
                self.emit(2, _port(p))
            for key, value in m.metadata:
                self.emit(2, "metadata " + _attr(key, value))
            self.emit(1, "}")
        self.emit(0, "}")

    # -- cost model ----------------------------------------------------------------------
    def task(self, task: Task) -> None:
        self.comments(0, task.comments_before)
        names = [n for n, _ in task_fields(task)]
        if names[0] == "id":
            self.emit(0, f"task {_name(task.id)} {{")
            names = names[1:]
        else:
            self.emit(0, "task {")
        for n in names:
            self.emit(1, f"{n} = {_task_value(task, n)}")
        self.emit(0, "}")

    def cost_model(self, model: CostModel) -> None:
        values = {
            "terms": "[" + ", ".join(_name(t) for t in model.terms) + "]",
            "epsilon": format_number(model.epsilon),
            "ergonomics": _name(model.ergonomics),
            "duration_agent": _name(model.duration_agent),
        }
        fields = "  ".join(f"{n} = {values[n]}" for n, _ in cost_model_fields(model))
        self.emit(0, f"cost model {{ {fields} }}")

    def schedule(self, schedule: WeightSchedule) -> None:
        default = written_default(schedule)
        if not schedule.rules and default is None:
            self.emit(0, "weights {}")
            return
        self.emit(0, "weights {")
        for rule in schedule.rules:
            self.emit(1, f"rule {_rule(rule)}")
        if default is not None:
            self.emit(1, f"default {_rule(default)}")
        self.emit(0, "}")

    # -- ROS leaves ----------------------------------------------------------------------
    def ros_settings(self, settings: RosSettings) -> None:
        parts: list[str] = []
        if settings.interfaces or any(n == "path" for n, _ in settings.field_spans):
            parts.append("path = [" + ", ".join(quote(p) for p in settings.interfaces) + "]")
        if settings.distro is not None:
            parts.append(f"distro = {_name(settings.distro)}")
        self.emit(0, "ros interfaces { " + "  ".join(parts) + " }" if parts else "ros interfaces {}")

    def ros_leaf(self, leaf: RosLeaf) -> None:
        self.comments(0, leaf.comments_before)
        type_text = leaf.type if _ROS_TYPE.match(leaf.type) else quote(leaf.type)
        head = f"ros {_name(leaf.kind)} {_name(leaf.id)} {quote(leaf.ros_name)} {type_text} {{"
        lines: list[str] = []
        if leaf.description or any(n == "description" for n, _ in leaf.field_spans):
            lines.append(f"description = {quote(leaf.description)}")
        lines.extend(f"{name} = {_option_text(value)}" for name, value in leaf.options)
        if not lines and not leaf.ports:
            self.emit(0, head + "}")
            return
        self.emit(0, head)
        for line in lines:
            self.emit(1, line)
        for port in leaf.ports:
            self.comments(1, port.comments_before)
            self.emit(1, _ros_port(port))
        self.emit(0, "}")


def _option_text(value: str) -> str:
    """An option's raw text: bare when it is a number or a name as written, else quoted."""
    return value if _NUMBER.match(value) or _NAME.match(value) else quote(value)


def _ros_port(port: RosPortMap) -> str:
    text = f"{_ROS_ROLES[port.role]} {_name(port.port)} = {_name(port.field)}"
    if port.default is not None:
        text += f" default {quote(port.default)}"
    return text


def _port(p: PortModel) -> str:
    text = f"{_DIRECTIONS[p.direction]} {_name(p.name)}"
    if p.type is not None:
        text += ": " + (p.type if _TYPE.match(p.type) else quote(p.type))
    if p.default is not None:
        text += " = " + quote(p.default)
    if p.description:
        text += " " + quote(p.description)
    return text


def _task_value(task: Task, name: str) -> str:
    if name == "id":
        return _name(task.id)
    if name == "position":
        return "[" + ", ".join(format_number(v) for v in task.position) + "]"
    if name == "weight":
        return format_number(task.weight)
    if name == "duration":
        return format_number(task.duration_nominal)
    if name == "mean_duration":
        return "{" + ", ".join(f"{_name(a)}: {format_number(v)}" for a, v in task.duration_mean) + "}"
    if name == "horizontal":
        return _name(task.horizontal) if isinstance(task.horizontal, str) else format_number(task.horizontal)
    if name == "twist":
        return "true" if task.twist else "false"
    if name == "lifts_per_minute":
        return format_number(task.lifts_per_minute)
    if name == "hours_per_day":
        return format_number(task.hours_per_day)
    if name == "agents":
        return "[" + ", ".join(_name(a) for a in task.agents) + "]"
    return quote(task.description)


def _rule(rule: WeightRule) -> str:
    weights = rule.weights.as_dict()
    parts: list[str] = []
    for n, _ in rule_fields(rule):
        if n == "name":
            parts.append(f"name = {quote(rule.name)}")
        elif n == "when":
            parts.append(f"when = {quote(rule.when or '')}")
        else:
            parts.append(f"{n} = {format_number(weights[n])}")
    return "{ " + "  ".join(parts) + " }" if parts else "{}"


def write_cbt(doc: Document) -> str:
    """Write ``doc`` in costbt's DSL (included documents are referenced, not written).

    Args:
        doc: the document, from any front end.

    Returns:
        The DSL text, ending with a newline (empty for an empty document).
    """
    return _Writer().document(doc)
