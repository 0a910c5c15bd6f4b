"""ROS 2 interface types without ROS: rosbags' type stores plus any interface package on disk.

The standard messages of ROS 2 Humble or Jazzy come from rosbags' type stores (messages only). Every
other type, services and actions included, comes from interface packages read at run time
(:mod:`~costbt_backends.ros2.interface_files`): costbt's own ``costbt_interfaces`` (package data of
``costbt_backends.interfaces``, or the folder ``$COSTBT_INTERFACES_DIR``, e.g. ``$(ros2 pkg prefix
costbt_interfaces)/share/costbt_interfaces``), the folders given to :func:`load_types`, the folders
of ``$COSTBT_INTERFACE_PATH``, and ``share/`` of every prefix of ``$AMENT_PREFIX_PATH`` when a ROS
workspace is sourced, and costbt's copy of ``std_srvs`` (Empty, Trigger, SetBool), which a
sourced workspace's overrides. ``costbt_interfaces`` is one package among them; it and the folders given are
read at once (so their errors show at start), the others when a type of theirs is first asked for.

Type names are rosidl's: ``pkg/msg/M``, ``pkg/srv/S`` (its ``S_Request`` / ``S_Response``),
``pkg/action/A`` (``A_Goal`` … :class:`ActionTypes`); lookups also take ``pkg/Name``. The
``action_msgs/srv/CancelGoal`` service, which rosbags' stores lack, is defined here from its ROS 2
interface definition. :meth:`RosTypes.type_hash` gives the ``RIHS01_`` hashes Jazzy announces.

Problems with the interface files are diagnostics with the codes of :data:`CODES`.
"""

from __future__ import annotations

import difflib
import os
import sys
import threading
from collections.abc import Container, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.base import Nodetype, TypesysError
from rosbags.typesys.msg import normalize_msgtype
from rosbags.typesys.store import Typestore

from costbt_backends.ros2.interface_files import (
    Definition,
    PackageDefinitions,
    PackageSource,
    ament_folders,
    env_folders,
    find_packages,
    package_definitions,
    scan_package,
    service_definitions,
    standard_packages,
)
from costbt_dsl.diagnostics import Diagnostic, DiagnosticError, SourceSpan, error

if TYPE_CHECKING:
    if sys.version_info >= (3, 11):
        from importlib.resources.abc import Traversable
    else:
        from importlib.abc import Traversable

__all__ = [
    "CODES",
    "DATA_PACKAGE",
    "DISTROS",
    "ENV_DIR",
    "PACKAGE",
    "ActionTypes",
    "FieldError",
    "FieldInfo",
    "RosTypes",
    "ServiceTypes",
    "UnknownInterface",
    "dds_type_name",
    "interface_root",
    "load_types",
]

CODES: dict[str, str] = {
    "ROS001": "an interface folder or one of a package's definition files is missing",
    "ROS002": "an interface definition cannot be parsed",
    "ROS003": "an action definition does not have exactly three sections (goal --- result --- feedback)",
    "ROS004": "an interface definition uses a type that neither its packages nor the ROS 2 store define",
    "ROS005": "a service definition does not have exactly two sections (request --- response)",
    "ROS006": "an interface package defines a type the ROS 2 store already has, differently",
}

#: The ROS package name of costbt's interfaces.
PACKAGE = "costbt_interfaces"
#: The Python package under which the colcon package's files are installed as package data.
DATA_PACKAGE = "costbt_backends.interfaces"
#: Environment variable naming a folder to read costbt_interfaces from instead.
ENV_DIR = "COSTBT_INTERFACES_DIR"
#: ROS 2 distributions whose rosbags store supplies the standard messages.
DISTROS: dict[str, Stores] = {"humble": Stores.ROS2_HUMBLE, "jazzy": Stores.ROS2_JAZZY}

#: action_msgs/srv/CancelGoal as ROS 2 defines it (rosbags' stores hold no services).
_CANCEL_GOAL_REQUEST = "action_msgs/msg/GoalInfo goal_info\n"
_CANCEL_GOAL_RESPONSE = """\
int8 ERROR_NONE=0
int8 ERROR_REJECTED=1
int8 ERROR_UNKNOWN_GOAL_ID=2
int8 ERROR_GOAL_TERMINATED=3
int8 return_code
action_msgs/msg/GoalInfo[] goals_canceling
"""
_CANCEL_GOAL = "action_msgs/srv/CancelGoal"
_EVENT_INFO = "service_msgs/msg/ServiceEventInfo"

