"""ROS 2 leaves declared in a document (contract B; helper "document" owns this module, its version wins)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from costbt_dsl.diagnostics import SourceSpan

RosKind = Literal["action", "service", "publisher", "subscriber"]
RosRole = Literal["input", "output", "feedback"]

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
    "publisher": {"qos": "QoS profile: default, sensor_data or transient_local (default: default)"},
    "subscriber": {
        "qos": "QoS profile: default, sensor_data or transient_local (default: default)",
        "max_age": "seconds; a message older than this does not count, 0 = any age (default 0)",
        "success_field": "a bool field of the message that must be true for SUCCESS",
    },
}


@dataclass(frozen=True, slots=True)
class RosPortMap:
    """One port of a declared leaf and the message field it maps to."""

    port: str
    field: str
    role: RosRole
    default: str | None = None
    span: SourceSpan | None = None
    field_spans: tuple[tuple[str, SourceSpan], ...] = ()
    comments_before: tuple[str, ...] = ()


@dataclass(frozen=True, slots=True)
class RosLeaf:
    """A ROS leaf declared in a document."""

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


@dataclass(frozen=True, slots=True)
class RosSettings:
    """Where a document's interface files are and which distribution's standard types it uses."""

    interfaces: tuple[str, ...] = ()
    distro: str | None = None
    span: SourceSpan | None = None
    field_spans: tuple[tuple[str, SourceSpan], ...] = ()
