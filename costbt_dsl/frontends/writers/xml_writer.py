"""The IR back to BehaviorTree.CPP v4 XML.

>>> from costbt_dsl.frontends.xml import parse_xml_string
>>> doc, _ = parse_xml_string('<root BTCPP_format="4"><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree></root>')
>>> print(write_xml(doc), end="")
<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4">
  <BehaviorTree ID="T">
    <AlwaysSuccess/>
  </BehaviorTree>
</root>

What the reader keeps, the writer gives back: ``main_tree_to_execute`` and the other ``<root>``
attributes, each node's element syntax (``<Sequence>`` or ``<Control ID="Sequence">``) and tag, the
attributes in source order (``ID`` and ``name`` first), comments before ``<root>`` (after the XML
declaration), before elements and after the last child, ``<TreeNodesModel>``, ``<include>`` and the
``costbt:`` extension elements (Tasks, CostModel, WeightSchedule, RosInterfaces, RosNodes, with the
``xmlns:costbt`` declaration). Reading the output again gives the same IR, spans aside. Formatting
(indentation, quotes, line breaks inside tags) is the writer's own.

So that BT.CPP and Groot2 see only declared nodes, ``<TreeNodesModel>`` also gets an entry for each
of costbt's own node types the document's trees use (``SequenceCosts``, ``FallbackCosts``,
``KeepRunningUntilSuccess``, with their ports) and for each declared ROS leaf, after the document's
own entries and sorted by ID (:func:`~costbt_dsl.ir.palette.generated_models`); built-ins are never
listed, and an entry the document has for an ID wins. The XML reader recognises these entries and
drops them (:func:`~costbt_dsl.ir.palette.strip_generated_models`), so they never become the user's.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import replace

from costbt_dsl.frontends.task_fields import COST_MODEL_FIELDS, TASK_FIELDS
from costbt_dsl.frontends.xml_costbt import COSTBT_NS, ROS_ROLE_TAGS, ros_tag_of_kind
from costbt_dsl.ir.document import EXPLICIT_TAGS, Document, Include, Node, NodeModel, TreeDef
from costbt_dsl.ir.palette import costbt_ids, generated_models
from costbt_dsl.ir.ros import RosLeaf, RosPortMap, RosSettings
from costbt_dsl.ir.tasks import CostModel, Task, WeightRule, Weights, WeightSchedule

__all__ = [
    "as_v4_xml",
    "escape_attribute",
    "format_number",
    "ros_leaf_fields",
    "ros_port_fields",
    "ros_settings_fields",
    "write_models_element",
    "write_xml",
]

_INDENT = "  "
_MODEL_TAGS = {
    "action": "Action",
    "condition": "Condition",
    "control": "Control",
    "decorator": "Decorator",
    "subtree": "SubTree",
}
_PORT_TAGS = {"input": "input_port", "output": "output_port", "inout": "inout_port"}
#: Namespace URIs for attribute prefixes the IR keeps without their declaration.
_KNOWN_PREFIXES = {"xsi": "http://www.w3.org/2001/XMLSchema-instance"}
_RULE_FIELDS = ("name", "when", "eta", "rho", "xi", "upsilon")


def escape_attribute(value: str) -> str:
    """``value`` as the inside of a double-quoted attribute (white space kept, as XML parsers read it)."""
    return (
        value.replace("&", "&amp;")
        .replace("<", "&lt;")
        .replace(">", "&gt;")
        .replace('"', "&quot;")
        .replace("\t", "&#9;")
        .replace("\n", "&#10;")
        .replace("\r", "&#13;")
    )


def _escape_text(value: str) -> str:
    return value.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;").replace("\r", "&#13;")


def _comment(text: str) -> str:
    """An XML comment; ``--`` (not allowed inside one) becomes ``- -``."""
    while "--" in text:
        text = text.replace("--", "- -")
    if text.endswith("-"):
        text += " "
    return f"<!--{text}-->"


def format_number(value: float) -> str:
    """A float as short text that reads back to the same float (``2.0`` → ``2``)."""
    if value == int(value) and abs(value) < 1e15:
        return str(int(value))
    return repr(value)


def _attrs(pairs: Iterable[tuple[str, str]]) -> str:
    return "".join(f' {name}="{escape_attribute(value)}"' for name, value in pairs)


class _Writer:
    def __init__(self) -> None:
        self.lines: list[str] = []
        self.costbt_ids = costbt_ids()
        #: costbt's own node types the trees use (seen while writing them).
        self.used: set[str] = set()

    def emit(self, depth: int, text: str) -> None:
        self.lines.append(_INDENT * depth + text)

    def comments(self, depth: int, comments: Iterable[str]) -> None:
        for c in comments:
            self.emit(depth, _comment(c))

    # -- document ------------------------------------------------------------------------
    def document(self, doc: Document) -> str:
        pairs: list[tuple[str, str]] = []
        if doc.format_version is not None:
            pairs.append(("BTCPP_format", doc.format_version))
        if doc.main_tree is not None:
            pairs.append(("main_tree_to_execute", doc.main_tree))
        pairs.extend((a.name, a.value) for a in doc.attributes)
        declared = {name.partition(":")[2] for name, _ in pairs if name.startswith("xmlns:")}
        prefixes = [n.partition(":")[0] for n, _ in pairs if ":" in n and not n.startswith("xmlns")]
        for prefix in dict.fromkeys(prefixes):
            if prefix != "xml" and prefix not in declared:
                pairs.append((f"xmlns:{prefix}", _KNOWN_PREFIXES.get(prefix, f"urn:costbt:prefix:{prefix}")))
        if doc.tasks or doc.cost_model is not None or doc.schedule is not None or has_ros(doc):
            pairs.append(("xmlns:costbt", COSTBT_NS))
        self.lines.append('<?xml version="1.0" encoding="UTF-8"?>')
        self.comments(0, doc.comments_before)
        self.emit(0, f"<root{_attrs(pairs)}>")
        for inc in doc.includes:
            self.include(inc)
        for tree in doc.trees:
            self.tree(tree)
        generated = generated_models(doc, self.used)
        if doc.models or doc.has_models_element or generated:
            self.comments(1, doc.comments_before_models)
            self.models([*doc.models, *generated])
        self.costbt(doc)
        self.comments(1, doc.comments_end)
        self.emit(0, "</root>")
        return "\n".join(self.lines) + "\n"

    def include(self, inc: Include) -> None:
        self.comments(1, inc.comments_before)
        pairs = [("path", inc.path)] if inc.path else []
        if inc.ros_pkg is not None:
            pairs.append(("ros_pkg", inc.ros_pkg))
        self.emit(1, f"<include{_attrs(pairs)}/>")

    def tree(self, tree: TreeDef) -> None:
        self.comments(1, tree.comments_before)
        pairs = [] if tree.implicit_id else [("ID", tree.id)]
        pairs.extend((a.name, a.value) for a in tree.attributes)
        if tree.root is None:
            self.emit(1, f"<BehaviorTree{_attrs(pairs)}/>")
            return
        self.emit(1, f"<BehaviorTree{_attrs(pairs)}>")
        self.node(tree.root, 2)
        self.emit(1, "</BehaviorTree>")

    def node(self, node: Node, depth: int) -> None:
        self.comments(depth, node.comments_before)
        if node.id in self.costbt_ids:
            self.used.add(node.id)
        tag = node.tag or ("SubTree" if node.id == "SubTree" else node.id)
        pairs: list[tuple[str, str]] = []
        if tag in EXPLICIT_TAGS or (node.syntax == "explicit" and tag == "SubTreePlus"):
            ref = node.subtree_id if node.id == "SubTree" else node.id
            if ref is not None and ref != "":
                pairs.append(("ID", ref))
        if node.name is not None:
            pairs.append(("name", node.name))
        pairs.extend((a.name, a.value) for a in node.attributes)
        start = f"<{tag}{_attrs(pairs)}"
        if not node.children and not node.comments_inside:
            self.emit(depth, start + "/>")
            return
        self.emit(depth, start + ">")
        for child in node.children:
            self.node(child, depth + 1)
        self.comments(depth + 1, node.comments_inside)
        self.emit(depth, f"</{tag}>")

    # -- models --------------------------------------------------------------------------
    def models(self, models: Iterable[NodeModel]) -> None:
        items = list(models)
        if not items:
            self.emit(1, "<TreeNodesModel/>")
            return
        self.emit(1, "<TreeNodesModel>")
        for m in items:
            self.comments(2, m.comments_before)
            tag = _MODEL_TAGS[m.kind]
            pairs = [("ID", m.id)]
            if m.editable:
                pairs.append(("editable", "true"))
            pairs.extend((a.name, a.value) for a in m.attributes)
            if not m.ports and not m.metadata:
                self.emit(2, f"<{tag}{_attrs(pairs)}/>")
                continue
            self.emit(2, f"<{tag}{_attrs(pairs)}>")
            for p in m.ports:
                port = [("name", p.name)]
                if p.type is not None:
                    port.append(("type", p.type))
                if p.default is not None:
                    port.append(("default", p.default))
                text = p.description
                if text and text != text.strip():
                    port.append(("description", text))
                    text = ""
                ptag = _PORT_TAGS[p.direction]
                if text:
                    self.emit(3, f"<{ptag}{_attrs(port)}>{_escape_text(text)}</{ptag}>")
                else:
                    self.emit(3, f"<{ptag}{_attrs(port)}/>")
            if m.metadata:
                self.emit(3, "<MetadataFields>")
                for key, value in m.metadata:
                    self.emit(4, f"<Metadata{_attrs([(key, value)])}/>")
                self.emit(3, "</MetadataFields>")
            self.emit(2, f"</{tag}>")
        self.emit(1, "</TreeNodesModel>")

    # -- costbt extension ----------------------------------------------------------------
    def costbt(self, doc: Document) -> None:
        if doc.tasks:
            self.emit(1, "<costbt:Tasks>")
            for task in doc.tasks:
                self.comments(2, task.comments_before)
                self.emit(2, f"<costbt:Task{_attrs(task_fields(task))}/>")
            self.emit(1, "</costbt:Tasks>")
        if doc.cost_model is not None:
            self.emit(1, f"<costbt:CostModel{_attrs(cost_model_fields(doc.cost_model))}/>")
        if doc.schedule is not None:
            self.schedule(doc.schedule)
        if doc.ros_settings is not None:
            self.emit(1, f"<costbt:RosInterfaces{_attrs(ros_settings_fields(doc.ros_settings))}/>")
        if doc.ros_leaves:
            self.emit(1, "<costbt:RosNodes>")
            for leaf in doc.ros_leaves:
                self.ros_leaf(leaf)
            self.emit(1, "</costbt:RosNodes>")

    def ros_leaf(self, leaf: RosLeaf) -> None:
        self.comments(2, leaf.comments_before)
        tag = f"costbt:{ros_tag_of_kind(leaf.kind)}"
        start = f"<{tag}{_attrs(ros_leaf_fields(leaf))}"
        if not leaf.ports:
            self.emit(2, start + "/>")
            return
        self.emit(2, start + ">")
        for port in leaf.ports:
            self.comments(3, port.comments_before)
            self.emit(3, f"<costbt:{ROS_ROLE_TAGS[port.role]}{_attrs(ros_port_fields(port))}/>")
        self.emit(2, f"</{tag}>")

    def schedule(self, schedule: WeightSchedule) -> None:
        default = written_default(schedule)
        if not schedule.rules and default is None:
            self.emit(1, "<costbt:WeightSchedule/>")
            return
        self.emit(1, "<costbt:WeightSchedule>")
        for rule in schedule.rules:
            self.emit(2, f"<costbt:Rule{_attrs(rule_fields(rule))}/>")
        if default is not None:
            self.emit(2, f"<costbt:Default{_attrs(rule_fields(default))}/>")
        self.emit(1, "</costbt:WeightSchedule>")


def _written(field_spans: tuple[tuple[str, object], ...], every: tuple[str, ...]) -> list[str]:
    """The fields to write: those the source wrote, in its order, or all of them."""
    names = [n for n, _ in field_spans if n in every]
    return list(dict.fromkeys(names)) if names else list(every)


def task_fields(task: Task) -> list[tuple[str, str]]:
    """The ``<costbt:Task>`` attributes of ``task`` (as text), in the source's order."""
    values: dict[str, str] = {
        "id": task.id,
        "position": ";".join(format_number(v) for v in task.position),
        "weight": format_number(task.weight),
        "duration": format_number(task.duration_nominal),
        "mean_duration": ";".join(f"{a}:{format_number(v)}" for a, v in task.duration_mean),
        "horizontal": task.horizontal if isinstance(task.horizontal, str) else format_number(task.horizontal),
        "twist": "true" if task.twist else "false",
        "lifts_per_minute": format_number(task.lifts_per_minute),
        "hours_per_day": format_number(task.hours_per_day),
        "agents": ";".join(task.agents),
        "description": task.description,
    }
    return [(n, values[n]) for n in task_field_names(task)]