#: The cancel service every action has (action_msgs/srv/CancelGoal).
CANCEL_GOAL_REQUEST = f"{_CANCEL_GOAL}_Request"
CANCEL_GOAL_RESPONSE = f"{_CANCEL_GOAL}_Response"
#: The status topic's type.
GOAL_STATUS_ARRAY = "action_msgs/msg/GoalStatusArray"

_NUMPY: dict[str, Any] = {
    "bool": np.bool_,
    "byte": np.uint8,
    "char": np.uint8,
    "int8": np.int8,
    "uint8": np.uint8,
    "int16": np.int16,
    "uint16": np.uint16,
    "int32": np.int32,
    "uint32": np.uint32,
    "int64": np.int64,
    "uint64": np.uint64,
    "float32": np.float32,
    "float64": np.float64,
}


class UnknownInterface(LookupError):
    """An interface type no package defines (the message names close matches)."""


class FieldError(LookupError):
    """A field path that does not exist in a type (the message lists the fields that do)."""


def dds_type_name(ros_type: str) -> str:
    """The DDS type name rmw_cyclonedds gives a ROS type.

    ``std_msgs/msg/Bool`` → ``std_msgs::msg::dds_::Bool_``; a service request
    ``pkg/srv/S_Request`` → ``pkg::srv::dds_::S_Request_``; an action's
    ``pkg/action/A_SendGoal_Request`` → ``pkg::action::dds_::A_SendGoal_Request_``.
    """
    *namespace, name = ros_type.split("/")
    return "::".join([*namespace, "dds_", f"{name}_"])


def interface_root() -> Traversable:
    """Where costbt_interfaces is: ``$COSTBT_INTERFACES_DIR`` if set, else the package data.

    Raises:
        DiagnosticError: ROS001 when neither exists.
    """
    override = os.environ.get(ENV_DIR)
    if override:
        path = Path(override)
        if not path.is_dir():
            raise DiagnosticError([_missing(f"{ENV_DIR}={override} is not a folder", override)])
        return path
    try:
        return resources.files(DATA_PACKAGE)
    except ModuleNotFoundError:
        raise DiagnosticError(
            [_missing(f"the package data {DATA_PACKAGE} is not installed; set {ENV_DIR}", DATA_PACKAGE)]
        ) from None


def _missing(message: str, where: str) -> Diagnostic:
    return error("ROS001", message, SourceSpan(where, 1, 1))


@dataclass(frozen=True)
class ActionTypes:
    """The ROS type names rosidl derives from one action ``pkg/action/A``."""

    name: str
    goal: str
    result: str
    feedback: str
    send_goal_request: str
    send_goal_response: str
    get_result_request: str
    get_result_response: str
    feedback_message: str

    @classmethod
    def of(cls, name: str) -> ActionTypes:
        """The derived names of action ``name`` (``pkg/action/A``)."""
        return cls(
            name=name,
            goal=f"{name}_Goal",
            result=f"{name}_Result",
            feedback=f"{name}_Feedback",
            send_goal_request=f"{name}_SendGoal_Request",
            send_goal_response=f"{name}_SendGoal_Response",
            get_result_request=f"{name}_GetResult_Request",
            get_result_response=f"{name}_GetResult_Response",
            feedback_message=f"{name}_FeedbackMessage",
        )


@dataclass(frozen=True)
class ServiceTypes:
    """The request and response type names of one service ``pkg/srv/S``."""

    name: str
    request: str
    response: str

    @classmethod
    def of(cls, name: str) -> ServiceTypes:
        """The derived names of service ``name``."""
        return cls(name, f"{name}_Request", f"{name}_Response")


