"""The XSD of costbt's XML extension elements (namespace ``https://costbt.dev/xml/1``), from the IR's rules.

XSD 1.0 takes one schema document per target namespace, so the extension elements (``<costbt:Tasks>``,
``<costbt:CostModel>``, ``<costbt:WeightSchedule>``, ``<costbt:RosInterfaces>``, ``<costbt:RosNodes>``,
read by :mod:`costbt_dsl.frontends.xml_costbt`)
have their own schema, which the BT.CPP schema (:mod:`costbt_dsl.schema.xsd`) imports. Values are
checked as the front end and :mod:`costbt_dsl.cost.check` read them: numbers, ``;``-separated lists,
flags, the known agents, cost terms, horizontal categories and ergonomics methods; for declared ROS
leaves, each kind's attributes and options, the interface type's form, QoS profiles, distributions,
seconds and field paths (the ROS name rules and the rest are :mod:`costbt_dsl.validate.ros`'s).
"""

from __future__ import annotations

from lxml import etree

from costbt_dsl.frontends.xml_costbt import COSTBT_NS, ROS_KIND_TAGS, ROS_ROLE_TAGS
from costbt_dsl.ir.ros import DISTROS, NAME_KEYS, NUMBER_OPTIONS, QOS_PROFILES, ROS_OPTIONS
from costbt_dsl.ir.tasks import AGENTS, ERGONOMICS_METHODS, HORIZONTAL_CATEGORIES, TERMS, WEIGHT_NAMES

__all__ = ["COSTBT_XSD_FILE", "XS_NS", "costbt_xsd", "document", "schema_element", "xs"]

XS_NS = "http://www.w3.org/2001/XMLSchema"
#: The extension schema's file name, next to the BT.CPP schema that imports it.
COSTBT_XSD_FILE = "costbt-xml-1.xsd"

#: A number as Python's float() reads it (XSD regular expressions are anchored).
_NUMBER = r"[+\-]?(\d+(\.\d*)?|\.\d+)([eE][+\-]?\d+)?"
_TRUE_FALSE = ("true", "True", "TRUE", "1", "false", "False", "FALSE", "0")


def xs(parent: etree._Element, tag: str, **attributes: str) -> etree._Element:
    """An ``xs:`` child of ``parent``; attributes sorted (``type_`` is ``type``) for stable output."""
    attrs = {k.rstrip("_"): v for k, v in sorted(attributes.items())}
    return etree.SubElement(parent, f"{{{XS_NS}}}{tag}", attrs)


def schema_element(prefixes: dict[str, str], **attributes: str) -> etree._Element:
    """An ``xs:schema`` element declaring ``xs`` and the namespace ``prefixes``."""
    return etree.Element(f"{{{XS_NS}}}schema", dict(sorted(attributes.items())), nsmap={"xs": XS_NS, **prefixes})


def document(parent: etree._Element, text: str) -> None:
    """An ``xs:annotation/xs:documentation`` with ``text``."""
    if text:
        xs(xs(parent, "annotation"), "documentation").text = text


def _alternatives(values: tuple[str, ...]) -> str:
    return "(" + "|".join(values) + ")"


def _list_pattern(item: str) -> str:
    """``a;b;c`` lists as the front end splits them: items stripped, empty items skipped."""
    return rf"(\s*{item}\s*;)*(\s*{item}\s*)?"


