"""Golden bytes: what costbt puts on the wire for every message, request and reply.

Three independent sources agree: bytes computed by hand from the CDR rules (so a test can fail even
though rosbags is the reference), rosbags' ``serialize_cdr`` (what costbt sends), and Cyclone DDS's
own Python serializer over the IDL structure costbt announces (so the announced type matches the
bytes). Service samples add rmw_cyclonedds' request header, checked byte by byte.
"""

from __future__ import annotations

import struct
from typing import Any

import numpy as np
import pytest
from cyclonedds.idl import IdlStruct, make_idl_struct
from cyclonedds.idl import types as idl
from rosbags.typesys.base import Nodetype

from costbt_backends.ros2.cdr import MalformedSample, RequestHeader, RosCodec, frame_request, unframe_request
from costbt_backends.ros2.interfaces import (
    CANCEL_GOAL_REQUEST,
    CANCEL_GOAL_RESPONSE,
    GOAL_STATUS_ARRAY,
    RosTypes,
    dds_type_name,
)
from costbt_backends.ros2.node import service_topics, topic_name
from costbt_backends.ros2.wire import WireTypes

CDR_LE = b"\x00\x01\x00\x00"


def _string(text: str) -> bytes:
    """A CDR string: uint32 length with the NUL, the bytes, the NUL (no trailing alignment)."""
    data = text.encode() + b"\x00"
    return struct.pack("<I", len(data)) + data


def _pad(body: bytes, align: int) -> bytes:
    return body + b"\x00" * (-len(body) % align)


def _uuid(types: RosTypes, raw: bytes) -> Any:
    return types.message("unique_identifier_msgs/msg/UUID", uuid=np.frombuffer(raw, dtype=np.uint8).copy())


def _time(types: RosTypes, sec: int, nanosec: int) -> Any:
    return types.message("builtin_interfaces/msg/Time", sec=sec, nanosec=nanosec)


def _pose_stamped(types: RosTypes) -> Any:
    return types.message(
        "geometry_msgs/msg/PoseStamped",
        header=types.message("std_msgs/msg/Header", stamp=_time(types, 1, 2), frame_id="map"),
        pose=types.message(
            "geometry_msgs/msg/Pose",
            position=types.message("geometry_msgs/msg/Point", x=1.0, y=2.0, z=3.0),
            orientation=types.message("geometry_msgs/msg/Quaternion", x=0.0, y=0.0, z=0.0, w=1.0),
        ),
    )


def _samples(types: RosTypes) -> dict[str, Any]:
    """One sample of every type costbt sends or receives."""
    a = types.execute_task
    goal_id = _uuid(types, bytes(range(16)))
    kv = types.message("costbt_interfaces/msg/KeyValue", key="object", value="gear1")
    goal = types.message(a.goal, task_id="gear1", action_type="PickAndPlace", parameters=[kv])
    result = types.message(a.result, success=True, message="placed")
    feedback = types.message(a.feedback, progress=0.5, phase="moving")
    info = types.message("action_msgs/msg/GoalInfo", goal_id=goal_id, stamp=_time(types, 7, 8))
    return {
        "std_msgs/msg/Bool": types.message("std_msgs/msg/Bool", data=True),
        "geometry_msgs/msg/PoseStamped": _pose_stamped(types),
        "costbt_interfaces/msg/KeyValue": kv,
        "costbt_interfaces/msg/HumanIntention": types.message(
            "costbt_interfaces/msg/HumanIntention",
            stamp=_time(types, 3, 4),
            worker_id="human",
            task_id="rotor",
            intention=1,
        ),
        a.goal: goal,
        a.result: result,
        a.feedback: feedback,
        a.send_goal_request: types.message(a.send_goal_request, goal_id=goal_id, goal=goal),
        a.send_goal_response: types.message(a.send_goal_response, accepted=True, stamp=_time(types, 5, 6)),
        a.get_result_request: types.message(a.get_result_request, goal_id=goal_id),
        a.get_result_response: types.message(a.get_result_response, status=4, result=result),
        a.feedback_message: types.message(a.feedback_message, goal_id=goal_id, feedback=feedback),
        CANCEL_GOAL_REQUEST: types.message(CANCEL_GOAL_REQUEST, goal_info=info),
        CANCEL_GOAL_RESPONSE: types.message(CANCEL_GOAL_RESPONSE, return_code=0, goals_canceling=[info]),
        GOAL_STATUS_ARRAY: types.message(
            GOAL_STATUS_ARRAY, status_list=[types.message("action_msgs/msg/GoalStatus", goal_info=info, status=2)]
        ),
    }


