"""costbt's XML extension elements under ``<root>``: tasks, the cost model, weight schedules, ROS leaves.

They live in the namespace ``https://costbt.dev/xml/1`` (prefix ``costbt:``); BehaviorTree.CPP and
Groot2 ignore unknown children of ``<root>``, so the same file still loads there::

    <root BTCPP_format="4" main_tree_to_execute="Cell" xmlns:costbt="https://costbt.dev/xml/1">
      <costbt:Tasks>
        <costbt:Task id="gear1" position="0.60;0.20;0.90" weight="1.2" duration="12"
                     mean_duration="robot:14;human:10" horizontal="close" twist="false"
                     lifts_per_minute="1" hours_per_day="1" agents="robot;human"/>
      </costbt:Tasks>
      <costbt:CostModel terms="H;R;E;T" epsilon="0.001" ergonomics="wisha" duration_agent="robot"/>
      <costbt:WeightSchedule>
        <costbt:Rule name="worker in the cell" when="human_present" eta="0.51" rho="0.49" xi="0.6" upsilon="0"/>
        <costbt:Default eta="0" rho="1" xi="0" upsilon="0"/>
      </costbt:WeightSchedule>
      <costbt:RosInterfaces path="interfaces" distro="jazzy"/>
      <costbt:RosNodes>
        <costbt:Action ID="NavigateToPose" action_name="navigate_to_pose"
                       type="nav2_msgs/action/NavigateToPose" result_timeout="120">
          <costbt:Input port="x" field="pose.pose.position.x"/>
          <costbt:Output port="error_code" field="error_code"/>
          <costbt:Feedback port="left" field="distance_remaining"/>
        </costbt:Action>
      </costbt:RosNodes>
    </root>

A ROS leaf's element is its kind (``Action``, ``Service``, ``Publisher``, ``Subscriber``; another name
is kept as a kind the validator reports); ``ID``, the kind's name attribute (``action_name``,
``service_name``, ``topic_name``) and ``type`` are required, every attribute but ``description`` is an
option, kept as raw text in source order (``docs/ros2-leaves.md``; checked by
:mod:`costbt_dsl.validate.ros`). Lists use ``;`` as BT.CPP writes them. This module only turns text
into the IR, locating every value it cannot read (``TASK0xx``); ranges, units and the paper's weight
constraints are checked by :mod:`costbt_dsl.cost.check`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from lxml import etree

from costbt_dsl.diagnostics import Diagnostic, SourceSpan, error, warning
from costbt_dsl.frontends.task_fields import COST_MODEL_FIELDS, TASK_FIELDS, WEIGHT_FIELDS
from costbt_dsl.ir.document import Attribute
from costbt_dsl.ir.ros import NAME_KEYS, RosLeaf, RosPortMap, RosRole, RosSettings
from costbt_dsl.ir.tasks import CostModel, Task, WeightRule, Weights, WeightSchedule

COSTBT_NS = "https://costbt.dev/xml/1"

CODES: dict[str, str] = {
    "TASK001": "a number, list or flag in a costbt element cannot be read",
    "TASK002": "a costbt element is unknown, repeated or misplaced",
    "TASK003": "a required attribute of a costbt element is missing",
    "TASK004": "an attribute of a costbt element is unknown",
}


_TASK_ATTRS = frozenset(TASK_FIELDS)
_MODEL_ATTRS = frozenset(COST_MODEL_FIELDS)
_WEIGHT_ATTRS = frozenset(WEIGHT_FIELDS)


@dataclass
class CostbtPart:
    """What the extension elements of one document say."""

    tasks: list[Task] = field(default_factory=list)
    cost_model: CostModel | None = None
    schedule: WeightSchedule | None = None
    ros_leaves: list[RosLeaf] = field(default_factory=list)
    ros_settings: RosSettings | None = None


#: The element of each ROS leaf kind in ``<costbt:RosNodes>``, and of each port role in a leaf.
ROS_KIND_TAGS: dict[str, str] = {
    "action": "Action",
    "service": "Service",
    "publisher": "Publisher",
    "subscriber": "Subscriber",
}
ROS_ROLE_TAGS: dict[str, str] = {"input": "Input", "output": "Output", "feedback": "Feedback"}
_ROLE_OF_TAG: dict[str, RosRole] = {"Input": "input", "Output": "output", "Feedback": "feedback"}
_PORT_ATTRS = frozenset({"port", "field", "default"})
_SETTINGS_ATTRS = frozenset({"path", "distro"})
_NAME_ATTRS = ("action_name", "service_name", "topic_name")


def ros_kind_of_tag(local: str) -> str:
    """The leaf kind an element name in ``<costbt:RosNodes>`` stands for (``Action`` → ``action``)."""
    return local[:1].lower() + local[1:]


def ros_tag_of_kind(kind: str) -> str:
    """The element name of a leaf kind (``action`` → ``Action``), also for a kind that is not one."""
    return ROS_KIND_TAGS.get(kind, kind[:1].upper() + kind[1:])


class _Reader:
    def __init__(
        self,
        span_of: Callable[[etree._Element], SourceSpan],
        attributes_of: Callable[[etree._Element], list[Attribute]],
        report: Callable[[Diagnostic], None],
    ) -> None:
        self.span_of = span_of
        self.attributes_of = attributes_of
        self.report = report

    # -- values --------------------------------------------------------------------------
    def number(self, a: Attribute, what: str) -> float | None:
        try:
            v = float(a.value.strip())
        except ValueError:
            v = math.nan
        if not math.isfinite(v):
            self.report(error("TASK001", f"{what} '{a.value}' is not a number", a.span))
            return None
        return v

    def flag(self, a: Attribute) -> bool | None:
        t = a.value.strip()
        if t in ("true", "True", "TRUE", "1"):
            return True
        if t in ("false", "False", "FALSE", "0"):
            return False
        self.report(error("TASK001", f"{a.name} '{a.value}' is not true or false", a.span))
        return None

    def items(self, a: Attribute) -> list[str]:
        return [p.strip() for p in a.value.split(";") if p.strip()]

    def attrs(self, el: etree._Element, allowed: frozenset[str], what: str) -> dict[str, Attribute]:
        out: dict[str, Attribute] = {}
        for a in self.attributes_of(el):
            if a.name not in allowed:
                known = ", ".join(sorted(allowed))
                self.report(error("TASK004", f"{what} has no attribute '{a.name}' (known: {known})", a.span))
                continue
            out[a.name] = a
        return out

    def children(self, el: etree._Element) -> Iterable[etree._Element]:
        for child in el:
            if isinstance(child.tag, str):
                yield child

    # -- elements ------------------------------------------------------------------------
    def task(self, el: etree._Element, comments_before: tuple[str, ...] = ()) -> Task | None:
        """The task of one ``<costbt:Task>`` with the comments before it, or None after reporting."""
        span = self.span_of(el)
        a = self.attrs(el, _TASK_ATTRS, "<costbt:Task>")
        missing = [k for k in ("id", "position", "weight", "duration") if k not in a]
        for k in missing:
            self.report(error("TASK003", f"<costbt:Task> needs a '{k}' attribute", span))
        if missing:
            return None
        position = self.position(a["position"])
        weight = self.number(a["weight"], "weight (kg)")
        duration = self.number(a["duration"], "duration (s)")
        means: list[tuple[str, float]] = []
        if "mean_duration" in a:
            md = a["mean_duration"]
            for part in self.items(md):
                agent, colon, value = part.rpartition(":")
                fake = Attribute(md.name, value, md.span)
                v = self.number(fake, "mean_duration (s)")
                if v is not None:
                    means.append((agent.strip() if colon else "robot", v))
        horizontal: str | float = "close"
        if "horizontal" in a:
            h = a["horizontal"].value.strip()
            try:
                horizontal = float(h)
            except ValueError:
                horizontal = h
            if isinstance(horizontal, float) and not math.isfinite(horizontal):
                msg = f"horizontal '{a['horizontal'].value}' is not a finite distance (metres)"
                self.report(error("TASK001", msg, a["horizontal"].span))
                return None
        kw: dict[str, object] = {}
        for key in ("lifts_per_minute", "hours_per_day"):
            if key in a:
                v = self.number(a[key], key)
                if v is not None:
                    kw[key] = v
        if "twist" in a:
            t = self.flag(a["twist"])
            if t is not None:
                kw["twist"] = t
        if "agents" in a:
            kw["agents"] = tuple(self.items(a["agents"]))
        if "description" in a:
            kw["description"] = a["description"].value
        if position is None or weight is None or duration is None:
            return None
        spans = tuple((k, v.span) for k, v in a.items())
        return Task(
            id=a["id"].value.strip(),
            position=position,
            weight=weight,
            duration_nominal=duration,
            duration_mean=tuple(means),
            horizontal=horizontal,
            span=span,
            field_spans=spans,
            comments_before=comments_before,
            **kw,  # type: ignore[arg-type]
        )

    def position(self, a: Attribute) -> tuple[float, float, float] | None:
        parts = self.items(a) if ";" in a.value else a.value.replace(",", " ").split()
        if len(parts) != 3:
            self.report(error("TASK001", f"position '{a.value}' must be three numbers 'x;y;z' (metres)", a.span))
            return None
        values = [self.number(Attribute(a.name, p, a.span), "position") for p in parts]
        if any(v is None for v in values):
            return None
        return (values[0], values[1], values[2])  # type: ignore[return-value]

    def cost_model(self, el: etree._Element) -> CostModel:
        a = self.attrs(el, _MODEL_ATTRS, "<costbt:CostModel>")
        kw: dict[str, object] = {}
        if "terms" in a:
            kw["terms"] = tuple(self.items(a["terms"]))
        if "epsilon" in a:
            v = self.number(a["epsilon"], "epsilon")
            if v is not None:
                kw["epsilon"] = v
        for key in ("ergonomics", "duration_agent"):
            if key in a:
                kw[key] = a[key].value.strip()
        return CostModel(span=self.span_of(el), field_spans=tuple((k, v.span) for k, v in a.items()), **kw)  # type: ignore[arg-type]

    def rule(self, el: etree._Element, is_default: bool) -> WeightRule:
        allowed = _WEIGHT_ATTRS | ({"name"} if is_default else {"name", "when"})
        what = "<costbt:Default>" if is_default else "<costbt:Rule>"
        a = self.attrs(el, allowed, what)
        values = {k: 0.0 for k in _WEIGHT_ATTRS}
        for k in _WEIGHT_ATTRS:
            if k in a:
                v = self.number(a[k], k)
                if v is not None:
                    values[k] = v
        when = None
        when_span = None
        if not is_default:
            if "when" not in a:
                self.report(error("TASK003", "<costbt:Rule> needs a 'when' condition (a script)", self.span_of(el)))
            else:
                when, when_span = a["when"].value, a["when"].span
        return WeightRule(
            when=when,
            weights=Weights(**values),
            name=a["name"].value if "name" in a else "",
            span=self.span_of(el),
            when_span=when_span,
            field_spans=tuple((k, v.span) for k, v in a.items()),
        )

    def schedule(self, el: etree._Element) -> WeightSchedule:
        rules: list[WeightRule] = []
        default: WeightRule | None = None
        for child in self.children(el):
            local = etree.QName(child).localname
            if etree.QName(child).namespace != COSTBT_NS or local not in ("Rule", "Default"):
                self.report(
                    error(
                        "TASK002",
                        f"<{local}> cannot appear in <costbt:WeightSchedule> (use Rule, Default)",
                        self.span_of(child),
                    )
                )
            elif local == "Rule":
                if default is not None:
                    self.report(
                        warning(
                            "TASK002", "a rule after <costbt:Default> is never reached; move it up", self.span_of(child)
                        )
                    )
                rules.append(self.rule(child, False))
            elif default is not None:
                self.report(error("TASK002", "only one <costbt:Default> per schedule", self.span_of(child)))
            else:
                default = self.rule(child, True)
        if default is None:
            default = WeightRule(None, Weights(), "default", self.span_of(el))
        return WeightSchedule(tuple(rules), default, self.span_of(el))

    # -- ROS leaves ----------------------------------------------------------------------
    def ros_settings(self, el: etree._Element) -> RosSettings:
        a = self.attrs(el, _SETTINGS_ATTRS, "<costbt:RosInterfaces>")
        spans = tuple((k, a[k].span) for k in ("path", "distro") if k in a)
        paths = tuple(self.items(a["path"])) if "path" in a else ()
        distro = a["distro"].value if "distro" in a else None
        return RosSettings(paths, distro, self.span_of(el), spans)

    def ros_leaf(self, el: etree._Element, comments_before: tuple[str, ...]) -> RosLeaf | None:
        """The leaf of one ``<costbt:Action>`` (…) element, or None after reporting."""
        local = etree.QName(el).localname
        kind = ros_kind_of_tag(local)
        what = f"<costbt:{local}>"
        span = self.span_of(el)
        name_key = NAME_KEYS.get(kind)
        by_name: dict[str, Attribute] = {}
        options: list[tuple[str, str]] = []
        option_spans: list[tuple[str, SourceSpan]] = []
        for a in self.attributes_of(el):
            fixed = a.name in ("ID", "type", "description") or a.name == name_key
            if name_key is None and a.name in _NAME_ATTRS and not any(n in by_name for n in _NAME_ATTRS):
                fixed = True  # an unknown kind: the first *_name is its name (the validator reports the kind)
            if fixed:
                by_name[a.name] = a
            else:
                options.append((a.name, a.value))
                option_spans.append((a.name, a.span))
        if name_key is not None:
            name_attr = by_name.get(name_key)
        else:
            name_attr = next((by_name[n] for n in _NAME_ATTRS if n in by_name), None)
        missing = [k for k in ("ID", "type") if k not in by_name]
        if name_attr is None:
            missing.insert(1, name_key or "action_name")
        for k in missing:
            self.report(error("TASK003", f"{what} needs a '{k}' attribute", span))
        if missing or name_attr is None:
            return None
        ports: list[RosPortMap] = []
        pending: list[str] = []
        for child in el:
            if isinstance(child, etree._Comment):
                pending.append(child.text or "")
                continue
            if not isinstance(child.tag, str):
                continue
            cq = etree.QName(child)
            if cq.namespace != COSTBT_NS or cq.localname not in _ROLE_OF_TAG:
                msg = f"<{cq.localname}> cannot appear in {what} (use Input, Output, Feedback)"
                self.report(error("TASK002", msg, self.span_of(child)))
                continue
            port = self.ros_port(child, _ROLE_OF_TAG[cq.localname], tuple(pending))
            pending = []
            if port is not None:
                ports.append(port)
        spans = [("id", by_name["ID"].span), ("ros_name", name_attr.span), ("type", by_name["type"].span)]
        if "description" in by_name:
            spans.append(("description", by_name["description"].span))
        return RosLeaf(
            id=by_name["ID"].value,
            kind=kind,  # type: ignore[arg-type]  # the validator reports a kind that is not one
            ros_name=name_attr.value,
            type=by_name["type"].value,
            ports=tuple(ports),
            options=tuple(options),
            description=by_name["description"].value if "description" in by_name else "",
            span=span,
            field_spans=tuple(spans + option_spans),
            comments_before=comments_before,
        )

    def ros_port(self, el: etree._Element, role: RosRole, comments_before: tuple[str, ...]) -> RosPortMap | None:
        what = f"<costbt:{ROS_ROLE_TAGS[role]}>"
        a = self.attrs(el, _PORT_ATTRS, what)
        missing = [k for k in ("port", "field") if k not in a]
        for k in missing:
            self.report(error("TASK003", f"{what} needs a '{k}' attribute", self.span_of(el)))
        if missing:
            return None
        return RosPortMap(
            port=a["port"].value,
            field=a["field"].value,
            role=role,
            default=a["default"].value if "default" in a else None,
            span=self.span_of(el),
            field_spans=tuple((k, a[k].span) for k in ("port", "field", "default") if k in a),
            comments_before=comments_before,
        )

    def ros_nodes(self, el: etree._Element, part: CostbtPart) -> None:
        pending: list[str] = []
        for child in el:
            if isinstance(child, etree._Comment):
                pending.append(child.text or "")
                continue
            if not isinstance(child.tag, str):
                continue
            cq = etree.QName(child)
            if cq.namespace != COSTBT_NS:
                msg = (
                    f"<{cq.localname}> cannot appear in <costbt:RosNodes> (use Action, Service, Publisher, Subscriber)"
                )
                self.report(error("TASK002", msg, self.span_of(child)))
                continue
            leaf = self.ros_leaf(child, tuple(pending))
            pending = []
            if leaf is not None:
                part.ros_leaves.append(leaf)


def read_costbt(
    elements: Iterable[etree._Element],
    span_of: Callable[[etree._Element], SourceSpan],
    attributes_of: Callable[[etree._Element], list[Attribute]],
    report: Callable[[Diagnostic], None],
) -> CostbtPart:
    """Read the ``costbt:`` children of ``<root>`` (other namespaces are ignored)."""
    r = _Reader(span_of, attributes_of, report)
    part = CostbtPart()
    for el in elements:
        q = etree.QName(el)
        if q.namespace != COSTBT_NS:
            continue
        if q.localname == "Tasks":
            comments: list[str] = []
            for child in el:
                if isinstance(child, etree._Comment):
                    comments.append(child.text or "")
                    continue
                if not isinstance(child.tag, str):
                    continue
                cq = etree.QName(child)
                if cq.namespace != COSTBT_NS or cq.localname != "Task":
                    report(
                        error("TASK002", f"<{cq.localname}> cannot appear in <costbt:Tasks> (use Task)", span_of(child))
                    )
                    continue
                t = r.task(child, tuple(comments))
                comments = []
                if t is not None:
                    part.tasks.append(t)
        elif q.localname == "CostModel":
            if part.cost_model is not None:
                report(error("TASK002", "only one <costbt:CostModel> per file", span_of(el)))
            else:
                part.cost_model = r.cost_model(el)
        elif q.localname == "WeightSchedule":
            if part.schedule is not None:
                report(error("TASK002", "only one <costbt:WeightSchedule> per file", span_of(el)))
            else:
                part.schedule = r.schedule(el)
        elif q.localname == "RosInterfaces":
            if part.ros_settings is not None:
                report(error("TASK002", "only one <costbt:RosInterfaces> per file", span_of(el)))
            else:
                part.ros_settings = r.ros_settings(el)
        elif q.localname == "RosNodes":
            r.ros_nodes(el, part)
        else:
            report(
                error(
                    "TASK002",
                    f"<costbt:{q.localname}> is not a costbt element "
                    "(use Tasks, CostModel, WeightSchedule, RosInterfaces, RosNodes)",
                    span_of(el),
                )
            )
    return part
