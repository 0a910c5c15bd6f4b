"""Topics and services over loopback DDS, as a ROS 2 node on rmw_cyclonedds would see them."""

from __future__ import annotations

import struct
import threading
from collections.abc import Callable
from typing import Any

import pytest
from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication
from cyclonedds.builtin_types import DcpsEndpoint
from cyclonedds.domain import DomainParticipant
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from ros2_waits import WAIT, MakeNode, wait_until

from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.interfaces import RosTypes
from costbt_backends.ros2.node import Ros2Node, ServiceUnavailable, domain_id_from_env
from costbt_backends.ros2.wire import WireTypes


class Inbox:
    """Collects callback values and lets a test wait for a count of them."""

    def __init__(self) -> None:
        self.items: list[Any] = []
        self._cond = threading.Condition()

    def __call__(self, item: Any) -> None:
        with self._cond:
            self.items.append(item)
            self._cond.notify_all()

    def wait_for(self, count: int, timeout: float = WAIT) -> list[Any]:
        with self._cond:
            self._cond.wait_for(lambda: len(self.items) >= count, timeout)
            return list(self.items)


def _wait_matched(check: Callable[[], int]) -> None:
    assert wait_until(check, step=0.01), "endpoints did not match"


def test_bool_over_loopback(make_node: MakeNode, types: RosTypes) -> None:
    robot, tree = make_node("robot"), make_node("tree")
    inbox = Inbox()
    sub = tree.subscription("/costbt/human/present", "std_msgs/msg/Bool", inbox)
    pub = robot.publisher("/costbt/human/present", "std_msgs/msg/Bool")
    _wait_matched(pub.matched)
    _wait_matched(sub.matched)
    pub.publish(types.message("std_msgs/msg/Bool", data=True))
    pub.publish(types.message("std_msgs/msg/Bool", data=False))
    assert [m.data for m in inbox.wait_for(2)] == [True, False]


def test_wire_names_as_a_ros_node_sees_them(make_node: MakeNode, domain: int, types: RosTypes) -> None:
    """A plain DDS participant sees topic rt/…, type std_msgs::msg::dds_::Bool_, XCDR1 bytes."""
    node = make_node("robot")
    pub = node.publisher("/costbt/human/present", "std_msgs/msg/Bool", ros_qos.SENSOR_DATA)
    plain = DomainParticipant(domain)
    try:
        seen = Inbox()
        builtin = BuiltinDataReader(plain, BuiltinTopicDcpsPublication)
        other = WireTypes(types).struct("std_msgs/msg/Bool")
        reader = DataReader(plain, Topic(plain, "rt/costbt/human/present", other), qos=ros_qos.SENSOR_DATA.to_dds())
        _wait_matched(pub.matched)
        found: list[DcpsEndpoint] = []
        for _ in range(int(WAIT / 0.01)):
            found = [p for p in builtin.take(N=64) if p.topic_name == "rt/costbt/human/present"]
            if found:
                break
            threading.Event().wait(0.01)
        assert found and found[0].type_name == "std_msgs::msg::dds_::Bool_"
        pub.publish(types.message("std_msgs/msg/Bool", data=True))
        for _ in range(int(WAIT / 0.01)):
            got = reader.take(N=1)
            if got:
                seen(got[0])
                break
            threading.Event().wait(0.01)
        assert [s.data for s in seen.items] == [True]
    finally:
        plain.__del__()


def test_sensor_data_qos_is_best_effort_keep_last_5() -> None:
    qos = ros_qos.SENSOR_DATA.to_dds()
    text = repr(qos)
    assert "BestEffort" in text and "KeepLast(depth=5)" in text and "Volatile" in text
    status = repr(ros_qos.ACTION_STATUS.to_dds())
    assert "TransientLocal" in status and "KeepLast(depth=1)" in status and "Reliable" in status
    assert "use_cdrv0_representation=True" in repr(ros_qos.DEFAULT.to_dds())
    assert "use_xcdrv2_representation=False" in repr(ros_qos.DEFAULT.to_dds())


def test_malformed_sample_is_dropped_with_a_warning(make_node: MakeNode, types: RosTypes) -> None:
    warnings = Inbox()
    tree = make_node("tree", warn=warnings)
    robot = make_node("robot")
    inbox = Inbox()
    tree.subscription("/costbt/note", "std_msgs/msg/String", inbox)
    pub = robot.publisher("/costbt/note", "std_msgs/msg/String")
    _wait_matched(pub.matched)
    pub.publish_raw(b"\x00\x01\x00\x00" + struct.pack("<I", 3) + b"\xff\xfe\x00")  # not UTF-8
    pub.publish(types.message("std_msgs/msg/String", data="fine"))
    assert [m.data for m in inbox.wait_for(1)] == ["fine"]
    (line,) = warnings.wait_for(1)
    assert line.startswith("/costbt/note: dropped a sample: not a valid std_msgs/msg/String")