def _simple_types(schema: etree._Element) -> None:
    def restricted(name: str, base: str, doc: str, **facets: str) -> etree._Element:
        st = xs(schema, "simpleType", name=name)
        document(st, doc)
        r = xs(st, "restriction", base=base)
        for facet, value in facets.items():
            xs(r, facet, value=value)
        return r

    restricted("number", "xs:token", "a finite number", pattern=_NUMBER)
    restricted("nonNegative", "xs:double", "a number >= 0", minInclusive="0", maxExclusive="INF")
    restricted("positive", "xs:double", "a number > 0", minExclusive="0", maxExclusive="INF")
    restricted("weight", "xs:double", "a cost weight, in [0, 1e6]", minInclusive="0", maxInclusive="1000000")
    restricted("epsilon", "xs:double", "metres, in [1e-9, 1e6]", minInclusive="1e-9", maxInclusive="1000000")
    restricted("kilograms", "xs:double", "a weight in kg, in [0, 1000)", minInclusive="0", maxExclusive="1000")
    restricted("hours", "xs:double", "hours per day, in [0, 24]", minInclusive="0", maxInclusive="24")
    sep = r"(\s*[;,]\s*|\s+)"
    restricted(
        "position", "xs:token", "three numbers x;y;z in metres", pattern=f"{_NUMBER}{sep}{_NUMBER}{sep}{_NUMBER}"
    )
    flag = restricted("flag", "xs:token", "true or false")
    for v in _TRUE_FALSE:
        xs(flag, "enumeration", value=v)
    agent = _alternatives(AGENTS)
    restricted("agents", "xs:string", f"';'-separated agents ({', '.join(AGENTS)})", pattern=_list_pattern(agent))
    means = _list_pattern(rf"({agent}\s*:\s*)?{_NUMBER}")
    restricted("meanDurations", "xs:string", "agent:seconds pairs, ';'-separated", pattern=means)
    terms = _list_pattern(_alternatives(TERMS))
    restricted("terms", "xs:string", f"';'-separated cost terms ({', '.join(TERMS)})", pattern=terms)
    for name, values, doc in (
        ("agent", AGENTS, "an agent"),
        ("ergonomics", ERGONOMICS_METHODS, "the ergonomics method"),
        ("horizontalCategory", HORIZONTAL_CATEGORIES, "a horizontal distance category"),
    ):
        r = restricted(name, "xs:token", doc)
        for v in values:
            xs(r, "enumeration", value=v)
    st = xs(schema, "simpleType", name="horizontal")
    document(st, f"the hands' horizontal distance: {', '.join(HORIZONTAL_CATEGORIES)}, or metres")
    xs(st, "union", memberTypes="costbt:horizontalCategory costbt:nonNegative")


_FIELD_SEGMENT = r"[A-Za-z][A-Za-z0-9_]*(\[[0-9]+\])?"
_TYPE_FOLDERS = {"action": "action", "service": "srv", "publisher": "msg", "subscriber": "msg"}
_ROS_ROLES = {
    "action": ("input", "output", "feedback"),
    "service": ("input", "output"),
    "publisher": ("input",),
    "subscriber": ("output",),
}


def _ros_types(schema: etree._Element) -> None:
    def restricted(name: str, base: str, doc: str, **facets: str) -> etree._Element:
        st = xs(schema, "simpleType", name=name)
        document(st, doc)
        r = xs(st, "restriction", base=base)
        for facet, value in facets.items():
            xs(r, facet, value=value)
        return r

    restricted("seconds", "xs:double", "seconds, at least 0", minInclusive="0", maxExclusive="INF")
    path = rf"{_FIELD_SEGMENT}(\.{_FIELD_SEGMENT})*"
    restricted("fieldPath", "xs:string", "a dotted field path (pose.pose.position.x, poses[0].header)", pattern=path)
    restricted("rosName", "xs:string", "an action, service or topic name (ROS 2 name rules)", minLength="1")
    for name, values, doc in (("qos", QOS_PROFILES, "a QoS profile"), ("distro", DISTROS, "a ROS distribution")):
        r = restricted(name, "xs:token", doc)
        for v in values:
            xs(r, "enumeration", value=v)
    for kind, folder in _TYPE_FOLDERS.items():
        pattern = f"[a-z][a-z0-9_]*/({folder}/)?[A-Z][A-Za-z0-9]*"
        restricted(f"{kind}Type", "xs:string", f"an interface type: pkg/{folder}/Name or pkg/Name", pattern=pattern)


def _ros_port(schema: etree._Element, role: str) -> None:
    el = xs(schema, "element", name=ROS_ROLE_TAGS[role])
    document(
        el,
        {
            "input": "an input port and the goal, request or message field it sets",
            "output": "an output port and the result, response or received-message field it gets",
            "feedback": "an output port and the action feedback field it gets",
        }[role],
    )
    ct = xs(el, "complexType")
    _attribute(ct, "port", "xs:string", "the port name trees use", required=True)
    _attribute(ct, "field", "costbt:fieldPath", "the field's dotted path", required=True)
    if role == "input":
        _attribute(ct, "default", "xs:string", "the value when the tree does not set the port")


def _ros_leaf(schema: etree._Element, kind: str) -> None:
    el = xs(schema, "element", name=ROS_KIND_TAGS[kind])
    document(el, f"a declared ROS {kind} leaf: a node type with no code")
    ct = xs(el, "complexType")
    choice = xs(xs(ct, "sequence"), "choice", minOccurs="0", maxOccurs="unbounded")
    for role in _ROS_ROLES[kind]:
        xs(choice, "element", ref=f"costbt:{ROS_ROLE_TAGS[role]}")
    _attribute(ct, "ID", "xs:string", "the node ID trees use", required=True)
    _attribute(ct, NAME_KEYS[kind], "costbt:rosName", f"the {kind}'s ROS name", required=True)
    _attribute(ct, "type", f"costbt:{kind}Type", "the interface type", required=True)
    _attribute(ct, "description", "xs:string", "what the leaf does")
    for option, doc in ROS_OPTIONS[kind].items():
        type_ = (
            "costbt:seconds" if option in NUMBER_OPTIONS else "costbt:qos" if option == "qos" else "costbt:fieldPath"
        )
        _attribute(ct, option, type_, doc)