@dataclass(frozen=True)
class FieldInfo:
    """One field of a message type.

    Attributes:
        name: the field's name (the last part of a dotted path).
        ros_type_text: its type as a ``.msg`` file writes it (``float64``, ``string<=8``,
            ``geometry_msgs/msg/Pose``, ``float64[3]``, ``string[]``, ``int32[<=4]``).
        base: the base type (``float64``, ``string`` …) of the field or of its elements, None for messages.
        message: the message type of the field or of its elements, None for base types.
        is_array: a fixed array or a sequence.
        size: the fixed length or the sequence bound (0: unbounded, or not an array).
    """

    name: str
    ros_type_text: str
    base: str | None
    message: str | None
    is_array: bool
    size: int = 0


def _field_info(name: str, desc: tuple[Any, Any]) -> FieldInfo:
    kind, detail = desc
    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        inner, size = detail
        element = _field_info(name, inner)
        suffix = f"[{size}]" if kind == Nodetype.ARRAY else (f"[<={size}]" if size else "[]")
        return FieldInfo(name, element.ros_type_text + suffix, element.base, element.message, True, int(size))
    if kind == Nodetype.NAME:
        return FieldInfo(name, str(detail), None, str(detail), False)
    base, bound = detail
    text = f"{base}<={bound}" if bound else str(base)
    return FieldInfo(name, text, str(base), None, False)


