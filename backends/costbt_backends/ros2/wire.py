"""DDS topic types for ROS messages, built at run time from the rosbags definitions.

Cyclone DDS's Python API types a topic by an ``IdlStruct`` class whose *type name* is what discovery
matches on. rmw_cyclonedds registers its types with no XTypes type information, so a remote ROS 2
endpoint matches by type name alone (``pkg::msg::dds_::Name_``, see
:func:`costbt_backends.ros2.interfaces.dds_type_name`); the structure given here mirrors the ROS
definition field by field, so the type information this side announces is the true one too.

The payload bytes, though, are rosbags' (:class:`costbt_backends.ros2.cdr.RosCodec`), not the
Python binding's serializer: a topic's class is a :class:`RawSample` type whose ``serialize``
returns the bytes it was made with and whose ``deserialize`` keeps the bytes received. That keeps one
serializer (the one the golden tests pin) and lets a reader meet a malformed sample as bytes it can
reject with a warning instead of an exception inside the DDS read.
"""

from __future__ import annotations

from typing import Any

from cyclonedds.idl import IdlMeta, IdlStruct, make_idl_struct
from cyclonedds.idl import types as _idl_types
from rosbags.typesys.base import Nodetype

from costbt_backends.ros2.interfaces import RosTypes, dds_type_name

__all__ = ["RawSample", "WireTypes"]

#: cyclonedds' IDL type constructors (``array[T, n]``, …), untyped for mypy (they are indexable classes).
idl: Any = _idl_types

#: ROS base types → IDL types, as rosidl maps them (``byte`` is octet, ``char`` is uint8).
_BASE: dict[str, Any] = {
    "bool": bool,
    "byte": idl.byte,
    "char": idl.uint8,
    "int8": idl.int8,
    "uint8": idl.uint8,
    "int16": idl.int16,
    "uint16": idl.uint16,
    "int32": idl.int32,
    "uint32": idl.uint32,
    "int64": idl.int64,
    "uint64": idl.uint64,
    "float32": idl.float32,
    "float64": idl.float64,
}


#: Cache key of the request header struct (not a ROS type name).
_REQUEST_HEADER = "<cdds_request_header_t>"


class RawSample(IdlStruct):
    """Base of the topic classes: a sample that is just its CDR bytes.

    Subclasses are made by :meth:`WireTypes.topic_type`; create samples with :meth:`of`.
    """

    @classmethod
    def of(cls, payload: bytes) -> RawSample:
        """A sample of this topic type carrying ``payload`` (CDR, encapsulation header included)."""
        sample = cls.__new__(cls)
        sample.__dict__["_payload"] = payload
        return sample

    @property
    def payload(self) -> bytes:
        """The CDR bytes (as written, or as received with the writer's padding)."""
        return self.__dict__["_payload"]  # type: ignore[no-any-return]

    def serialize(self, buffer: Any = None, endianness: Any = None, use_version_2: bool | None = None) -> bytes:
        """The bytes as they are (the DataWriter pads them to a multiple of 4)."""
        return self.payload

    @classmethod
    def deserialize(cls, data: bytes, has_header: bool = True, use_version_2: bool | None = None) -> RawSample:
        """Keep the received bytes; decoding is the reader's job (so a bad sample cannot raise here)."""
        return cls.of(bytes(data))

    @classmethod
    def deserialize_key(cls, data: bytes, has_header: bool = True, use_version_2: bool | None = None) -> RawSample:
        """ROS 2 types have no key: a dispose or unregister carries nothing to decode."""
        return cls.of(b"")


class WireTypes:
    """Builds (once per ROS type) the IDL mirror structs and the raw topic classes."""

    def __init__(self, types: RosTypes) -> None:
        """Mirror the types of ``types``' store."""
        self.types = types
        self._structs: dict[str, type[IdlStruct]] = {}
        self._topics: dict[tuple[str, bool], type[RawSample]] = {}

    def topic_type(self, ros_type: str, request_header: bool = False) -> type[RawSample]:
        """The class to create a DDS topic of ``ros_type`` with (type name as rmw_cyclonedds'), cached.

        With ``request_header`` (service requests and replies) the structure starts with
        rmw_cyclonedds' ``cdds_request_header_t`` (uint64 guid, int64 seq), as its payloads do:
        Cyclone checks written samples against the structure, so it must describe the header too.
        """
        key = (ros_type, request_header)
        found = self._topics.get(key)
        if found is None:
            name = dds_type_name(ros_type)
            namespace: Any = IdlMeta.__prepare__(name, (RawSample,), typename=name)
            if request_header:
                namespace["__annotations__"]["cdds_request_header"] = self._request_header()
            namespace["__annotations__"].update(self._fields(ros_type))
            namespace["__module__"] = __name__
            suffix = "_framed_wire" if request_header else "_wire"
            made: Any = IdlMeta(_class_name(ros_type) + suffix, (RawSample,), namespace)
            self._topics[key] = found = made
        return found

    def _request_header(self) -> type[IdlStruct]:
        found = self._structs.get(_REQUEST_HEADER)
        if found is None:
            found = make_idl_struct(
                "cdds_request_header_t", "cdds_request_header_t", {"guid": idl.uint64, "seq": idl.int64}
            )
            self._structs[_REQUEST_HEADER] = found
        return found

    def struct(self, ros_type: str) -> type[IdlStruct]:
        """The IDL struct mirroring ``ros_type`` (a dataclass, used for nested fields), cached."""
        found = self._structs.get(ros_type)
        if found is None:
            found = make_idl_struct(_class_name(ros_type), dds_type_name(ros_type), self._fields(ros_type))
            self._structs[ros_type] = found
        return found

    def _fields(self, ros_type: str) -> dict[str, Any]:
        _consts, fields = self.types.store.fielddefs[ros_type]
        return {name: self.field_type(desc) for name, desc in fields}

    def field_type(self, desc: tuple[Any, Any]) -> Any:
        """The IDL type of one rosbags field description (base, nested message, array or sequence)."""
        kind, detail = desc
        if kind == Nodetype.BASE:
            base, bound = detail
            if base == "string":
                return idl.bounded_str[bound] if bound else str
            if base == "wstring":
                raise TypeError("wstring fields are not supported by costbt's ROS 2 transport")
            return _BASE[base]
        if kind == Nodetype.NAME:
            return self.struct(str(detail))
        inner, size = detail
        element = self.field_type(inner)
        if kind == Nodetype.ARRAY:
            return idl.array[element, size]
        return idl.sequence[element, size] if size else idl.sequence[element]


def _class_name(ros_type: str) -> str:
    return ros_type.replace("/", "__")