def task_field_names(task: Task) -> list[str]:
    """The fields of a task to write, in the source's order (every writer writes these, in this order).

    The required ones are always written; without a source, every field but an empty ``mean_duration``.
    """
    names = _written(task.field_spans, TASK_FIELDS)
    for required in ("id", "position", "weight", "duration"):
        if required not in names:
            names.append(required)
    if not task.field_spans and not task.duration_mean:
        names.remove("mean_duration")
    return names


def cost_model_fields(model: CostModel) -> list[tuple[str, str]]:
    """The ``<costbt:CostModel>`` attributes, in the source's order."""
    values = {
        "terms": ";".join(model.terms),
        "epsilon": format_number(model.epsilon),
        "ergonomics": model.ergonomics,
        "duration_agent": model.duration_agent,
    }
    return [(n, values[n]) for n in cost_model_field_names(model)]


def cost_model_field_names(model: CostModel) -> list[str]:
    """The fields of the cost model to write: those the source wrote, in its order, or all of them."""
    return _written(model.field_spans, COST_MODEL_FIELDS)


def written_default(schedule: WeightSchedule) -> WeightRule | None:
    """The schedule's default rule to write, or None for the one a reader makes when the source has none."""
    return None if is_implicit_default(schedule.default) else schedule.default


def rule_field_names(rule: WeightRule) -> list[str]:
    """The fields of a rule to write, in the source's order (every writer writes these, in this order).

    When the source wrote no field (or there is no source), the name when it has one and the weights
    that are set; ``when`` is written exactly when the rule has a condition.
    """
    weights = rule.weights.as_dict()
    names = [n for n, _ in rule.field_spans if n in _RULE_FIELDS]
    if not names:
        names = [n for n in _RULE_FIELDS if (rule.name if n == "name" else n == "when" or weights[n] != 0.0)]
    if rule.when is None and "when" in names:
        names.remove("when")
    if rule.when is not None and "when" not in names:
        names.insert(0, "when")
    return list(dict.fromkeys(names))