SERVICE_TYPES = (
    "costbt_interfaces/action/ExecuteTask_SendGoal_Request",
    "costbt_interfaces/action/ExecuteTask_SendGoal_Response",
    "costbt_interfaces/action/ExecuteTask_GetResult_Request",
    "costbt_interfaces/action/ExecuteTask_GetResult_Response",
    CANCEL_GOAL_REQUEST,
    CANCEL_GOAL_RESPONSE,
)
ALL_TYPES = (
    "std_msgs/msg/Bool",
    "geometry_msgs/msg/PoseStamped",
    "costbt_interfaces/msg/KeyValue",
    "costbt_interfaces/msg/HumanIntention",
    "costbt_interfaces/action/ExecuteTask_Goal",
    "costbt_interfaces/action/ExecuteTask_Result",
    "costbt_interfaces/action/ExecuteTask_Feedback",
    "costbt_interfaces/action/ExecuteTask_FeedbackMessage",
    GOAL_STATUS_ARRAY,
    *SERVICE_TYPES,
)


def _to_idl(wire: WireTypes, ros_type: str, message: Any) -> IdlStruct:
    """The Cyclone IDL struct instance equal to a rosbags message (the independent serializer's input)."""
    _consts, fields = wire.types.store.fielddefs[ros_type]
    values = {name: _value(wire, desc, getattr(message, name)) for name, desc in fields}
    return wire.struct(ros_type)(**values)


def _value(wire: WireTypes, desc: tuple[Any, Any], value: Any) -> Any:
    kind, detail = desc
    if kind == Nodetype.BASE:
        return value
    if kind == Nodetype.NAME:
        return _to_idl(wire, str(detail), value)
    inner, _size = detail
    return [_value(wire, inner, v) for v in (value.tolist() if isinstance(value, np.ndarray) else value)]


# --- hand-computed bytes


def test_bool_true_is_five_bytes(types: RosTypes) -> None:
    assert RosCodec(types).encode(types.message("std_msgs/msg/Bool", data=True), "std_msgs/msg/Bool") == (
        b"\x00\x01\x00\x00\x01"
    )


def test_pose_stamped_by_hand(types: RosTypes) -> None:
    header = struct.pack("<iI", 1, 2) + _string("map")  # 16 bytes: the doubles need no padding
    body = header + struct.pack("<7d", 1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0)
    assert RosCodec(types).encode(_pose_stamped(types), "geometry_msgs/msg/PoseStamped") == CDR_LE + body


def test_human_intention_by_hand(types: RosTypes) -> None:
    message = _samples(types)["costbt_interfaces/msg/HumanIntention"]
    body = struct.pack("<iI", 3, 4) + _pad(_string("human"), 4) + _string("rotor") + b"\x01"
    assert RosCodec(types).encode(message, "costbt_interfaces/msg/HumanIntention") == CDR_LE + body


def test_goal_by_hand(types: RosTypes) -> None:
    goal = _samples(types)[types.execute_task.goal]
    body = _pad(_string("gear1"), 4) + _pad(_string("PickAndPlace"), 4)
    body += struct.pack("<I", 1) + _pad(_string("object"), 4) + _string("gear1")
    assert RosCodec(types).encode(goal, types.execute_task.goal) == CDR_LE + body


def test_feedback_message_by_hand(types: RosTypes) -> None:
    message = _samples(types)[types.execute_task.feedback_message]
    body = bytes(range(16)) + struct.pack("<f", 0.5) + _string("moving")
    assert RosCodec(types).encode(message, types.execute_task.feedback_message) == CDR_LE + body


