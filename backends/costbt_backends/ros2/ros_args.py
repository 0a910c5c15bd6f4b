"""ROS 2 command-line arguments (``--ros-args …``) as rcl reads them, for costbt's ros2 processes.

What a ROS user types after ``--ros-args`` (up to an optional ``--``; several blocks may be given):

- ``-r`` / ``--remap`` ``[node:]from:=to``: a name remapping; ``__ns:=/robot1`` sets the node's
  namespace, ``__node:=boxer`` (or ``__name:=``) its name. A rule prefixed ``node:`` applies only to
  the node of that name (the name before ``__node`` renames it).
- ``-p`` / ``--param`` ``[node:]name:=value``: a parameter; the value is read as YAML (``true``,
  ``3``, ``0.5``, ``text``). costbt uses ``use_sim_time`` (a bool); others are kept but unused.
- ``--params-file FILE``: parameters from a ROS parameter file (``/**:`` or ``<node>:`` →
  ``ros__parameters:``).
- ``-e`` / ``--enclave`` ``/path``: kept as the participant's enclave.
- ``--log-level [logger:=]level``, ``--enable-rosout-logs``/``--disable-rosout-logs``,
  ``--enable-stdout-logs``/``--disable-stdout-logs``, ``--enable-external-lib-logs``/``--disable-…``:
  accepted and ignored (costbt logs its own way).

Anything else is a :class:`RosArgsError` whose message is one line naming the argument.
Pure Python: the CLI parses with it before any DDS import.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from costbt_backends.ros2.names import (
    RosNameError,
    normalize_namespace,
    validate_name,
    validate_namespace,
    validate_node_name,
)

__all__ = ["ROS_ARGS", "NodeArgs", "Remap", "RosArgs", "RosArgsError", "parse_ros_args", "split_ros_args"]

#: The flag that opens a block of ROS arguments, and the one that may close it.
ROS_ARGS = "--ros-args"
END = "--"

_FLAGS_IGNORED = {
    "--enable-rosout-logs",
    "--disable-rosout-logs",
    "--enable-stdout-logs",
    "--disable-stdout-logs",
    "--enable-external-lib-logs",
    "--disable-external-lib-logs",
}
_NODE_KEYS = ("__node", "__name")
_NS_KEY = "__ns"


class RosArgsError(ValueError):
    """A ROS argument costbt cannot use (the message is one line)."""


@dataclass(frozen=True)
class Remap:
    """One ``-r [node:]source:=target`` rule."""

    source: str
    target: str
    node: str | None = None


@dataclass(frozen=True)
class NodeArgs:
    """What the ROS arguments make of one node: its name, namespace, remappings and parameters."""

    name: str
    namespace: str
    remappings: tuple[tuple[str, str], ...]
    parameters: dict[str, Any]

    @property
    def use_sim_time(self) -> bool:
        """The ``use_sim_time`` parameter (default false)."""
        return bool(self.parameters.get("use_sim_time", False))


@dataclass(frozen=True)
class RosArgs:
    """Parsed ROS arguments (see the module docstring); :meth:`for_node` applies them to one node."""

    remaps: tuple[Remap, ...] = ()
    params: tuple[tuple[str | None, str, Any], ...] = ()  # (node or None, name, value), in order
    enclave: str | None = None
    tokens: tuple[str, ...] = field(default=(), compare=False)

    def for_node(self, name: str, namespace: str = "/") -> NodeArgs:
        """The node called ``name`` in ``namespace`` in code, after these arguments.

        ``__node``/``__ns`` rules rename and move it (the first that applies wins, as in rcl);
        name remappings for all nodes or for this node (by its name in code) follow in order;
        parameters for all nodes, then this node's (which win, as in rclcpp), a later one of the
        same name winning.
        """
        applies = [r for r in self.remaps if r.node is None or r.node == name]
        final_name = next((r.target for r in applies if r.source in _NODE_KEYS), name)
        final_ns = next((r.target for r in applies if r.source == _NS_KEY), normalize_namespace(namespace))
        rules = tuple((r.source, r.target) for r in applies if r.source not in (*_NODE_KEYS, _NS_KEY))
        params: dict[str, Any] = {}
        for _node, key, value in [*(p for p in self.params if p[0] is None), *(p for p in self.params if p[0] == name)]:
            params[key] = value
        return NodeArgs(final_name, final_ns, rules, params)


def split_ros_args(argv: Sequence[str]) -> tuple[list[str], list[str] | None]:
    """``argv`` without its ``--ros-args … [--]`` blocks, and the ROS arguments (None when there are none)."""
    rest: list[str] = []
    ros: list[str] | None = None
    inside = False
    for token in argv:
        if token == ROS_ARGS:
            inside = True
            ros = ros if ros is not None else []
        elif inside and token == END:
            inside = False
        elif inside:
            assert ros is not None
            ros.append(token)
        else:
            rest.append(token)
    return rest, ros


def parse_ros_args(tokens: Sequence[str], base_dir: str | Path | None = None) -> RosArgs:
    """The ROS arguments ``tokens`` (what follows ``--ros-args``; a leading ``--ros-args`` is skipped).

    ``base_dir``: where a relative ``--params-file`` is looked for (default: the working folder).

    Raises:
        RosArgsError: an unknown flag, a flag without its value, a rule without ``:=``, an invalid
            name, namespace or node name, a ``use_sim_time`` that is not a bool, an unreadable
            parameter file.
    """
    remaps: list[Remap] = []
    params: list[tuple[str | None, str, Any]] = []
    enclave: str | None = None
    items = list(tokens)
    if items and items[0] == ROS_ARGS:
        items = items[1:]
    i = 0
    while i < len(items):
        flag = items[i]
        if flag in _FLAGS_IGNORED or flag == ROS_ARGS:
            i += 1
            continue
        if flag not in ("-r", "--remap", "-p", "--param", "--params-file", "-e", "--enclave", "--log-level"):
            raise RosArgsError(
                f"unknown ROS argument {flag!r} (costbt understands -r/--remap, -p/--param, --params-file, "
                "-e/--enclave, --log-level)"
            )
        if i + 1 >= len(items):
            raise RosArgsError(f"ROS argument {flag} needs a value")
        value = items[i + 1]
        i += 2
        if flag in ("-r", "--remap"):
            remaps.append(_remap(value))
        elif flag in ("-p", "--param"):
            params.append(_param(value))
        elif flag == "--params-file":
            params.extend(_params_file(value, base_dir))
        elif flag in ("-e", "--enclave"):
            enclave = _checked(validate_namespace, value, f"-e {value}")
    return RosArgs(tuple(remaps), tuple(params), enclave, tuple(tokens))


def _checked(check: Any, value: str, where: str) -> str:
    try:
        return str(check(value))
    except RosNameError as exc:
        raise RosArgsError(f"{where}: {exc}") from None


def _split_rule(text: str, flag: str) -> tuple[str | None, str, str]:
    """``[node:]left:=right`` → (node, left, right)."""
    left, sep, right = text.partition(":=")
    if not sep or not left or not right:
        raise RosArgsError(f"{flag} {text!r}: expected from:=to (e.g. {flag} /chatter:=/talk)")
    node, colon, key = left.rpartition(":")
    if not colon:
        return None, left, right
    _checked(validate_node_name, node, f"{flag} {text}")
    return node, key, right


def _remap(text: str) -> Remap:
    node, source, target = _split_rule(text, "-r")
    where = f"-r {text}"
    if source in _NODE_KEYS:
        _checked(validate_node_name, target, where)
    elif source == _NS_KEY:
        _checked(validate_namespace, target, where)
    elif source.startswith("__"):
        raise RosArgsError(f"{where}: unknown special name {source!r} (known: __ns, __node, __name)")
    else:
        _checked(validate_name, source, where)
        _checked(validate_name, target, where)
    return Remap(source, target, node)


def _param(text: str) -> tuple[str | None, str, Any]:
    import yaml

    node, key, raw = _split_rule(text, "-p")
    try:
        value = yaml.safe_load(raw)
    except yaml.YAMLError:
        value = raw
    return node, key, _checked_param(key, value, f"-p {text}")


def _checked_param(key: str, value: Any, where: str) -> Any:
    if key == "use_sim_time" and not isinstance(value, bool):
        raise RosArgsError(f"{where}: use_sim_time must be true or false, got {value!r}")
    return value


def _params_file(path: str, base_dir: str | Path | None) -> list[tuple[str | None, str, Any]]:
    """The parameters of a ROS parameter file, for all nodes (``/**``) or for one (``<node>`` or ``/ns/<node>``)."""
    import yaml

    file = Path(path)
    if not file.is_absolute() and base_dir is not None:
        file = Path(base_dir) / file
    try:
        data = yaml.safe_load(file.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, yaml.YAMLError) as exc:
        raise RosArgsError(f"--params-file {path}: cannot read it: {exc}") from None
    if not isinstance(data, dict):
        raise RosArgsError(f"--params-file {path}: expected '<node or /**>: ros__parameters: …'")
    out: list[tuple[str | None, str, Any]] = []
    for node_key, body in data.items():
        inner = body.get("ros__parameters") if isinstance(body, dict) else None
        if not isinstance(inner, dict):
            raise RosArgsError(f"--params-file {path}: {node_key!r} has no 'ros__parameters' mapping")
        node = None if str(node_key) in ("/**", "**") else str(node_key).rsplit("/", 1)[-1]
        for key, value in _flatten(inner):
            out.append((node, key, _checked_param(key, value, f"--params-file {path}")))
    return out


def _flatten(tree: dict[Any, Any], prefix: str = "") -> list[tuple[str, Any]]:
    """Nested parameter mappings as dotted names (``a: {b: 1}`` → ``a.b``)."""
    out: list[tuple[str, Any]] = []
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.extend(_flatten(value, name + "."))
        else:
            out.append((name, value))
    return out