def rule_fields(rule: WeightRule) -> list[tuple[str, str]]:
    """The ``<costbt:Rule>``/``<costbt:Default>`` attributes, in the source's order."""
    values = {"name": rule.name, "when": rule.when or ""}
    values.update({k: format_number(v) for k, v in rule.weights.as_dict().items()})
    return [(n, values[n]) for n in rule_field_names(rule)]


def is_implicit_default(rule: WeightRule) -> bool:
    """True for the default rule a reader makes when the schedule has none."""
    return rule.when is None and not rule.field_spans and rule.name == "default" and rule.weights == Weights()


def has_ros(doc: Document) -> bool:
    """True when ``doc`` declares ROS leaves or interface settings."""
    return bool(doc.ros_leaves) or doc.ros_settings is not None


def ros_leaf_fields(leaf: RosLeaf) -> list[tuple[str, str]]:
    """A leaf's XML attributes: ``ID``, the name attribute, ``type``, ``description``, then the options."""
    pairs = [("ID", leaf.id), (leaf.name_port, leaf.ros_name), ("type", leaf.type)]
    if leaf.description or any(n == "description" for n, _ in leaf.field_spans):
        pairs.append(("description", leaf.description))
    pairs.extend(leaf.options)
    return pairs


def ros_port_fields(port: RosPortMap) -> list[tuple[str, str]]:
    """A port mapping's XML attributes: ``port``, ``field`` and, when set, ``default``."""
    pairs = [("port", port.port), ("field", port.field)]
    if port.default is not None:
        pairs.append(("default", port.default))
    return pairs


