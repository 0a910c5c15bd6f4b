"""CDR payloads as rmw_cyclonedds puts them on the wire.

A ROS 2 sample is XCDR1 (plain CDR): the 4-byte encapsulation header ``00 01 00 00`` (CDR, little
endian; ``00 00`` is big endian) and the message body, serialized by rosbags' type store.
rmw_cyclonedds pads every sample with zeros to a multiple of 4 bytes (``serdata_rmw::resize``),
as Cyclone's Python writer also does, and readers ignore the padding.

Service requests and replies carry rmw_cyclonedds' ``cdds_request_header_t`` between the
encapsulation header and the body: ``uint64 guid`` (the client's request-writer instance handle,
which identifies the client) and ``int64 seq`` (the request's sequence number), both in the sample's
byte order (``Serialization.cpp``, ``serialize(..., cdds_request_wrapper_t)``). The service echoes
the header in its reply; a client keeps only replies whose ``guid`` is its own.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass

from rosbags.serde import SerdeError

from costbt_backends.ros2.interfaces import RosTypes

__all__ = [
    "MalformedSample",
    "RequestHeader",
    "RosCodec",
    "StatusEntry",
    "decode_status_array",
    "encode_status_array",
    "frame_request",
    "unframe_request",
]

#: Encapsulation header of plain CDR, little endian (what rmw_cyclonedds writes on x86 and ARM).
CDR_LE = b"\x00\x01\x00\x00"
#: Encapsulation header of plain CDR, big endian.
CDR_BE = b"\x00\x00\x00\x00"
_HEADER_LE = struct.Struct("<Qq")
_HEADER_BE = struct.Struct(">Qq")
REQUEST_HEADER_SIZE = _HEADER_LE.size


class MalformedSample(ValueError):
    """A payload that is not a valid CDR sample of the expected type (the message says why)."""


@dataclass(frozen=True)
class RequestHeader:
    """rmw_cyclonedds' service header: which client (``guid``) and which of its requests (``seq``)."""

    guid: int
    seq: int


def frame_request(header: RequestHeader, payload: bytes) -> bytes:
    """``payload`` (a CDR sample with its encapsulation header) with ``header`` inserted after it."""
    encapsulation = payload[:4]
    packer = _HEADER_BE if encapsulation[1] == 0 else _HEADER_LE
    return encapsulation + packer.pack(header.guid & 0xFFFF_FFFF_FFFF_FFFF, header.seq) + payload[4:]


def unframe_request(data: bytes) -> tuple[RequestHeader, bytes]:
    """Split a request or reply into its header and the plain CDR sample.

    Raises:
        MalformedSample: too short, or not plain CDR.
    """
    if len(data) < 4 + REQUEST_HEADER_SIZE:
        raise MalformedSample(f"{len(data)} bytes is too short for a service sample")
    encapsulation = data[:4]
    _check_encapsulation(encapsulation)
    unpacker = _HEADER_BE if encapsulation[1] == 0 else _HEADER_LE
    guid, seq = unpacker.unpack_from(data, 4)
    return RequestHeader(guid, seq), encapsulation + data[4 + REQUEST_HEADER_SIZE :]


def _check_encapsulation(encapsulation: bytes) -> None:
    if encapsulation[0] != 0 or encapsulation[1] not in (0, 1):
        raise MalformedSample(f"encapsulation {encapsulation.hex()} is not plain CDR (XCDR1)")


class RosCodec:
    """Serializes ROS messages (rosbags dataclasses) to CDR bytes and back, by ROS type name."""

    def __init__(self, types: RosTypes) -> None:
        """Use the type store of ``types``."""
        self.types = types

    def encode(self, message: object, ros_type: str) -> bytes:
        """``message`` as a little-endian CDR sample, encapsulation header included, unpadded."""
        return bytes(self.types.store.serialize_cdr(message, ros_type))

    def decode(self, data: bytes, ros_type: str) -> object:
        """The message in CDR sample ``data`` (trailing padding allowed).

        Raises:
            MalformedSample: the bytes are not a valid sample of ``ros_type``.
        """
        if len(data) < 4:
            raise MalformedSample(f"{len(data)} bytes is too short for a CDR sample")
        _check_encapsulation(data[:4])
        try:
            return self.types.store.deserialize_cdr(data, ros_type)
        except (SerdeError, struct.error, ValueError, IndexError, UnicodeDecodeError) as exc:
            raise MalformedSample(f"not a valid {ros_type}: {exc}") from None

    def encode_request(self, header: RequestHeader, message: object, ros_type: str) -> bytes:
        """A service request or reply: ``message`` with rmw_cyclonedds' request header."""
        return frame_request(header, self.encode(message, ros_type))

    def decode_request(self, data: bytes, ros_type: str) -> tuple[RequestHeader, object]:
        """The header and message of a service request or reply.

        Raises:
            MalformedSample: the bytes are not a valid request or reply of ``ros_type``.
        """
        header, payload = unframe_request(data)
        return header, self.decode(payload, ros_type)


#: One goal's entry of an ``action_msgs/msg/GoalStatusArray``: goal id (16 bytes), stamp seconds and
#: nanoseconds, status.
StatusEntry = tuple[bytes, int, int, int]


def encode_status_array(entries: list[StatusEntry]) -> bytes:
    """An ``action_msgs/msg/GoalStatusArray`` sample (little endian), written directly.

    The status topic carries every goal the server keeps (rcl_action keeps ended goals until their
    results expire) and is republished on each state change; through the generic serializer a
    256-goal array cost ~2 ms per write. The layout is plain CDR: the sequence length, then per
    entry the UUID's 16 octets, ``int32 sec`` and ``uint32 nanosec`` (each aligned to 4 from the
    start of the body) and the ``int8`` status. Equal, byte for byte, to rosbags' serialization.
    """
    out = bytearray(CDR_LE)
    out += struct.pack("<I", len(entries))
    for goal_id, sec, nanosec, status in entries:
        out += goal_id
        out += b"\x00" * (-(len(out) - 4) % 4)
        out += _TIME_STATUS.pack(sec, nanosec, status)
    return bytes(out)


def decode_status_array(data: bytes) -> list[StatusEntry]:
    """The entries of an ``action_msgs/msg/GoalStatusArray`` sample (either byte order; padding allowed).

    Raises:
        MalformedSample: too short for what it announces, or not plain CDR.
    """
    if len(data) < 8:
        raise MalformedSample(f"{len(data)} bytes is too short for a status array")
    _check_encapsulation(data[:4])
    little = data[1] == 1
    count_format, time_format = ("<I", _TIME_STATUS) if little else (">I", _TIME_STATUS_BE)
    (count,) = struct.unpack_from(count_format, data, 4)
    entries: list[StatusEntry] = []
    offset = 8
    try:
        for _ in range(count):
            goal_id = bytes(data[offset : offset + 16])
            if len(goal_id) != 16:
                raise struct.error("short goal id")
            offset += 16
            offset += -(offset - 4) % 4
            sec, nanosec, status = time_format.unpack_from(data, offset)
            offset += time_format.size
            entries.append((goal_id, sec, nanosec, status))
    except struct.error:
        raise MalformedSample(f"a status array of {count} goal(s) does not fit in {len(data)} bytes") from None
    return entries


_TIME_STATUS = struct.Struct("<iIb")
_TIME_STATUS_BE = struct.Struct(">iIb")
