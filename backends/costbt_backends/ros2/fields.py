"""Message fields by dotted path, and port values converted to a field's ROS type and back.

A port value (a literal's text, or a blackboard value) becomes a field value by the field's base
type: integers (``int8`` … ``uint64``, ``byte``, ``char``), floats (``float32``, ``float64``),
``bool`` (``true``/``false``/``1``/``0``, any case) and strings (``string``, ``wstring``). An array
or sequence of a base type takes a list, or text split at ``;`` (BehaviorTree.CPP's way of writing
vectors: ``1;2;3``); numeric arrays become the numpy arrays rosbags serializes, a fixed-size array
must get exactly its size. A field that is a whole message (a ``geometry_msgs/msg/PoseStamped``
goal) takes a message of that type as it is (another leaf's output), or a mapping of its fields (a
blackboard entry from a scenario's ``blackboard:`` or a served tree's JSON payload, or YAML flow text
such as ``{header: {frame_id: map}, pose: {position: {x: 2.0}}}``): the message starts at its ROS
defaults and each field given is set, nested mappings for nested messages, lists for arrays of
messages. Going the other way (a result field to an output port), numpy arrays
become lists and numpy scalars Python numbers; a nested message is written as it is.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np
import yaml

if TYPE_CHECKING:
    from costbt_backends.ros2.interfaces import RosTypes

__all__ = [
    "BASE_TYPES",
    "FieldLike",
    "convert",
    "get_path",
    "message_value",
    "port_value",
    "set_path",
]

_INTS = ("int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64", "byte", "char")
_FLOATS = ("float32", "float64")
_STRINGS = ("string", "wstring")
#: Every ROS base type a port value can be converted to, with its numpy dtype (None: a Python list).
BASE_TYPES: dict[str, str | None] = {
    **{t: ("uint8" if t in ("byte", "char") else t) for t in _INTS},
    **{t: t for t in _FLOATS},
    "bool": "bool",
    **{t: None for t in _STRINGS},
}
_BOUNDED = re.compile(r"<=\d+$")
_FIXED = re.compile(r"\[(\d+)\]$")


class FieldLike(Protocol):
    """What conversion needs of a field (``interfaces.FieldInfo`` has it)."""

    @property
    def name(self) -> str: ...
    @property
    def ros_type_text(self) -> str: ...
    @property
    def base(self) -> str | None: ...
    @property
    def is_array(self) -> bool: ...


def _bare(base: str) -> str:
    """``string<=10`` → ``string``."""
    return _BOUNDED.sub("", base)


def _scalar(text_or_value: object, base: str) -> Any:
    base = _bare(base)
    value = text_or_value
    if base in _STRINGS:
        return value if isinstance(value, str) else str(value)
    if base == "bool":
        if isinstance(value, bool | np.bool_):
            return bool(value)
        if isinstance(value, int | np.integer) and int(value) in (0, 1):
            return bool(value)
        text = str(value).strip().lower()
        if text in ("true", "1"):
            return True
        if text in ("false", "0"):
            return False
        raise ValueError(f"{value!r} is not a bool (true or false)")
    if base in _FLOATS:
        if isinstance(value, bool):
            raise ValueError(f"{value!r} is not a number")
        try:
            return float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise ValueError(f"{value!r} is not a number") from None
    if base in _INTS:
        if isinstance(value, bool):
            raise ValueError(f"{value!r} is not an integer")
        if isinstance(value, float | np.floating):
            if not float(value).is_integer():
                raise ValueError(f"{value!r} is not an integer")
            number = int(value)
        else:
            try:
                number = int(str(value).strip(), 0) if isinstance(value, str) else int(value)  # type: ignore[call-overload]
            except (TypeError, ValueError):
                raise ValueError(f"{value!r} is not an integer") from None
        info = np.iinfo(BASE_TYPES[base])  # type: ignore[arg-type]
        if not info.min <= number <= info.max:
            raise ValueError(f"{number} is outside {base}'s range {info.min}..{info.max}")
        return number
    raise ValueError(f"a {base} field cannot take a port value")


def convert(value: object, field: FieldLike) -> Any:
    """``value`` as a value of ``field`` (see the module docstring).

    Raises:
        ValueError: it does not convert (the message says why), or the field is not of a base type.
    """
    base = field.base
    if base is None or _bare(base) not in BASE_TYPES:
        raise ValueError(f"{field.name} is a {field.ros_type_text}, which a port value cannot set")
    if not field.is_array:
        return _scalar(value, base)
    if isinstance(value, str):
        items: list[object] = [] if value.strip() == "" else [part.strip() for part in value.split(";")]
    elif isinstance(value, list | tuple | np.ndarray):
        items = list(value)
    else:
        items = [value]
    converted = [_scalar(item, base) for item in items]
    fixed = _FIXED.search(field.ros_type_text)
    if fixed is not None and len(converted) != int(fixed.group(1)):
        raise ValueError(
            f"{field.name} is a {field.ros_type_text}: it needs {fixed.group(1)} values, got {len(converted)}"
        )
    dtype = BASE_TYPES[_bare(base)]
    return converted if dtype is None else np.array(converted, dtype=dtype)


def message_value(types: RosTypes, value: object, message_type: str) -> Any:
    """``value`` as a message of ``message_type`` (see the module docstring).

    Raises:
        ValueError: not a message of that type, nor a mapping (or YAML flow text of one) of its fields;
            a field it names does not exist (the message lists those that do), or a value does not convert.
    """
    given_type = getattr(value, "__msgtype__", None)
    if given_type == message_type:
        return value
    if given_type is not None:
        raise ValueError(f"a {given_type} is not a {message_type}")
    if isinstance(value, str):
        try:
            value = yaml.safe_load(value) if value.strip() else {}
        except yaml.YAMLError as exc:
            raise ValueError(f"{value!r} is not a mapping of {message_type}'s fields: {exc}") from None
    if not isinstance(value, dict):
        raise ValueError(f"{value!r} is not a {message_type} nor a mapping of its fields")
    message = types.default(message_type)
    fields = {f.name: f for f in types.fields(message_type)}
    for name, item in value.items():
        info = fields.get(str(name))
        if info is None:
            raise ValueError(f"{message_type} has no field {name!r}; its fields: {', '.join(fields) or 'none'}")
        if info.message is None:
            converted = convert(item, info)
        elif not info.is_array:
            converted = message_value(types, item, info.message)
        else:
            items = item if isinstance(item, list | tuple) else [item]
            converted = [message_value(types, element, info.message) for element in items]
        setattr(message, info.name, converted)
    return message


def get_path(message: Any, path: str) -> Any:
    """The value of the field at dotted ``path`` in ``message``."""
    value = message
    for part in path.split("."):
        value = getattr(value, part)
    return value


def set_path(message: Any, path: str, value: Any) -> None:
    """Set the field at dotted ``path`` in ``message`` to ``value``."""
    *parents, last = path.split(".")
    target = message
    for part in parents:
        target = getattr(target, part)
    setattr(target, last, value)


def port_value(value: Any) -> Any:
    """A field value as a blackboard value: numpy arrays → lists, numpy scalars → Python numbers."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, list):
        return [port_value(v) for v in value]
    return value