def ros_settings_fields(settings: RosSettings) -> list[tuple[str, str]]:
    """``<costbt:RosInterfaces>`` attributes: ``path`` (``;``-separated) and ``distro``, when set."""
    pairs: list[tuple[str, str]] = []
    if settings.interfaces or any(n == "path" for n, _ in settings.field_spans):
        pairs.append(("path", ";".join(settings.interfaces)))
    if settings.distro is not None:
        pairs.append(("distro", settings.distro))
    return pairs


def as_v4_xml(doc: Document) -> Document:
    """``doc`` as a command writes it to an XML file: ``BTCPP_format="4"`` unless it is a v3 XML file.

    YAML and DSL documents are always v4 (their front ends have no v3 mode), so one that does not
    say ``BTCPP_format`` gets ``4``: without it, BT.CPP, Groot2 and costbt would read the XML as v3.
    An XML file without the attribute is v3 and stays so (the XML front end warns, XML007).
    """
    if doc.format_version is None and doc.source_syntax != "xml":
        return replace(doc, format_version="4")
    return doc


def write_xml(doc: Document) -> str:
    """Write ``doc`` as BehaviorTree.CPP v4 XML (included documents are not written, only referenced).

    Args:
        doc: the document, from any front end.

    Returns:
        The XML text, UTF-8 declared, ending with a newline.
    """
    return _Writer().document(doc)


def write_models_element(models: Iterable[NodeModel], depth: int = 1) -> list[str]:
    """The lines of a ``<TreeNodesModel>`` holding ``models`` at ``depth`` levels, as :func:`write_xml` writes it."""
    writer = _Writer()
    writer.models(models)
    return [_INDENT * (depth - 1) + line for line in writer.lines]
