"""What ``costbt ros2 interface list|show`` prints: the packages found, and a type's fields by dotted path.

``show`` lists every field a port can be mapped to, one line each, ``<dotted path>  <type>``, per
section of the interface (an action's goal, result and feedback; a service's request and response; a
message's fields), nested messages expanded (at most :data:`MAX_DEPTH` levels; arrays of messages are
whole fields). It is what a document's ``costbt:Input port="x" field="pose.pose.position.x"`` refers to.
"""

from __future__ import annotations

from collections.abc import Iterator

from costbt_backends.ros2.interfaces import FieldInfo, RosTypes, UnknownInterface

__all__ = ["MAX_DEPTH", "describe", "field_lines", "list_interfaces", "resolve_kind"]

#: How deep nested messages are expanded.
MAX_DEPTH = 6


def resolve_kind(types: RosTypes, name: str) -> tuple[str, str]:
    """``(kind, full name)`` of interface ``name``: kind ``action``, ``srv`` or ``msg``.

    ``pkg/action/A``, ``pkg/srv/S``, ``pkg/msg/M``; ``pkg/Name`` is looked up as an action, then a
    service, then a message.

    Raises:
        UnknownInterface: none of the three.
    """
    parts = name.replace("::", "/").split("/")
    kinds = [parts[1]] if len(parts) == 3 and parts[1] in ("action", "srv", "msg") else ["action", "srv", "msg"]
    problems: list[str] = []
    for kind in kinds:
        try:
            if kind == "action":
                return kind, types.action(name).name
            if kind == "srv":
                return kind, types.service(name).name
            return kind, types.message_name(name)
        except UnknownInterface as exc:
            problems.append(str(exc))
    if len(problems) == 1:
        raise UnknownInterface(problems[0])
    hints = [p.split("; did you mean ", 1)[1].rstrip("?") for p in problems if "; did you mean " in p]
    hint = f"; did you mean {', '.join(hints)}?" if hints else ""
    raise UnknownInterface(f"no action, service or message {name!r}{hint}")


def field_lines(types: RosTypes, ros_type: str, prefix: str = "", depth: int = 0) -> Iterator[tuple[str, FieldInfo]]:
    """``(dotted path, field)`` for every field of ``ros_type``, nested messages expanded depth first."""
    for info in types.fields(ros_type):
        path = f"{prefix}{info.name}"
        yield path, info
        if info.message is not None and not info.is_array and depth < MAX_DEPTH:
            yield from field_lines(types, info.message, f"{path}.", depth + 1)


def _sections(types: RosTypes, kind: str, name: str) -> list[tuple[str, str]]:
    if kind == "action":
        a = types.action(name)
        return [("goal", a.goal), ("result", a.result), ("feedback", a.feedback)]
    if kind == "srv":
        s = types.service(name)
        return [("request", s.request), ("response", s.response)]
    return [("message", name)]


def describe(types: RosTypes, name: str) -> str:
    """The text ``costbt ros2 interface show NAME`` prints (see the module docstring).

    Raises:
        UnknownInterface: no such interface.
    """
    kind, full = resolve_kind(types, name)
    word = {"action": "action", "srv": "service", "msg": "message"}[kind]
    lines = [f"{full} ({word}, {types.type_hash(full)})"]
    for section, ros_type in _sections(types, kind, full):
        rows = list(field_lines(types, ros_type))
        lines.append(f"{section}: {ros_type}")
        if not rows:
            lines.append("  (no fields)")
        width = max((len(path) for path, _ in rows), default=0)
        lines.extend(f"  {path.ljust(width)}  {info.ros_type_text}" for path, info in rows)
    return "\n".join(lines) + "\n"


def list_interfaces(types: RosTypes, package: str | None = None) -> str:
    """The text ``costbt ros2 interface list [PACKAGE]`` prints: each package's actions, services, messages.

    Without ``package`` it lists the packages found on disk (costbt_interfaces, the folders given,
    ``$COSTBT_INTERFACE_PATH``, a sourced workspace) and the ROS 2 store's message packages; with it,
    that package's interfaces.
    """
    if package is None:
        on_disk = types.packages()
        store = sorted({n.split("/", 1)[0] for n in types.store.fielddefs} - set(on_disk))
        lines = [f"{name}  (interface files)" for name in on_disk]
        lines += [f"{name}  (ROS 2 {types.distro} messages)" for name in store]
        return "\n".join(lines) + "\n"
    types.load_package(package)
    names = types.interfaces(package)
    if not names:
        raise UnknownInterface(f"no package {package!r} was found (costbt ros2 interface list shows the packages)")
    return "\n".join(names) + "\n"