def test_send_goal_response_by_hand(types: RosTypes) -> None:
    message = _samples(types)[types.execute_task.send_goal_response]
    body = b"\x01\x00\x00\x00" + struct.pack("<iI", 5, 6)  # bool, then Time aligned to 4
    assert RosCodec(types).encode(message, types.execute_task.send_goal_response) == CDR_LE + body


def test_cancel_response_by_hand(types: RosTypes) -> None:
    message = _samples(types)[CANCEL_GOAL_RESPONSE]
    body = b"\x00\x00\x00\x00" + struct.pack("<I", 1) + bytes(range(16)) + struct.pack("<iI", 7, 8)
    assert RosCodec(types).encode(message, CANCEL_GOAL_RESPONSE) == CDR_LE + body


# --- rosbags and Cyclone's serializer agree on every type


@pytest.mark.parametrize("ros_type", ALL_TYPES)
def test_rosbags_bytes_equal_cyclone_bytes_of_the_announced_structure(types: RosTypes, ros_type: str) -> None:
    wire = WireTypes(types)
    message = _samples(types)[ros_type]
    ours = RosCodec(types).encode(message, ros_type)
    theirs = _to_idl(wire, ros_type, message).serialize(use_version_2=False)
    assert ours == theirs


@pytest.mark.parametrize("ros_type", ALL_TYPES)
def test_round_trip(types: RosTypes, ros_type: str) -> None:
    codec = RosCodec(types)
    data = codec.encode(_samples(types)[ros_type], ros_type)
    padded = data + b"\x00" * (-len(data) % 4)  # as DDS delivers it
    assert codec.encode(codec.decode(padded, ros_type), ros_type) == data


# --- the service header


@pytest.mark.parametrize("ros_type", SERVICE_TYPES)
def test_request_header_sits_between_encapsulation_and_body(types: RosTypes, ros_type: str) -> None:
    codec = RosCodec(types)
    message = _samples(types)[ros_type]
    plain = codec.encode(message, ros_type)
    framed = codec.encode_request(RequestHeader(guid=0x0102030405060708, seq=42), message, ros_type)
    assert framed[:4] == CDR_LE
    assert framed[4:12] == bytes([8, 7, 6, 5, 4, 3, 2, 1])  # uint64 guid, little endian
    assert framed[12:20] == struct.pack("<q", 42)
    assert framed[20:] == plain[4:]
    header, decoded = codec.decode_request(framed, ros_type)
    assert header == RequestHeader(0x0102030405060708, 42)
    assert codec.encode(decoded, ros_type) == plain


@pytest.mark.parametrize("ros_type", SERVICE_TYPES)
def test_framed_bytes_equal_cyclone_bytes_of_the_framed_structure(types: RosTypes, ros_type: str) -> None:
    wire = WireTypes(types)
    message = _samples(types)[ros_type]
    header_t = make_idl_struct("hdr", "cdds_request_header_t", {"guid": idl.uint64, "seq": idl.int64})
    fields = {"cdds_request_header": header_t}
    _consts, defs = types.store.fielddefs[ros_type]
    inner = _to_idl(wire, ros_type, message)
    framed_t = make_idl_struct(
        "framed",
        dds_type_name(ros_type),
        {**fields, **{n: wire.field_type(d) for n, d in defs}},
    )
    sample = framed_t(cdds_request_header=header_t(guid=99, seq=-3), **{n: getattr(inner, n) for n, _ in defs})
    expected = sample.serialize(use_version_2=False)
    assert RosCodec(types).encode_request(RequestHeader(99, -3), message, ros_type) == expected


def test_big_endian_header_is_read_in_big_endian() -> None:
    data = b"\x00\x00\x00\x00" + struct.pack(">Qq", 5, 6) + b"\x01"
    header, payload = unframe_request(data)
    assert header == RequestHeader(5, 6)
    assert payload == b"\x00\x00\x00\x00\x01"
    assert frame_request(header, payload) == data


@pytest.mark.parametrize(
    ("data", "why"),
    [
        (b"\x00\x01\x00", "too short"),
        (b"\x00\x07\x00\x00" + b"\x00" * 16, "not plain CDR"),
    ],
)
def test_bad_service_samples_are_refused(data: bytes, why: str) -> None:
    with pytest.raises(MalformedSample, match=why):
        unframe_request(data)