class RosTypes:
    """The type store of one run: ROS 2 ``distro``'s standard messages and the interface packages found.

    Attributes:
        store: the rosbags typestore (``serialize_cdr`` / ``deserialize_cdr``, ``fielddefs``).
        distro: ``humble`` or ``jazzy``.
        execute_task: the type names derived from ``costbt_interfaces/action/ExecuteTask``.
    """

    def __init__(self, store: Typestore, distro: str, packages: dict[str, PackageSource]) -> None:
        """Made by :func:`load_types`."""
        self.store = store
        self.distro = distro
        self.execute_task = ActionTypes.of(f"{PACKAGE}/action/ExecuteTask")
        self._packages = packages
        self._loaded: set[str] = set()
        self._loading: set[str] = set()
        self._definitions: dict[str, Definition] = {}
        self._parsed: dict[str, Any] = {}
        self._actions: set[str] = set()
        self._services: set[str] = {_CANCEL_GOAL}
        self._lock = threading.RLock()
        self._hash_store: Typestore | None = None
        #: Field default values as written (``float64 w 1``), which rosbags' parser drops.
        self._field_defaults: dict[str, dict[str, str]] = {"geometry_msgs/msg/Quaternion": {"w": "1"}}

    # --- packages

    def packages(self) -> list[str]:
        """The names of the interface packages found (loaded or not), sorted."""
        return sorted(self._packages)

    def load_package(self, name: str) -> None:
        """Read package ``name`` (and the packages it uses) into the store, if it is known and not read yet.

        Raises:
            DiagnosticError: its definition files are broken (codes of :data:`CODES`).
        """
        with self._lock:
            if name in self._loaded or name in self._loading or name not in self._packages:
                return
            self._loading.add(name)
            try:
                self._load(self._packages[name])
            finally:
                self._loading.discard(name)
            self._loaded.add(name)

    def _load(self, package: PackageSource) -> None:
        problems: list[Diagnostic] = []
        defs = package_definitions(package, problems)
        if problems:
            raise DiagnosticError(problems)
        self._register(defs, problems)
        if problems:
            raise DiagnosticError(problems)

    def _register(self, defs: PackageDefinitions, problems: list[Diagnostic]) -> None:
        has_events = _EVENT_INFO in self.store.fielddefs
        types = {n: d for n, d in defs.types.items() if has_events or not n.endswith("_Event")}
        parsed: dict[str, Any] = {}
        for ros_type, definition in types.items():
            try:
                parsed.update(_parse(definition.text, ros_type, types))
            except TypesysError as exc:
                problems.append(
                    error("ROS002", f"{ros_type}: {exc}", SourceSpan(definition.where, definition.first_line, 1))
                )
        for package in sorted({_package_of(r) for entry in parsed.values() for r in _referenced(entry)}):
            if package not in self._loaded:
                self.load_package(package)
        known = set(self.store.fielddefs) | set(parsed)
        for ros_type, entry in parsed.items():
            definition = types[ros_type]
            for missing in sorted(_referenced(entry) - known):
                line, col = _locate(definition.text, missing)
                problems.append(
                    error(
                        "ROS004",
                        f"{ros_type} uses {missing}, which is not defined",
                        SourceSpan(definition.where, definition.first_line + line - 1, col),
                    )
                )
        if problems:
            return
        try:
            self.store.register(parsed)
        except TypesysError as exc:
            where = next(iter(types.values())).where if types else "<interfaces>"
            problems.append(error("ROS006", str(exc), SourceSpan(where, 1, 1)))
            return
        self._definitions.update(types)
        self._parsed.update(parsed)
        for ros_type in parsed:
            written = _written_defaults(types[ros_type].text)
            if written:
                self._field_defaults[ros_type] = written
        self._actions.update(defs.actions)
        self._services.update(defs.services)
        self._hash_store = None

    # --- lookups

    def _resolve(self, name: str, kind: str, known: set[str]) -> str:
        text = name.strip().replace("::", "/")
        parts = text.split("/")
        if len(parts) == 2:
            text = f"{parts[0]}/{kind}/{parts[1]}"
        elif len(parts) != 3:
            raise UnknownInterface(f"{name!r} is not an interface name (write pkg/{kind}/Name)")
        self.load_package(text.split("/", 1)[0])
        with self._lock:
            if text in known:
                return text
            candidates = sorted(known)
        close = difflib.get_close_matches(text, candidates, n=3, cutoff=0.6)
        hint = f"; did you mean {', '.join(close)}?" if close else ""
        package = text.split("/", 1)[0]
        has_package = package in self._packages or any(c.startswith(f"{package}/") for c in self.store.fielddefs)
        why = f"{package} has no such {_KIND_WORD[kind]}" if has_package else f"no package {package!r} was found"
        raise UnknownInterface(f"unknown {_KIND_WORD[kind]} type {name!r}: {why}{hint}")

    def action(self, name: str) -> ActionTypes:
        """The derived type names of action ``name`` (``pkg/action/A`` or ``pkg/A``).

        Raises:
            UnknownInterface: no package defines it.
            DiagnosticError: its package's files are broken.
        """
        return ActionTypes.of(self._resolve(name, "action", self._actions))

    def service(self, name: str) -> ServiceTypes:
        """The request and response type names of service ``name`` (``pkg/srv/S`` or ``pkg/S``).

        Raises:
            UnknownInterface: no package defines it.
            DiagnosticError: its package's files are broken.
        """
        return ServiceTypes.of(self._resolve(name, "srv", self._services))

    def message_name(self, name: str) -> str:
        """The full name of message type ``name`` (``pkg/msg/M`` or ``pkg/M``).

        Raises:
            UnknownInterface: no package and no store defines it.
            DiagnosticError: its package's files are broken.
        """
        messages = {n for n in self.store.fielddefs if n.split("/")[1:2] == ["msg"]}
        return self._resolve(name, "msg", messages)

    def interfaces(self, package: str) -> list[str]:
        """The actions, services and messages of ``package`` (read if not yet), in that order, each sorted."""
        self.load_package(package)
        with self._lock:
            actions = sorted(a for a in self._actions if a.startswith(f"{package}/"))
            services = sorted(s for s in self._services if s.startswith(f"{package}/"))
        messages = sorted(n for n in self.store.fielddefs if n.startswith(f"{package}/msg/"))
        return [*actions, *services, *messages]

    def knows(self, ros_type: str) -> bool:
        """Whether ``ros_type`` (any message, including derived ones such as ``pkg/srv/S_Request``) is defined."""
        if ros_type not in self.store.fielddefs:
            self.load_package(ros_type.split("/", 1)[0])
        return ros_type in self.store.fielddefs

    def message(self, ros_type: str, **fields: Any) -> Any:
        """A new message of ``ros_type`` (rosbags dataclass) with ``fields``."""
        return self.store.types[ros_type](**fields)

    def default(self, ros_type: str) -> Any:
        """A message of ``ros_type`` with every field at its ROS default.

        The default written in the definition (``float64 w 1``; geometry_msgs' Quaternion has ``w``
        1), else zero, false, the empty string, an empty sequence, a zero-filled array.
        """
        _consts, fields = self.store.fielddefs[ros_type]
        written = self._field_defaults.get(ros_type, {})
        values = {}
        for name, desc in fields:
            literal = written.get(name)
            values[name] = self._default_value(desc) if literal is None else _literal(desc, literal)
        return self.store.types[ros_type](**values)

    def _default_value(self, desc: tuple[Any, Any]) -> Any:
        kind, detail = desc
        if kind == Nodetype.BASE:
            base = detail[0]
            if base in ("string", "wstring"):
                return ""
            if base == "bool":
                return False
            return 0.0 if base.startswith("float") else 0
        if kind == Nodetype.NAME:
            return self.default(str(detail))
        inner, size = detail
        length = size if kind == Nodetype.ARRAY else 0
        if inner[0] == Nodetype.BASE and inner[1][0] in _NUMPY:
            return np.zeros(length, dtype=_NUMPY[inner[1][0]])
        return [self._default_value(inner) for _ in range(length)]

    def fields(self, ros_type: str) -> tuple[FieldInfo, ...]:
        """The fields of message ``ros_type``, in order.

        Raises:
            UnknownInterface: the type is not defined.
        """
        if not self.knows(ros_type):
            raise UnknownInterface(f"unknown message type {ros_type!r}")
        _consts, fields = self.store.fielddefs[ros_type]
        return tuple(_field_info(name, desc) for name, desc in fields)

    def field_path(self, ros_type: str, path: str) -> FieldInfo:
        """The field that dotted ``path`` names in message ``ros_type`` (``pose.pose.position.x``).

        Raises:
            FieldError: a part of the path is not a field at its level (the message lists the fields
                there), or goes through an array or a base type.
            UnknownInterface: ``ros_type`` is not defined.
        """
        current = ros_type
        parts = path.split(".")
        info: FieldInfo | None = None
        for depth, part in enumerate(parts):
            fields = {f.name: f for f in self.fields(current)}
            info = fields.get(part)
            here = ".".join(parts[:depth]) or current
            if info is None:
                listing = ", ".join(f"{f.name} ({f.ros_type_text})" for f in fields.values()) or "none"
                raise FieldError(f"{here} has no field {part!r}; its fields: {listing}")
            if depth < len(parts) - 1:
                if info.message is None or info.is_array:
                    raise FieldError(
                        f"{'.'.join(parts[: depth + 1])} is {info.ros_type_text}: it has no field {parts[depth + 1]!r}"
                    )
                current = info.message
        assert info is not None
        return info

    # --- type hashes

    def type_hash(self, name: str) -> str:
        """The ``RIHS01_…`` type hash of a message, service (``pkg/srv/S``) or action (``pkg/action/A``) type.

        Computed over ROS 2 Jazzy's standard message definitions (Humble announces no hashes).

        Raises:
            UnknownInterface: the type is not defined.
        """
        with self._lock:
            store = self._hashing_store()
            if name not in store.fielddefs:
                if name in self._services:
                    self._add_service_description(store, name)
                elif name in self._actions:
                    self._add_action_description(store, name)
                elif not self.knows(name):
                    raise UnknownInterface(f"unknown interface type {name!r}")
                else:
                    self._hash_store = None
                    store = self._hashing_store()
            return store.hash_rihs01(name)

    def _hashing_store(self) -> Typestore:
        if self._hash_store is None:
            store = get_typestore(Stores.ROS2_JAZZY)
            texts = dict(self._definitions)
            for request in [n for n in texts if n.endswith("_Request")]:
                service = request[: -len("_Request")]
                if f"{service}_Event" not in texts and f"{service}_Response" in texts:
                    service_definitions(service, texts[request], texts[f"{service}_Response"], texts)
            extra: dict[str, Any] = {}
            for ros_type, definition in texts.items():
                if ros_type in store.fielddefs:
                    continue
                extra.update(_parse(definition.text, ros_type, texts))
            store.register(extra)
            _char_as_uint8(store)
            self._hash_store = store
        return self._hash_store

    @staticmethod
    def _add_service_description(store: Typestore, name: str) -> None:
        text = f"{name}_Request request_message\n{name}_Response response_message\n{name}_Event event_message\n"
        store.register(_parse(text, name, store.fielddefs))
        _char_as_uint8(store)

    def _add_action_description(self, store: Typestore, name: str) -> None:
        for service in (f"{name}_SendGoal", f"{name}_GetResult"):
            if service not in store.fielddefs:
                self._add_service_description(store, service)
        text = "".join(
            f"{name}{suffix} {field}\n"
            for suffix, field in (
                ("_Goal", "goal"),
                ("_Result", "result"),
                ("_Feedback", "feedback"),
                ("_SendGoal", "send_goal_service"),
                ("_GetResult", "get_result_service"),
                ("_FeedbackMessage", "feedback_message"),
            )
        )
        store.register(_parse(text, name, store.fielddefs))
        _char_as_uint8(store)


