"""ROS leaves declared in a document, with no Python: node classes built from ``RosLeaf`` declarations.

Each ``RosLeaf`` (``document.ros_leaf_list()``) becomes a subclass of the matching base class of
:mod:`~costbt_backends.ros2.ros_nodes` (``action`` → ``RosActionNode``, ``service`` →
``RosServiceNode``, ``publisher`` → ``RosTopicPubNode``, ``subscriber`` → ``RosTopicSubNode``) whose
hooks follow the mappings:

* ``input`` mappings set goal / request / message fields by dotted path from the port's value,
  converted to the field's type (:func:`~costbt_backends.ros2.fields.convert`); an unset port keeps
  the mapping's ``default``, else the port is required;
* ``output`` mappings write result / response / received-message fields to output ports when the
  result, the response or a message comes; ``feedback`` mappings write action feedback fields on
  each feedback message;
* ``success_field`` (a bool field of the result, the response or the message) must be true for
  SUCCESS; an action whose goal is aborted or canceled fails whatever its result says.

Options (``ROS_OPTIONS``) come from the leaf's raw text: ``server_timeout``, ``accept_timeout``,
``result_timeout``, ``cancel_timeout``, ``timeout``, ``qos``, ``max_age``.

:func:`check_types` checks declarations against the interface types before anything runs (the
core's validator calls it): ``ROS2xx`` diagnostics of :data:`CODES`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar

from costbt_backends.ros2 import fields as fx
from costbt_backends.ros2.action_common import GoalStatus
from costbt_backends.ros2.ros_nodes import RosActionNode, RosServiceNode, RosTopicPubNode, RosTopicSubNode
from costbt_dsl import InputPort, NodeStatus, OutputPort
from costbt_dsl.api.ports import NO_DEFAULT
from costbt_dsl.diagnostics import Diagnostic, DiagnosticError, SourceSpan, error

if TYPE_CHECKING:
    from costbt_backends.ros2.interfaces import RosTypes
    from costbt_dsl.api.factory import Factory
    from costbt_dsl.ir.catalogue import PortSpec
    from costbt_dsl.ir.ros import RosLeaf, RosPortMap, RosSettings

__all__ = ["CODES", "check_types", "declared_class", "declared_classes", "section_type", "types_for", "with_declared"]

CODES: dict[str, str] = {
    "ROS201": "a declared ROS leaf's interface type is unknown, or not an action/service/message as its kind needs",
    "ROS202": "a mapped field (or success_field) does not exist in its section; the message lists the fields there",
    "ROS203": "a mapped input field is not a base type, an array of one or a whole message, which port values set",
    "ROS204": "a mapping's default does not convert to the field's type",
    "ROS205": "success_field is not a bool field",
    "ROS206": "the interface folders of the document cannot be read",
}

#: Defaults of the numeric options (s).
_NUMBERS: dict[str, float] = {
    "server_timeout": 5.0,
    "accept_timeout": 5.0,
    "result_timeout": 0.0,
    "cancel_timeout": 2.0,
    "timeout": 5.0,
    "max_age": 0.0,
}
_BASES: dict[str, type] = {
    "action": RosActionNode,
    "service": RosServiceNode,
    "publisher": RosTopicPubNode,
    "subscriber": RosTopicSubNode,
}
#: Per kind and role, the section a mapping's field lives in.
_SECTIONS: dict[tuple[str, str], str] = {
    ("action", "input"): "goal",
    ("action", "output"): "result",
    ("action", "feedback"): "feedback",
    ("service", "input"): "request",
    ("service", "output"): "response",
    ("publisher", "input"): "message",
    ("subscriber", "output"): "message",
}
#: Per kind, the section ``success_field`` names a field of.
_SUCCESS_SECTION: dict[str, str] = {"action": "result", "service": "response", "subscriber": "message"}


def section_type(types: RosTypes, kind: str, type_name: str, section: str) -> str:
    """The message type of ``section`` (goal, result, feedback, request, response, message) of a leaf's type.

    Raises:
        LookupError: the type is unknown, or not of the kind (``UnknownInterface``'s message).
    """
    if kind == "action":
        action = types.action(type_name)
        return str(getattr(action, section))
    if kind == "service":
        service = types.service(type_name)
        return str(getattr(service, section))
    return types.message_name(type_name)


def _number(leaf: RosLeaf, name: str) -> float:
    raw = leaf.option(name)
    if raw is None or raw.strip() == "":
        return _NUMBERS[name]
    try:
        return float(raw)
    except ValueError:
        return _NUMBERS[name]  # the core's validator reports it


def _ports(leaf: RosLeaf) -> tuple[PortSpec, ...]:
    out: list[PortSpec] = []
    seen: set[str] = set()
    for mapping in leaf.ports:
        if mapping.port in seen:
            continue  # a port mapped twice: the core's validator reports it
        seen.add(mapping.port)
        if mapping.role == "input":
            default: Any = mapping.default if mapping.default is not None else NO_DEFAULT
            out.append(InputPort(mapping.port, default=default, description=f"sets {mapping.field}"))
        else:
            out.append(OutputPort(mapping.port, description=f"{mapping.role}: {mapping.field}"))
    return tuple(out)


class _Declared:
    """The mapping logic every declared leaf class mixes in."""

    leaf: ClassVar[RosLeaf]
    success_field: ClassVar[str | None] = None
    _resolved: dict[tuple[str, str], Any]

    def _fields(self) -> None:
        """Look up every mapped field once (setup); a problem stops the build (check_types reports it earlier)."""
        node: Any = self
        types = node.endpoints.node.types
        self._resolved = {}
        leaf = self.leaf
        for mapping in leaf.ports:
            section = _SECTIONS.get((leaf.kind, mapping.role))
            if section is None:
                continue
            try:
                ros_type = section_type(types, leaf.kind, leaf.type, section)
                self._resolved[(mapping.role, mapping.port)] = types.field_path(ros_type, mapping.field)
            except LookupError as exc:
                raise node.fail(f"'{leaf.id}': {exc}") from None

    def _fill(self, message: Any) -> bool:
        """Set the input mappings' fields from the ports; False (with ``reason``) when a value does not convert."""
        node: Any = self
        for mapping in self.leaf.ports:
            if mapping.role != "input":
                continue
            value = node.get_input(mapping.port, None)
            if value is None:
                continue  # not set and no default: the field keeps its ROS default
            info = self._resolved[("input", mapping.port)]
            try:
                if info.message is not None and not info.is_array:  # a whole message
                    converted = fx.message_value(node.endpoints.node.types, value, info.message)
                else:
                    converted = fx.convert(value, info)
                fx.set_path(message, mapping.field, converted)
            except ValueError as exc:
                node.reason = f"'{node.name}': port '{mapping.port}' cannot set {mapping.field}: {exc}"
                return False
        return True

    def _write(self, message: Any, role: str) -> None:
        """Write the ``role`` mappings' fields of ``message`` to their output ports."""
        node: Any = self
        for mapping in self.leaf.ports:
            if mapping.role == role:
                node.set_output(mapping.port, fx.port_value(fx.get_path(message, mapping.field)))

    def _succeeded(self, message: Any, what: str) -> bool:
        """Whether ``success_field`` (if any) of ``message`` is true; else sets ``reason``."""
        name = self.success_field
        if not name:
            return True
        if bool(fx.get_path(message, name)):
            return True
        node: Any = self
        node.reason = f"'{node.name}': the {what}'s {name} is false"
        return False


class _DeclaredAction(_Declared, RosActionNode):
    def setup(self) -> None:
        super().setup()
        self._fields()

    def set_goal(self, goal: Any) -> bool:
        return self._fill(goal)

    def on_feedback(self, feedback: Any) -> NodeStatus | bool:
        self._write(feedback, "feedback")
        return NodeStatus.RUNNING

    def on_result(self, result: Any, status: GoalStatus) -> NodeStatus | bool:
        self._write(result, "output")
        if status != GoalStatus.SUCCEEDED:
            return NodeStatus.FAILURE
        return self._succeeded(result, "result")


class _DeclaredService(_Declared, RosServiceNode):
    def setup(self) -> None:
        super().setup()
        self._fields()

    def set_request(self, request: Any) -> bool:
        return self._fill(request)

    def on_response(self, response: Any) -> NodeStatus | bool:
        self._write(response, "output")
        return self._succeeded(response, "response")


class _DeclaredPublisher(_Declared, RosTopicPubNode):
    def setup(self) -> None:
        super().setup()
        self._fields()

    def set_message(self, message: Any) -> bool:
        return self._fill(message)


class _DeclaredSubscriber(_Declared, RosTopicSubNode):
    def setup(self) -> None:
        super().setup()
        self._fields()

    def on_message(self, message: Any) -> NodeStatus | bool:
        if message is None:
            return False
        self._write(message, "output")
        return self._succeeded(message, "message")


_DECLARED: dict[str, type] = {
    "action": _DeclaredAction,
    "service": _DeclaredService,
    "publisher": _DeclaredPublisher,
    "subscriber": _DeclaredSubscriber,
}


def declared_class(leaf: RosLeaf) -> type:
    """The node class of ``leaf`` (a subclass of its kind's ``ros_nodes`` base class).

    Raises:
        ValueError: the kind is not one of the four (the core's validator reports it first).
    """
    base = _DECLARED.get(leaf.kind)
    if base is None:
        raise ValueError(f"'{leaf.id}': unknown ROS leaf kind {leaf.kind!r}")
    attrs: dict[str, Any] = {
        "__doc__": leaf.description
        or f"A ROS {leaf.kind} leaf on {leaf.ros_name} ({leaf.type}), declared in the document.",
        "__module__": __name__,
        "node_id": leaf.id,
        "leaf": leaf,
        "provided_ports": _ports(leaf),
        "success_field": leaf.option("success_field") or None,
    }
    if leaf.kind == "action":
        attrs.update(action_type=leaf.type, action_name=leaf.ros_name)
        for name in ("server_timeout", "accept_timeout", "result_timeout", "cancel_timeout"):
            attrs[name] = _number(leaf, name)
    elif leaf.kind == "service":
        attrs.update(service_type=leaf.type, service_name=leaf.ros_name)
        attrs["server_timeout"] = _number(leaf, "server_timeout")
        attrs["timeout"] = _number(leaf, "timeout")
    else:
        attrs.update(topic_type=leaf.type, topic_name=leaf.ros_name, qos=leaf.option("qos") or "default")
        if leaf.kind == "subscriber":
            attrs["max_age"] = _number(leaf, "max_age")
    return type(f"Declared_{leaf.id}", (base,), attrs)


def declared_classes(leaves: Iterable[RosLeaf]) -> list[type]:
    """:func:`declared_class` of each leaf (a later declaration of an ID wins)."""
    by_id: dict[str, type] = {}
    for leaf in leaves:
        by_id[leaf.id] = declared_class(leaf)
    return list(by_id.values())


def with_declared(factory: Factory, leaves: Sequence[RosLeaf]) -> Factory:
    """A copy of ``factory`` with a node class registered for each declared leaf (``factory`` if there are none)."""
    if not leaves:
        return factory
    out = factory.copy()
    with out.registering_as("document"):
        for cls in declared_classes(leaves):
            out.register(cls, replace=True)
    return out


def types_for(settings: RosSettings | None, base_dir: str | Path, extra: Sequence[str | Path] = ()) -> RosTypes:
    """The interface types a document's settings name (folders relative to ``base_dir``, the distro), and ``extra``.

    Raises:
        DiagnosticError: the folders' interface files cannot be read (the loader's diagnostics).
    """
    from costbt_backends.ros2.interfaces import load_types

    extra_paths = [Path(p) for p in extra]
    if settings is None:
        return load_types(paths=extra_paths)
    paths = [Path(base_dir) / p for p in settings.interfaces]
    return load_types(distro=settings.distro or "humble", paths=[*paths, *extra_paths])


def _span(spans: tuple[tuple[str, SourceSpan], ...], name: str, *fallbacks: SourceSpan | None) -> SourceSpan:
    for n, s in spans:
        if n == name:
            return s
    for f in fallbacks:
        if f is not None:
            return f
    return SourceSpan("<document>", 1, 1)


def check_types(leaves: Sequence[RosLeaf], settings: RosSettings | None, base_dir: str | Path) -> list[Diagnostic]:
    """Check each declared leaf against its interface type: ``ROS2xx`` diagnostics (:data:`CODES`), located.

    For each leaf: the type exists and is of the leaf's kind (ROS201); each mapped field exists in
    its section (goal, result, feedback; request, response; message), else the fields at the
    failing level are listed (ROS202); it is of a base type or an array of one (ROS203); an input
    mapping's default converts to it (ROS204); ``success_field`` exists (ROS202) and is a bool (ROS205).
    """
    if not leaves:
        return []
    try:
        types = types_for(settings, base_dir)
    except DiagnosticError as exc:
        where = settings.span if settings is not None else None
        first = exc.diagnostics[0].message if exc.diagnostics else str(exc)
        return [error("ROS206", f"the interface types cannot be loaded: {first}", _span((), "", where))]
    out: list[Diagnostic] = []
    for leaf in leaves:
        out.extend(_check_leaf(types, leaf))
    return out


def _check_leaf(types: RosTypes, leaf: RosLeaf) -> list[Diagnostic]:
    if leaf.kind not in _BASES:
        return []  # the core's validator reports an unknown kind
    out: list[Diagnostic] = []
    try:
        section_type(types, leaf.kind, leaf.type, "goal" if leaf.kind == "action" else "request")
    except LookupError as exc:
        what = {"action": "an action", "service": "a service", "publisher": "a message", "subscriber": "a message"}
        message = f"'{leaf.id}': {leaf.type} is not {what[leaf.kind]} type: {_text(exc)}"
        return [error("ROS201", message, _span(leaf.field_spans, "type", leaf.span))]
    for mapping in leaf.ports:
        section = _SECTIONS.get((leaf.kind, mapping.role))
        if section is not None:
            out.extend(_check_mapping(types, leaf, mapping, section))
    success = leaf.option("success_field")
    if success and leaf.kind in _SUCCESS_SECTION:
        section = _SUCCESS_SECTION[leaf.kind]
        where = _span(leaf.field_spans, "success_field", leaf.span)
        info = _field(types, leaf, section, success, where, out)
        if info is not None and (info.base != "bool" or info.is_array):
            out.append(
                error("ROS205", f"'{leaf.id}': success_field {success} is a {info.ros_type_text}, not a bool", where)
            )
    return out


def _field(types: RosTypes, leaf: RosLeaf, section: str, path: str, where: SourceSpan, out: list[Diagnostic]) -> Any:
    ros_type = section_type(types, leaf.kind, leaf.type, section)
    try:
        return types.field_path(ros_type, path)
    except LookupError as exc:
        message = f"'{leaf.id}': the {section} of {leaf.type} has no field {path}: {_text(exc)}"
        out.append(error("ROS202", message, where))
        return None


def _check_mapping(types: RosTypes, leaf: RosLeaf, mapping: RosPortMap, section: str) -> list[Diagnostic]:
    out: list[Diagnostic] = []
    where = _span(mapping.field_spans, "field", mapping.span, leaf.span)
    info = _field(types, leaf, section, mapping.field, where, out)
    if info is None:
        return out
    whole = info.message is not None and not info.is_array
    settable = whole or (info.base is not None and info.base.split("<=")[0] in fx.BASE_TYPES)
    if mapping.role == "input" and not settable:
        message = (
            f"'{leaf.id}': port '{mapping.port}' maps to {mapping.field}, a {info.ros_type_text}, "
            "which a port value cannot set (map a field of base type, an array of one, or a whole message)"
        )
        out.append(error("ROS203", message, where))
        return out
    if mapping.role == "input" and mapping.default is not None:
        try:
            if whole:
                fx.message_value(types, mapping.default, info.message)
            else:
                fx.convert(mapping.default, info)
        except ValueError as exc:
            dwhere = _span(mapping.field_spans, "default", mapping.span, leaf.span)
            message = (
                f"'{leaf.id}': the default {mapping.default!r} of port '{mapping.port}' does not fit "
                f"{mapping.field} ({info.ros_type_text}): {exc}"
            )
            out.append(error("ROS204", message, dwhere))
    return out


def _text(exc: BaseException) -> str:
    """An exception's message (a KeyError's without its quotes)."""
    return str(exc.args[0]) if exc.args and isinstance(exc.args[0], str) else str(exc)