def test_a_raising_callback_becomes_a_warning(make_node: MakeNode, types: RosTypes) -> None:
    warnings = Inbox()
    tree = make_node("tree", warn=warnings)
    robot = make_node("robot")

    def boom(_message: Any) -> None:
        raise RuntimeError("bug in a callback")

    tree.subscription("/x", "std_msgs/msg/Bool", boom)
    pub = robot.publisher("/x", "std_msgs/msg/Bool")
    _wait_matched(pub.matched)
    pub.publish(types.message("std_msgs/msg/Bool", data=True))
    assert warnings.wait_for(1) == ["/x: callback failed: RuntimeError: bug in a callback"]


def _echo_service(node: Ros2Node, types: RosTypes) -> Inbox:
    """A get_result-typed service answering status = the request's first UUID byte; returns the requests seen."""
    a = types.execute_task
    seen = Inbox()

    def handle(request: Any, reply: Callable[[object], None]) -> None:
        seen(request)
        result = types.message(a.result, success=True, message="echo")
        reply(types.message(a.get_result_response, status=int(request.goal_id.uuid[0]), result=result))

    node.service("/echo", a.get_result_request, a.get_result_response, handle)
    return seen


def _request(types: RosTypes, first: int) -> Any:
    import numpy as np

    uuid = types.message("unique_identifier_msgs/msg/UUID", uuid=np.array([first] + [0] * 15, dtype=np.uint8))
    return types.message(types.execute_task.get_result_request, goal_id=uuid)


def test_service_call_and_header_echo(make_node: MakeNode, types: RosTypes) -> None:
    server, caller = make_node("server"), make_node("caller")
    seen = _echo_service(server, types)
    a = types.execute_task
    client = caller.client("/echo", a.get_result_request, a.get_result_response)
    assert client.wait_for_service(WAIT)
    assert client.call(_request(types, 3), timeout=WAIT).status == 3
    assert client.call(_request(types, 5), timeout=WAIT).status == 5
    assert len(seen.items) == 2


def test_replies_go_to_the_client_that_asked(make_node: MakeNode, types: RosTypes) -> None:
    server, caller = make_node("server"), make_node("caller")
    _echo_service(server, types)
    a = types.execute_task
    first = caller.client("/echo", a.get_result_request, a.get_result_response)
    second = caller.client("/echo", a.get_result_request, a.get_result_response)
    assert first.guid != second.guid
    assert first.wait_for_service(WAIT) and second.wait_for_service(WAIT)
    one = first.call_async(_request(types, 1))
    two = second.call_async(_request(types, 2))
    assert one.result(timeout=WAIT).status == 1
    assert two.result(timeout=WAIT).status == 2


def test_service_absent_times_out(make_node: MakeNode, types: RosTypes) -> None:
    caller = make_node("caller")
    a = types.execute_task
    client = caller.client("/nobody", a.get_result_request, a.get_result_response)
    assert not client.wait_for_service(0.2)
    with pytest.raises(ServiceUnavailable, match="/nobody: no response within 0.2 s"):
        client.call(_request(types, 1), timeout=0.2)


def test_ros_domain_id_is_honoured(domain: int, types: RosTypes, monkeypatch: pytest.MonkeyPatch) -> None:
    assert domain_id_from_env() == domain
    here = Ros2Node("here", types=types)
    elsewhere = Ros2Node("elsewhere", types=types, domain_id=(domain + 1) % 233)
    also_here = Ros2Node("also_here", types=types)
    try:
        assert here.domain_id == domain and also_here.domain_id == domain
        pub = here.publisher("/d", "std_msgs/msg/Bool")
        far = elsewhere.subscription("/d", "std_msgs/msg/Bool", Inbox())
        near = also_here.subscription("/d", "std_msgs/msg/Bool", Inbox())
        _wait_matched(near.matched)
        assert pub.matched() == 1 and far.matched() == 0
    finally:
        for node in (here, elsewhere, also_here):
            node.close()


@pytest.mark.parametrize(("value", "expected"), [("", 0), (" 7 ", 7), ("232", 232)])
def test_domain_id_from_env(monkeypatch: pytest.MonkeyPatch, value: str, expected: int) -> None:
    monkeypatch.setenv("ROS_DOMAIN_ID", value)
    assert domain_id_from_env() == expected


@pytest.mark.parametrize(("value", "why"), [("x", "not an integer"), ("233", "outside 0..232"), ("-1", "outside")])
def test_bad_domain_id(monkeypatch: pytest.MonkeyPatch, value: str, why: str) -> None:
    monkeypatch.setenv("ROS_DOMAIN_ID", value)
    with pytest.raises(ValueError, match=why):
        domain_id_from_env()


def test_one_topic_name_one_type(make_node: MakeNode) -> None:
    node = make_node()
    node.publisher("/t", "std_msgs/msg/Bool")
    with pytest.raises(ValueError, match="rt/t is already used with another type than std_msgs/msg/String"):
        node.publisher("/t", "std_msgs/msg/String")


def test_endpoint_ids_look_like_rmw_cyclonedds(make_node: MakeNode) -> None:
    node = make_node()
    first, second = node.next_endpoint_id(), node.next_endpoint_id()
    assert first.count(".") == 15 and first.endswith(".0.0.0.1") and second.endswith(".0.0.0.2")
    assert first.split(".")[:12] == second.split(".")[:12]