_KIND_WORD = {"msg": "message", "srv": "service", "action": "action"}


def _written_defaults(text: str) -> dict[str, str]:
    """``{field: default text}`` of the fields a definition gives a default (``int32 n 5``, ``string s "a"``)."""
    out: dict[str, str] = {}
    for raw in text.splitlines():
        code = raw.split("#", 1)[0].strip() if '"' not in raw and "'" not in raw else raw.strip()
        parts = code.split(None, 2)
        if len(parts) == 3 and "=" not in parts[1] and not parts[2].startswith("="):
            out[parts[1]] = parts[2].strip()
    return out


def _literal(desc: tuple[Any, Any], text: str) -> Any:
    """A written default value as the field's Python value (numbers, bools, quoted strings, ``[a, b]``)."""
    kind, detail = desc
    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        inner, _size = detail
        items = [t.strip() for t in text.strip().strip("[]").split(",") if t.strip()]
        values = [_literal(inner, item) for item in items]
        if inner[0] == Nodetype.BASE and inner[1][0] in _NUMPY:
            return np.array(values, dtype=_NUMPY[inner[1][0]])
        return values
    base = detail[0] if kind == Nodetype.BASE else ""
    if base in ("string", "wstring"):
        value = text.strip()
        return value[1:-1] if len(value) >= 2 and value[0] == value[-1] and value[0] in "\"'" else value
    if base == "bool":
        return text.strip().lower() in ("true", "1")
    if base.startswith("float"):
        return float(text)
    return int(text, 0)