def _ros(schema: etree._Element) -> None:
    _ros_types(schema)
    settings = xs(schema, "element", name="RosInterfaces")
    document(settings, "where the document's ROS interface packages are, and which distribution")
    ct = xs(settings, "complexType")
    _attribute(ct, "path", "xs:string", "';'-separated folders of interface packages, relative to this file")
    _attribute(ct, "distro", "costbt:distro", "whose standard interface types (humble or jazzy)")
    for role in ROS_ROLE_TAGS:
        _ros_port(schema, role)
    for kind in ROS_KIND_TAGS:
        _ros_leaf(schema, kind)
    nodes = xs(schema, "element", name="RosNodes")
    document(nodes, "the ROS leaves declared in the document")
    choice = xs(xs(xs(nodes, "complexType"), "sequence"), "choice", minOccurs="0", maxOccurs="unbounded")
    for tag in ROS_KIND_TAGS.values():
        xs(choice, "element", ref=f"costbt:{tag}")


def _attribute(parent: etree._Element, name: str, type_: str, doc: str, required: bool = False) -> None:
    a = xs(parent, "attribute", name=name, type=type_, **({"use": "required"} if required else {}))
    document(a, doc)


def _task(schema: etree._Element) -> None:
    el = xs(schema, "element", name="Task")
    document(el, "a task of the paper's cost model")
    ct = xs(el, "complexType")
    for name, type_, doc, required in (
        ("id", "xs:token", "the task id (used in SequenceCosts tasks)", True),
        ("position", "costbt:position", "the object's position x;y;z, metres", True),
        ("weight", "costbt:kilograms", "the object's weight, kg", True),
        ("duration", "costbt:positive", "τ_des, the nominal duration, s", True),
        ("mean_duration", "costbt:meanDurations", "τ̄ per agent, s ('robot:24;human:15')", False),
        ("horizontal", "costbt:horizontal", "the hands' horizontal distance", False),
        ("twist", "costbt:flag", "whether the lift twists the trunk", False),
        ("lifts_per_minute", "costbt:nonNegative", "lifts per minute", False),
        ("hours_per_day", "costbt:hours", "hours per day", False),
        ("agents", "costbt:agents", "who may do the task", False),
        ("description", "xs:string", "what the task is", False),
    ):
        _attribute(ct, name, type_, doc, required)


def _weights(ct: etree._Element) -> None:
    _attribute(ct, "name", "xs:string", "the rule's name")
    for w in WEIGHT_NAMES:
        _attribute(ct, w, "costbt:weight", f"the weight {w}")


def costbt_xsd() -> etree._Element:
    """The extension schema as an ``xs:schema`` element."""
    schema = schema_element({"costbt": COSTBT_NS}, targetNamespace=COSTBT_NS, elementFormDefault="qualified")
    document(schema, "costbt's extension elements under <root> (https://costbt.dev/xml/1). Generated by costbt.")
    _simple_types(schema)
    _task(schema)
    tasks = xs(schema, "element", name="Tasks")
    document(tasks, "the tasks of the paper's cost model")
    xs(xs(xs(tasks, "complexType"), "sequence"), "element", ref="costbt:Task", minOccurs="0", maxOccurs="unbounded")
    model = xs(schema, "element", name="CostModel")
    document(model, "which cost terms, ε and ergonomics method")
    ct = xs(model, "complexType")
    _attribute(ct, "terms", "costbt:terms", "which cost terms C_i sums")
    _attribute(ct, "epsilon", "costbt:epsilon", "ε, the smallest cost")
    _attribute(ct, "ergonomics", "costbt:ergonomics", "the ergonomics method")
    _attribute(ct, "duration_agent", "costbt:agent", "whose mean duration T uses")
    sched = xs(schema, "element", name="WeightSchedule")
    document(sched, "the weight schedule: rules (first match wins), then the default")
    seq = xs(xs(sched, "complexType"), "sequence")
    rule = xs(seq, "element", name="Rule", minOccurs="0", maxOccurs="unbounded")
    ct = xs(rule, "complexType")
    _attribute(ct, "when", "xs:string", "the condition (a script over the blackboard)", required=True)
    _weights(ct)
    default = xs(seq, "element", name="Default", minOccurs="0")
    _weights(xs(default, "complexType"))
    _ros(schema)
    return schema
