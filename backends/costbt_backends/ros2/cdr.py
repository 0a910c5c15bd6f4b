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

__all__ = ["MalformedSample", "RequestHeader", "RosCodec", "frame_request", "unframe_request"]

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