def _char_as_uint8(store: Typestore) -> None:
    """Describe ``char`` fields as ``uint8``, as rosidl's type descriptions (and so the hashes) do.

    rosidl turns a ``.msg`` ``char`` into IDL ``uint8`` before describing the type; rosbags keeps
    ``char``, which gives another hash (``service_msgs/msg/ServiceEventInfo``'s ``char[16]
    client_gid``, and every service's ``_Event`` through it).
    """
    for name, (consts, fields) in list(store.fielddefs.items()):
        fixed = [(field, _uint8_desc(desc)) for field, desc in fields]
        if fixed != list(fields):
            store.fielddefs[name] = (consts, fixed)


def _uint8_desc(desc: Any) -> Any:
    kind, detail = desc
    if kind == Nodetype.BASE and detail[0] == "char":
        return kind, ("uint8", detail[1])
    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        inner, size = detail
        return kind, (_uint8_desc(inner), size)
    return desc


def _package_of(ros_type: str) -> str:
    return ros_type.split("/", 1)[0]


def _parse(text: str, ros_type: str, own: Container[str]) -> dict[str, Any]:
    """rosbags' parse of ``text`` as ``ros_type``, keyed and resolved as rosidl names things.

    rosbags files types outside ``msg/`` under ``msg/`` (``pkg/srv/S_Request`` → ``pkg/srv/msg/…``) and
    resolves a package-relative type in a ``.srv``/``.action`` file as ``pkg/srv/msg/X`` or
    ``pkg/action/X``, where rosidl means ``pkg/msg/X``.

    Raises:
        TypesysError: the text does not parse.
    """
    out: dict[str, Any] = {}
    for name, entry in get_types_from_msg(text, ros_type).items():
        out[ros_type if name == normalize_msgtype(ros_type) else name] = _relative_to_msg(entry, own)
    return out


