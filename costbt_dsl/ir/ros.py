"""ROS 2 leaves declared in a document: the IR every syntax builds (``docs/ros2-leaves.md``).

A declared leaf is a node type whose behaviour is fixed by its kind (an action client, a service
client, a topic publisher or a topic subscriber) and whose ports map to fields of the ROS
interface type by dotted path, so that common leaves need no Python. The front ends keep every
value as written (options as raw text, in source order); :mod:`costbt_dsl.validate.ros` checks
them and the ros2 backend runs them.

``field_spans`` use fixed keys in a fixed order whatever the syntax, so that documents read from
different syntaxes compare equal: for a leaf ``id``, ``ros_name``, ``type``, ``description`` (when
written), then each option's name in source order; for a port ``port``, ``field``, ``default``;
for the settings ``path``, ``distro``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from costbt_dsl.diagnostics import SourceSpan

RosKind = Literal["action", "service", "publisher", "subscriber"]
#: ``input``: port → goal/request/message field; ``output``: result/response/received-message field →
#: port; ``feedback``: action feedback field → port.
RosRole = Literal["input", "output", "feedback"]

ROS_KINDS: tuple[str, ...] = ("action", "service", "publisher", "subscriber")
ROS_ROLES: tuple[str, ...] = ("input", "output", "feedback")

#: The port (and attribute) that names the action, service or topic, per kind.
NAME_KEYS: dict[str, str] = {
    "action": "action_name",
    "service": "service_name",
    "publisher": "topic_name",
    "subscriber": "topic_name",
}

#: The option names of each kind and what they mean (values are raw text; see the validator).
ROS_OPTIONS: dict[str, dict[str, str]] = {
    "action": {
        "server_timeout": "seconds to wait for the action server before the goal is sent (default 5)",
        "accept_timeout": "seconds to wait for the goal to be accepted or rejected (default 5)",
        "result_timeout": "seconds to wait for the result once the goal is accepted, 0 = no limit (default 0)",
        "cancel_timeout": "seconds a halt waits for the cancel to be acknowledged (default 2)",
        "success_field": "a bool field of the result that must be true for SUCCESS",
    },
    "service": {
        "server_timeout": "seconds to wait for the service server before the request is sent (default 5)",
        "timeout": "seconds to wait for the response (default 5)",
        "success_field": "a bool field of the response that must be true for SUCCESS",
    },
    "publisher": {
        "qos": "QoS profile: default, sensor_data or transient_local (default: default)",
    },
    "subscriber": {
        "qos": "QoS profile: default, sensor_data or transient_local (default: default)",
        "max_age": "seconds; a message older than this does not count, 0 = any age (default 0)",
        "success_field": "a bool field of the message that must be true for SUCCESS",
    },
}

#: The QoS profiles a publisher or subscriber can name.
QOS_PROFILES: tuple[str, ...] = ("default", "sensor_data", "transient_local")
#: The ROS distributions whose standard interface types costbt knows.
DISTROS: tuple[str, ...] = ("humble", "jazzy")
#: Options whose value is a number of seconds (at least 0).
NUMBER_OPTIONS: frozenset[str] = frozenset(
    {"server_timeout", "accept_timeout", "result_timeout", "cancel_timeout", "timeout", "max_age"}
)


def _span_of(
    field_spans: tuple[tuple[str, SourceSpan], ...], name: str, fallback: SourceSpan | None
) -> SourceSpan | None:
    for n, s in field_spans:
        if n == name:
            return s
    return fallback


@dataclass(frozen=True, slots=True)
class RosPortMap:
    """One port of a declared leaf and the message field it maps to.

    Attributes:
        port: the port name trees use.
        field: the field's dotted path (``pose.pose.position.x``) in the goal, request, result,
            response, feedback or message, per ``role``.
        role: ``input``, ``output`` or ``feedback`` (see :data:`RosRole`).
        default: input only: the value when the tree does not set the port.
        span: where the mapping is written; ``field_spans`` the span of ``port``, ``field``, ``default``.
        comments_before: comments written before it.
    """

    port: str
    field: str
    role: RosRole
    default: str | None = None
    span: SourceSpan | None = None
    field_spans: tuple[tuple[str, SourceSpan], ...] = ()
    comments_before: tuple[str, ...] = ()

    def field_span(self, name: str) -> SourceSpan | None:
        """Where ``port``, ``field`` or ``default`` is written (the mapping's span if not recorded)."""
        return _span_of(self.field_spans, name, self.span)


@dataclass(frozen=True, slots=True)
class RosLeaf:
    """A ROS leaf declared in a document.

    Attributes:
        id: the node ID trees use.
        kind: ``action``, ``service``, ``publisher`` or ``subscriber`` (text as read; the validator
            reports another).
        ros_name: the action, service or topic name as written (absolute, or relative to the node's
            namespace); the default of the ``action_name``/``service_name``/``topic_name`` port.
        type: the interface type as written (``nav2_msgs/action/NavigateToPose``).
        ports: the port mappings, in source order.
        options: ``(name, raw text)`` in source order (:data:`ROS_OPTIONS`).
        description: free text.
        span: where the declaration starts; ``field_spans`` see the module docstring.
        comments_before: comments written before it.
    """

    id: str
    kind: RosKind
    ros_name: str
    type: str
    ports: tuple[RosPortMap, ...] = ()
    options: tuple[tuple[str, str], ...] = ()
    description: str = ""
    span: SourceSpan | None = None
    field_spans: tuple[tuple[str, SourceSpan], ...] = ()
    comments_before: tuple[str, ...] = ()

    def option(self, name: str) -> str | None:
        """The raw text of option ``name``, or None when it is not written."""
        for n, v in self.options:
            if n == name:
                return v
        return None

    @property
    def name_port(self) -> str:
        """The port that names the action, service or topic (``action_name`` …)."""
        return NAME_KEYS.get(self.kind, "topic_name")

    def field_span(self, name: str) -> SourceSpan | None:
        """Where field (or option) ``name`` is written (the leaf's span if not recorded)."""
        return _span_of(self.field_spans, name, self.span)


@dataclass(frozen=True, slots=True)
class RosSettings:
    """Where a document's interface files are and which distribution's standard types it uses.

    Attributes:
        interfaces: folders (relative to the document's folder) holding interface packages.
        distro: ``humble`` or ``jazzy`` (None: the default).
        span: where the settings are written; ``field_spans`` the span of ``path`` and ``distro``.
    """

    interfaces: tuple[str, ...] = ()
    distro: str | None = None
    span: SourceSpan | None = None
    field_spans: tuple[tuple[str, SourceSpan], ...] = ()

    def field_span(self, name: str) -> SourceSpan | None:
        """Where ``path`` or ``distro`` is written (the settings' span if not recorded)."""
        return _span_of(self.field_spans, name, self.span)


__all__ = [
    "DISTROS",
    "NAME_KEYS",
    "NUMBER_OPTIONS",
    "QOS_PROFILES",
    "ROS_KINDS",
    "ROS_OPTIONS",
    "ROS_ROLES",
    "RosKind",
    "RosLeaf",
    "RosPortMap",
    "RosRole",
    "RosSettings",
]
