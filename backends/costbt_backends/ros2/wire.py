"""DDS topic types for ROS messages, built at run time from the rosbags definitions.

Cyclone DDS's Python API types a topic by an ``IdlStruct`` class whose *type name* is what
rmw_cyclonedds matches on (``pkg::msg::dds_::Name_``, see
:func:`costbt_backends.ros2.interfaces.dds_type_name`). rmw_cyclonedds registers its types with no
XTypes type information, and Cyclone then matches a reader and a writer by topic and type name
alone (XTypes 7.6.3.4.2). When *both* sides announce type information, though, Cyclone ignores the
names and matches only if one structure is assignable to the other: member names, member count,
nesting and extensibility must agree. A peer written without costbt's code (a hand-written
participant, another vendor's bridge) that lays the 16-byte service header out as two flat
members, names a member differently or marks its struct appendable then silently never matched
costbt, where it matches any ROS 2 node. So costbt's topics announce no type information either
(:meth:`WireTypes.create_topic`): the binding needs it to create a topic (it builds its sample
checker from it), so it is removed from the topic's type right after creation, before any reader
or writer announces it, and put back before the topic is deleted. The structure given here mirrors
the ROS definition field by field (service samples start with rmw_cyclonedds'
``cdds_request_header_t`` members ``guid``, ``seq``, flat, as they are on the wire); it is what
Cyclone checks incoming samples against, and what is announced should the removal ever be
impossible (another binding's layout: a warning says so).

The payload bytes, though, are rosbags' (:class:`costbt_backends.ros2.cdr.RosCodec`), not the
Python binding's serializer: a topic's class is a :class:`RawSample` type whose ``serialize``
returns the bytes it was made with and whose ``deserialize`` keeps the bytes received. That keeps one
serializer (the one the golden tests pin) and lets a reader meet a malformed sample as bytes it can
reject with a warning instead of an exception inside the DDS read.
"""

from __future__ import annotations

import ctypes
import itertools
import logging
from dataclasses import dataclass
from typing import Any

from cyclonedds.idl import IdlMeta, IdlStruct, make_idl_struct
from cyclonedds.idl import types as _idl_types
from cyclonedds.internal import DDS
from cyclonedds.qos import Qos
from cyclonedds.topic import Topic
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

#: rmw_cyclonedds' ``cdds_request_header_t``, as the first members of a service request or reply.
_REQUEST_HEADER: dict[str, Any] = {"guid": idl.uint64, "seq": idl.int64}

_LOG = logging.getLogger(__name__)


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
        self._serial = itertools.count(1)

    def topic_type(self, ros_type: str, request_header: bool = False) -> type[RawSample]:
        """The class of ``ros_type``'s samples (type name as rmw_cyclonedds'), cached.

        With ``request_header`` (service requests and replies) the structure starts with the
        members of rmw_cyclonedds' ``cdds_request_header_t`` (uint64 ``guid``, int64 ``seq``), as
        its payloads do: Cyclone checks received samples against the structure, so it must
        describe the header too.
        """
        key = (ros_type, request_header)
        found = self._topics.get(key)
        if found is None:
            name = dds_type_name(ros_type)
            namespace: Any = IdlMeta.__prepare__(name, (RawSample,), typename=name)
            if request_header:
                namespace["__annotations__"].update(_REQUEST_HEADER)
            namespace["__annotations__"].update(self._fields(ros_type))
            namespace["__module__"] = __name__
            suffix = "_framed_wire" if request_header else "_wire"
            made: Any = IdlMeta(_class_name(ros_type) + suffix, (RawSample,), namespace)
            self._topics[key] = found = made
        return found

    def create_topic(self, participant: Any, dds_name: str, sample_type: type[RawSample], qos: Qos) -> Topic[Any]:
        """A DDS topic of ``sample_type`` that announces no type information, as rmw_cyclonedds' topics.

        The topic's ``data_type`` is ``sample_type`` (write its samples; read them as it). Each
        call registers a type of its own with Cyclone (a subclass, same name and structure):
        Cyclone shares a registered type between the topics of a domain that use the same class,
        and a shared type whose information is gone could not make another topic.
        """
        own: Any = IdlMeta.__prepare__(sample_type.__name__, (sample_type,), typename=sample_type.__idl_typename__)
        own["__module__"] = __name__
        registered: Any = IdlMeta(f"{sample_type.__name__}_{next(self._serial)}", (sample_type,), own)
        registered.__idl__ = sample_type.__idl__  # same structure: compute the type data once per class
        return _TypelessTopic(participant, dds_name, registered, sample_type, qos)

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