@pytest.mark.parametrize(
    ("data", "why"),
    [
        (b"\x00\x01\x00\x00\x09\x00\x00\x00abc\x00", "not a valid"),  # string runs past the end
        (b"\x00\x01\x00\x00\x03\x00\x00\x00\xff\xfe\x00\x00", "not a valid"),  # not UTF-8
        (b"\x00\x01", "too short"),
        (b"\x00\x11\x00\x00\x01\x00\x00\x00\x00", "not plain CDR"),
    ],
)
def test_malformed_strings_are_refused(types: RosTypes, data: bytes, why: str) -> None:
    with pytest.raises(MalformedSample, match=why):
        RosCodec(types).decode(data, "std_msgs/msg/String")


# --- names


@pytest.mark.parametrize(
    ("ros_type", "dds"),
    [
        ("std_msgs/msg/Bool", "std_msgs::msg::dds_::Bool_"),
        ("geometry_msgs/msg/PoseStamped", "geometry_msgs::msg::dds_::PoseStamped_"),
        ("costbt_interfaces/msg/HumanIntention", "costbt_interfaces::msg::dds_::HumanIntention_"),
        ("action_msgs/srv/CancelGoal_Request", "action_msgs::srv::dds_::CancelGoal_Request_"),
        (
            "costbt_interfaces/action/ExecuteTask_SendGoal_Response",
            "costbt_interfaces::action::dds_::ExecuteTask_SendGoal_Response_",
        ),
        (
            "costbt_interfaces/action/ExecuteTask_FeedbackMessage",
            "costbt_interfaces::action::dds_::ExecuteTask_FeedbackMessage_",
        ),
    ],
)
def test_dds_type_names_follow_rmw_cyclonedds(types: RosTypes, ros_type: str, dds: str) -> None:
    assert dds_type_name(ros_type) == dds
    assert WireTypes(types).topic_type(ros_type).__idl_typename__ == dds


def test_topic_and_service_names() -> None:
    assert topic_name("/costbt/human/present") == "rt/costbt/human/present"
    assert service_topics("/costbt/execute_task/_action/send_goal") == (
        "rq/costbt/execute_task/_action/send_goalRequest",
        "rr/costbt/execute_task/_action/send_goalReply",
    )


@pytest.mark.parametrize("name", ["relative", "/trailing/", "//double", "/9starts_with_digit", "/has space", ""])
def test_names_must_be_absolute_ros_names(name: str) -> None:
    with pytest.raises(ValueError, match="absolute ROS 2 name"):
        topic_name(name)


def test_the_status_array_codec_is_rosbags_byte_for_byte(types: RosTypes) -> None:
    """The direct status-array writer and reader agree with the generic serializer, for 0..40 goals."""
    import random

    from costbt_backends.ros2.action_common import uuid_message
    from costbt_backends.ros2.cdr import MalformedSample, decode_status_array, encode_status_array

    rng = random.Random(7)
    for count in (0, 1, 2, 3, 7, 40):
        entries = [
            (rng.randbytes(16), rng.randint(-(2**31), 2**31 - 1), rng.randint(0, 2**32 - 1), rng.randint(0, 6))
            for _ in range(count)
        ]
        message = types.message(
            "action_msgs/msg/GoalStatusArray",
            status_list=[
                types.message(
                    "action_msgs/msg/GoalStatus",
                    goal_info=types.message(
                        "action_msgs/msg/GoalInfo",
                        goal_id=uuid_message(types, gid),
                        stamp=types.message("builtin_interfaces/msg/Time", sec=sec, nanosec=ns),
                    ),
                    status=status,
                )
                for gid, sec, ns, status in entries
            ],
        )
        generic = bytes(types.store.serialize_cdr(message, "action_msgs/msg/GoalStatusArray"))
        assert encode_status_array(entries) == generic
        assert decode_status_array(generic + b"\x00" * (-len(generic) % 4)) == entries
        big = bytes(types.store.serialize_cdr(message, "action_msgs/msg/GoalStatusArray", little_endian=False))
        assert decode_status_array(big) == entries
    with pytest.raises(MalformedSample, match="does not fit"):
        decode_status_array(encode_status_array(entries)[:-3])