def _relative_to_msg(entry: Any, own: Container[str]) -> Any:
    """``entry`` with rosbags' package-relative names in srv/action files turned into ``pkg/msg/X``."""
    consts, fields = entry
    return consts, [(name, _fix_desc(desc, own)) for name, desc in fields]


def _fix_desc(desc: Any, own: Container[str]) -> Any:
    kind, detail = desc
    if kind == Nodetype.NAME:
        name = str(detail)
        parts = name.split("/")
        if name in own or len(parts) < 3 or parts[1] not in ("srv", "action"):
            return desc
        rosidl = f"{parts[0]}/{parts[1]}/{parts[-1]}"  # pkg/srv/msg/X as written: pkg/srv/X
        return kind, rosidl if rosidl in own else f"{parts[0]}/msg/{parts[-1]}"
    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        inner, size = detail
        return kind, (_fix_desc(inner, own), size)
    return desc


def load_types(root: Traversable | None = None, distro: str = "humble", paths: Sequence[str | Path] = ()) -> RosTypes:
    """The type store of ROS 2 ``distro``'s messages, costbt_interfaces and every interface package found.

    Args:
        root: the costbt_interfaces folder; default :func:`interface_root`.
        distro: ``humble`` or ``jazzy``: whose standard messages (std_msgs, geometry_msgs, …).
        paths: more interface folders (each a package, or a folder of packages), read at once; the
            folders of ``$COSTBT_INTERFACE_PATH`` and ``$AMENT_PREFIX_PATH``'s ``share/`` are read when
            one of their types is first used. A package name found twice: the first one wins
            (costbt_interfaces, then ``paths``, then the environment's).

    Raises:
        DiagnosticError: with codes of :data:`CODES`, one per problem (costbt_interfaces and ``paths``).
    """
    base = root if root is not None else interface_root()
    store = get_typestore(DISTROS[distro])
    problems: list[Diagnostic] = []
    own = scan_package(base, PACKAGE, problems)
    given = find_packages([Path(p) for p in paths], problems)
    if problems:
        raise DiagnosticError(problems)
    found = {own.name: own, **{n: p for n, p in given.items() if n != own.name}}
    for name, package in find_packages([*env_folders(), *ament_folders()], [], missing_ok=True).items():
        found.setdefault(name, package)
    for name, package in standard_packages([]).items():  # a workspace's own std_srvs wins
        found.setdefault(name, package)
    types = RosTypes(store, distro, found)
    cancel: dict[str, Definition] = {}
    cancel[CANCEL_GOAL_REQUEST] = Definition(_CANCEL_GOAL_REQUEST, f"{_CANCEL_GOAL}.srv", 1)
    cancel[CANCEL_GOAL_RESPONSE] = Definition(_CANCEL_GOAL_RESPONSE, f"{_CANCEL_GOAL}.srv", 3)
    if _EVENT_INFO in store.fielddefs:
        service_definitions(_CANCEL_GOAL, cancel[CANCEL_GOAL_REQUEST], cancel[CANCEL_GOAL_RESPONSE], cancel)
    types._register(PackageDefinitions(types=cancel, services=[_CANCEL_GOAL]), problems)
    types.load_package(own.name)
    for name in given:
        types.load_package(name)
    return types


def _referenced(entry: Any) -> set[str]:
    """The message names a parsed definition's fields refer to."""
    _consts, fields = entry
    out: set[str] = set()
    for _name, desc in fields:
        out |= _names_in(desc)
    return out


def _names_in(desc: Any) -> set[str]:
    kind, detail = desc
    if kind == Nodetype.NAME:
        return {str(detail)}
    if kind in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        inner, _size = detail
        return _names_in(inner)
    return set()


def _locate(text: str, ros_type: str) -> tuple[int, int]:
    """Line and column (1-based) of the field whose type names ``ros_type`` (by its last component)."""
    short = ros_type.rsplit("/", 1)[-1]
    for number, line in enumerate(text.splitlines(), start=1):
        code = line.split("#", 1)[0]
        tokens = code.split()
        if tokens and tokens[0].split("[", 1)[0].rsplit("/", 1)[-1] == short:
            return number, len(code) - len(code.lstrip()) + 1
    return 1, 1