class _TypelessTopic(Topic[Any]):
    """A topic whose type's XTypes information is withheld from its readers and writers."""

    def __init__(
        self, participant: Any, name: str, registered: type[RawSample], sample_type: type[RawSample], qos: Qos
    ) -> None:
        super().__init__(participant, name, registered, qos=qos)
        self.data_type = sample_type
        self._withheld = _withhold_type_information(self._ref, registered)

    def __del__(self) -> None:
        """Give the type its information back (Cyclone releases the topic's type by it), then delete."""
        withheld: _Withheld | None = getattr(self, "_withheld", None)
        if withheld is not None and getattr(self, "_ref", None) in self._entities:
            withheld.restore()
            self._withheld = None
        super().__del__()


# --- Withholding the type information of a cyclonedds-python sertype.
#
# cyclonedds-python (11.x, clayer/pysertype.c) keeps the serialized XTypes TypeInformation of a topic's
# type in its sertype, right after Cyclone's ``struct ddsi_sertype``: the Python class (a PyObject
# pointer), three bools, then ``typeinfo_ser_data`` (pointer) and ``typeinfo_ser_sz`` (uint32), then the
# type map likewise. Cyclone asks the sertype for that information whenever a reader or writer is
# created; a sertype that has none makes endpoints that match by type name, as rmw_cyclonedds' do. The
# fields are found by the class pointer and checked against the bytes the binding computed, so another
# layout is detected (and the information left in place, with a warning) rather than written over.

_POINTER = ctypes.sizeof(ctypes.c_void_p)
#: How far into the sertype to look for the class pointer (``struct ddsi_sertype`` is about 80 bytes).
_SEARCH = 512
#: Offsets from the class pointer: past it and the three bools (padded to a pointer), the info's data and size.
_INFO_DATA = 2 * _POINTER
_INFO_SIZE = 3 * _POINTER


@dataclass
class _Withheld:
    """Where a sertype's type information was, to put it back."""

    data: ctypes.c_void_p
    size: ctypes.c_uint32
    saved_data: int
    saved_size: int

    def restore(self) -> None:
        self.data.value = self.saved_data
        self.size.value = self.saved_size


def _sertype_of(ref: int) -> int | None:
    lib: Any = DDS._dll_handle
    get = lib.dds_get_entity_sertype
    get.argtypes = [ctypes.c_int32, ctypes.POINTER(ctypes.c_void_p)]
    get.restype = ctypes.c_int32
    pointer = ctypes.c_void_p()
    if get(ref, ctypes.byref(pointer)) != 0 or not pointer.value:
        return None
    return pointer.value


def _withhold_type_information(ref: int, registered: type[RawSample]) -> _Withheld | None:
    """Remove the type information from topic ``ref``'s sertype; None (and a warning) if it cannot be found."""
    info, _type_map = registered.__idl__._xt_bytedata
    base = _sertype_of(ref)
    if base is not None and info:
        for offset in range(0, _SEARCH, _POINTER):
            if ctypes.c_void_p.from_address(base + offset).value != id(registered):
                continue
            data = ctypes.c_void_p.from_address(base + offset + _INFO_DATA)
            size = ctypes.c_uint32.from_address(base + offset + _INFO_SIZE)
            if size.value == len(info) and data.value and ctypes.string_at(data.value, size.value) == info:
                withheld = _Withheld(data, size, data.value, size.value)
                size.value = 0
                data.value = None
                return withheld
    _LOG.warning(
        "%s: this cyclonedds binding's type layout is unknown; the topic announces its type information, "
        "so peers whose structure differs from costbt's mirror will not match",
        registered.__idl_typename__,
    )
    return None
