"""costbt's transport against ROS 2 peers that share no code with it (tests/ros2/peers), over loopback DDS.

The peers are plain Cyclone DDS participants written from the interface definitions: their
request/reply structs carry rmw_cyclonedds' 16-byte header as two flat members, and they announce
XTypes type information as any hand-written participant does. costbt must match them as a ROS 2
node on rmw_cyclonedds does (by topic and type name; rmw announces no type information), and what
each side decodes must be what the other meant.
"""

from __future__ import annotations

import subprocess
import sys
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication, BuiltinTopicDcpsSubscription
from peers import idl
from peers.action import FIBONACCI, fibonacci
from peers.action import ActionClient as PeerActionClient
from peers.action import ActionServer as PeerActionServer
from peers.dds import SENSOR_DATA, Peer
from peers.service import Reply as PeerReply
from peers.service import ServiceClient as PeerServiceClient
from peers.service import ServiceServer as PeerServiceServer
from peers.topics import Publisher as PeerPublisher
from peers.topics import Subscriber as PeerSubscriber
from ros2_waits import WAIT, MakeNode, wait_until

from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.action_client import ActionClient
from costbt_backends.ros2.action_common import GoalStatus
from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.interfaces import RosTypes, load_types

HERE = Path(__file__).resolve().parent
PEER_INTERFACES = HERE / "peers" / "interfaces"
ACTION = "/costbt/execute_task"
TRIGGER = "std_srvs/srv/Trigger"
FIBONACCI_TYPE = "example_interfaces/action/Fibonacci"


@pytest.fixture(scope="module")
def types(interfaces_dir: Path) -> RosTypes:
    """costbt's interfaces plus std_srvs/srv/Trigger and example_interfaces/action/Fibonacci (the peers' copies)."""
    return load_types(interfaces_dir, paths=[PEER_INTERFACES])


@pytest.fixture()
def peer(domain: int) -> Iterator[Peer]:
    """An independent participant on the test's domain."""
    made = Peer(domain)
    yield made
    made.close()


class Inbox:
    """Collects callback values; a test waits for a count of them."""

    def __init__(self) -> None:
        self.items: list[Any] = []
        self._cond = threading.Condition()

    def __call__(self, *item: Any) -> None:
        with self._cond:
            self.items.append(item[0] if len(item) == 1 else item)
            self._cond.notify_all()

    def wait_for(self, count: int, timeout: float = WAIT) -> list[Any]:
        with self._cond:
            self._cond.wait_for(lambda: len(self.items) >= count, timeout)
            return list(self.items)


def _goal(types: RosTypes, task_id: str, action_type: str = "PickAndPlace", **parameters: str) -> Any:
    a = types.execute_task
    pairs = [types.message("costbt_interfaces/msg/KeyValue", key=k, value=v) for k, v in parameters.items()]
    return types.message(a.goal, task_id=task_id, action_type=action_type, parameters=pairs)


# --- the defect: structures announced by both sides had to be assignable, so flat-header peers got 0 matches


def test_costbt_client_matches_a_flat_header_service_peer(make_node: MakeNode, peer: Peer, types: RosTypes) -> None:
    """Regression: costbt's request struct nested the header; the peer's is flat, as rmw lays it on the wire."""
    seen: list[Any] = []

    def trigger(request: idl.TriggerRequest, reply: PeerReply) -> None:
        seen.append(request)
        reply(idl.TriggerResponse(success=True, message="triggered"))

    server = PeerServiceServer(peer, "/trigger", idl.TriggerRequest, idl.TriggerResponse, trigger)
    service = types.service(TRIGGER)
    client = make_node("tree").client("/trigger", service.request, service.response)
    assert client.wait_for_service(WAIT), "costbt's client never matched the flat-header service"
    response = client.call(types.message(service.request), timeout=WAIT)
    assert (response.success, response.message) == (True, "triggered")
    assert server.matched()
    (request,) = seen
    assert request.client_guid == client.guid and request.sequence == 1


def test_costbt_endpoints_announce_no_type_information(make_node: MakeNode, peer: Peer, types: RosTypes) -> None:
    """Like rmw_cyclonedds': a remote participant sees the type name and no XTypes type identifier."""
    node = make_node("tree")
    node.publisher("/chatter", "std_msgs/msg/String")
    service = types.service(TRIGGER)
    node.client("/trigger", service.request, service.response)
    PeerPublisher(peer, "/peer_chatter", idl.String)  # a hand-written participant's endpoint does announce it
    publications = BuiltinDataReader(peer.participant, BuiltinTopicDcpsPublication)
    subscriptions = BuiltinDataReader(peer.participant, BuiltinTopicDcpsSubscription)
    wanted = {
        ("rt/chatter", "std_msgs::msg::dds_::String_"),
        ("rq/triggerRequest", "std_srvs::srv::dds_::Trigger_Request_"),
        ("rr/triggerReply", "std_srvs::srv::dds_::Trigger_Response_"),
        ("rt/peer_chatter", "std_msgs::msg::dds_::String_"),
    }
    found: dict[tuple[str, str], Any] = {}

    def collect() -> bool:
        for endpoint in [*publications.take(N=64), *subscriptions.take(N=64)]:
            key = (getattr(endpoint, "topic_name", ""), getattr(endpoint, "type_name", ""))
            if key in wanted:
                found[key] = endpoint
        return set(found) == wanted

    assert wait_until(collect), f"endpoints seen: {sorted(found)}"
    assert {key: found[key].type_id is None for key in wanted} == {key: key[0] != "rt/peer_chatter" for key in wanted}


@pytest.mark.parametrize(
    "struct",
    [idl.RenamedString, idl.AppendableString, idl.BoundedString],
    ids=["renamed-member", "appendable", "bounded"],
)
def test_plain_topic_peer_with_another_structure_matches_by_name(
    make_node: MakeNode, peer: Peer, types: RosTypes, struct: type
) -> None:
    """Regression: a std_msgs::msg::dds_::String_ that is not assignable to costbt's mirror still matches (as rmw)."""
    inbox = Inbox()
    sub = make_node("tree").subscription("/chatter", "std_msgs/msg/String", inbox)
    pub = PeerPublisher(peer, "/chatter", struct)
    assert pub.wait_for_reader(), "the peer's publisher never matched costbt's subscription"
    assert wait_until(sub.matched)
    pub.publish(struct("hello from a peer"))
    assert [m.data for m in inbox.wait_for(1)] == ["hello from a peer"]


def test_a_peer_sample_that_does_not_follow_the_definition_is_dropped(
    make_node: MakeNode, peer: Peer, domain: int
) -> None:
    """Matching by name lets any layout through to the reader, as with rmw: what does not fit is dropped."""
    inbox = Inbox()
    sub = make_node("tree").subscription("/chatter", "std_msgs/msg/String", inbox)
    bad = PeerPublisher(peer, "/chatter", idl.NotAString)
    assert bad.wait_for_reader() and wait_until(sub.matched)
    bad.publish(idl.NotAString(1000))  # a string of 1000 bytes, none of them there
    other = Peer(domain)
    try:
        good = PeerPublisher(other, "/chatter", idl.String)
        assert good.wait_for_reader()
        good.publish(idl.String("fine"))
        assert [m.data for m in inbox.wait_for(1)] == ["fine"]
        assert sub.received == 1
    finally:
        other.close()


def test_peer_with_another_type_name_does_not_match(make_node: MakeNode, peer: Peer, types: RosTypes) -> None:
    """Regression (the other way round): an equal structure under another type name matched; rmw keeps it apart."""
    inbox, inconsistent = Inbox(), Inbox()
    node = make_node("tree")
    sub = node.subscription("/chatter", "std_msgs/msg/String", inbox)
    node.watch_inconsistent("/chatter", "std_msgs/msg/String", inconsistent)
    pub = PeerPublisher(peer, "/chatter", idl.OtherText)
    assert inconsistent.wait_for(1) == ["/chatter"], "costbt never saw the peer's publication"
    pub.publish(idl.OtherText("not a String"))
    assert (pub.matched(), sub.matched(), inbox.items) == (0, 0, [])


# --- costbt's clients against the independent servers


def test_costbt_action_client_against_peer_server(make_node: MakeNode, peer: Peer, types: RosTypes) -> None:
    server = PeerActionServer(peer, ACTION)
    feedback = Inbox()
    client = ActionClient(make_node("tree"), ACTION, types.execute_task, feedback)
    assert client.wait_for_server(WAIT)
    handle = client.send_goal(_goal(types, "gear1", speed="2", arm="left"), timeout=WAIT)
    assert handle.accepted
    outcome = handle.result.result(timeout=WAIT)
    assert outcome.status == GoalStatus.SUCCEEDED
    assert (outcome.result.success, outcome.result.message) == (True, "done gear1 PickAndPlace speed=2 arm=left")
    ((goal_id, message),) = feedback.wait_for(1)
    assert goal_id == handle.goal_id and (message.progress, message.phase) == (0.5, "working")
    (received,) = server.goals.values()
    assert received.goal_id == handle.goal_id
    assert (received.goal.task_id, received.goal.action_type) == ("gear1", "PickAndPlace")
    assert [(p.key, p.value) for p in received.goal.parameters] == [("speed", "2"), ("arm", "left")]
    assert wait_until(lambda: handle.status == GoalStatus.SUCCEEDED)


def test_costbt_action_client_sees_abort_and_rejection(make_node: MakeNode, peer: Peer, types: RosTypes) -> None:
    PeerActionServer(peer, ACTION)
    client = ActionClient(make_node("tree"), ACTION, types.execute_task)
    assert client.wait_for_server(WAIT)
    failed = client.send_goal(_goal(types, "gear2", "Fail"), timeout=WAIT)
    outcome = failed.result.result(timeout=WAIT)
    assert outcome.status == GoalStatus.ABORTED
    assert (outcome.result.success, outcome.result.message) == (False, "failed gear2")
    assert not client.send_goal(_goal(types, "reject"), timeout=WAIT).accepted


def test_costbt_action_client_cancels_a_peer_goal(make_node: MakeNode, peer: Peer, types: RosTypes) -> None:
    server = PeerActionServer(peer, ACTION)
    client = ActionClient(make_node("tree"), ACTION, types.execute_task)
    assert client.wait_for_server(WAIT)
    handle = client.send_goal(_goal(types, "gear3", "Hold"), timeout=WAIT)
    assert wait_until(lambda: handle.status == GoalStatus.EXECUTING)
    assert handle.cancel(timeout=WAIT)
    outcome = handle.result.result(timeout=WAIT)
    assert outcome.status == GoalStatus.CANCELED and outcome.result.message == "canceled gear3"
    assert server.goals[handle.goal_id].status == idl.STATUS_CANCELED


def test_costbt_action_client_against_peer_fibonacci_server(make_node: MakeNode, peer: Peer, types: RosTypes) -> None:
    """Any action type, not only costbt's: sequences in the result and the feedback, a rejection."""
    PeerActionServer(peer, "/fibonacci", FIBONACCI, fibonacci)
    a = types.action(FIBONACCI_TYPE)
    feedback = Inbox()
    client = ActionClient(make_node("tree"), "/fibonacci", a, feedback)
    assert client.wait_for_server(WAIT)
    handle = client.send_goal(types.message(a.goal, order=7), timeout=WAIT)
    outcome = handle.result.result(timeout=WAIT)
    assert outcome.status == GoalStatus.SUCCEEDED
    assert list(outcome.result.sequence) == [1, 1, 2, 3, 5, 8, 13]
    seen = [list(f.sequence) for _goal_id, f in feedback.wait_for(7)]
    assert seen == [[1, 1, 2, 3, 5, 8, 13][:n] for n in range(1, 8)]
    assert not client.send_goal(types.message(a.goal, order=-1), timeout=WAIT).accepted
    aborted = client.send_goal(types.message(a.goal, order=47), timeout=WAIT).result.result(timeout=WAIT)
    assert aborted.status == GoalStatus.ABORTED and list(aborted.result.sequence) == []


def test_costbt_service_client_against_peer_subprocess(make_node: MakeNode, types: RosTypes) -> None:
    """The peer in its own process (``python -m peers trigger``), as another robot's node would be."""
    with _peer_process("trigger", "--name", "/reset", "--text", "reset done") as _process:
        service = types.service(TRIGGER)
        client = make_node("tree").client("/reset", service.request, service.response)
        assert client.wait_for_service(WAIT)
        response = client.call(types.message(service.request), timeout=WAIT)
        assert (response.success, response.message) == (True, "reset done")


def test_costbt_action_client_against_peer_server_subprocess(make_node: MakeNode, types: RosTypes) -> None:
    with _peer_process("action"):
        client = ActionClient(make_node("tree"), ACTION, types.execute_task)
        assert client.wait_for_server(WAIT)
        outcome = client.send_goal(_goal(types, "gear4"), timeout=WAIT).result.result(timeout=WAIT)
        assert outcome.status == GoalStatus.SUCCEEDED and outcome.result.message == "done gear4 PickAndPlace"


def test_peer_publisher_subprocess_to_costbt_subscription(make_node: MakeNode, types: RosTypes) -> None:
    inbox = Inbox()
    with _peer_process("battery"):
        make_node("tree").subscription("/battery_state", "sensor_msgs/msg/BatteryState", inbox, ros_qos.SENSOR_DATA)
        got = inbox.wait_for(1)[0]
    assert (got.header.frame_id, got.header.stamp.sec, got.header.stamp.nanosec) == ("base_link", 12, 34)
    assert (got.voltage, got.percentage, got.power_supply_status, got.present) == (24.5, 0.75, 2, True)
    assert (list(got.cell_voltage), got.location, got.serial_number) == ([4.0, 4.5], "bay", "SN-1")


# --- the independent clients against costbt's servers


def test_peer_action_client_against_costbt_server(make_node: MakeNode, peer: Peer, types: RosTypes) -> None:
    a = types.execute_task
    goals: list[Any] = []

    def execute(handle: ServerGoalHandle) -> None:
        goals.append(handle.goal)
        handle.publish_feedback(types.message(a.feedback, progress=0.25, phase="picking"))
        params = ",".join(f"{p.key}={p.value}" for p in handle.goal.parameters)
        handle.succeed(types.message(a.result, success=True, message=f"{handle.goal.task_id}:{params}"))

    ActionServer(make_node("robot"), ACTION, a, execute)
    client = PeerActionClient(peer, ACTION)
    assert client.wait_for_server()
    goal = idl.ExecuteTaskGoal("gear5", "Pick", [idl.KeyValue("grip", "soft"), idl.KeyValue("é", "ü")])
    outcome = client.run(goal)
    assert outcome.accepted and outcome.status == idl.STATUS_SUCCEEDED
    assert outcome.result == idl.ExecuteTaskResult(True, "gear5:grip=soft,é=ü")
    (received,) = goals
    assert (received.task_id, received.action_type) == ("gear5", "Pick")
    assert wait_until(lambda: len(client.feedback.get(next(iter(client.feedback), b""), [])) == 1)
    (feedback,) = next(iter(client.feedback.values()))
    assert (round(feedback.progress, 6), feedback.phase) == (0.25, "picking")
    assert wait_until(lambda: list(client.statuses.values()) == [idl.STATUS_SUCCEEDED])


def test_peer_action_client_cancels_a_costbt_goal(make_node: MakeNode, peer: Peer, types: RosTypes) -> None:
    a = types.execute_task

    def execute(handle: ServerGoalHandle) -> None:
        handle.cancel_requested.wait(WAIT)
        handle.canceled(types.message(a.result, success=False, message="stopped"))

    ActionServer(make_node("robot"), ACTION, a, execute)
    client = PeerActionClient(peer, ACTION)
    assert client.wait_for_server()
    goal_id, accepted = client.send_goal(idl.ExecuteTaskGoal("gear6", "Hold"))
    assert accepted
    answer = client.cancel(goal_id)
    assert answer.return_code == idl.CANCEL_NONE
    assert [bytes(info.goal_id.uuid) for info in answer.goals_canceling] == [goal_id]
    assert client.result(goal_id) == (idl.STATUS_CANCELED, idl.ExecuteTaskResult(False, "stopped"))
    unknown = client.result(b"\x01" * 16)
    assert unknown[0] == idl.STATUS_UNKNOWN


def test_peer_fibonacci_client_against_costbt_server(make_node: MakeNode, peer: Peer, types: RosTypes) -> None:
    a = types.action(FIBONACCI_TYPE)

    def execute(handle: ServerGoalHandle) -> None:
        numbers: list[int] = []
        for _ in range(handle.goal.order):
            numbers.append(1 if len(numbers) < 2 else numbers[-1] + numbers[-2])
            handle.publish_feedback(types.message(a.feedback, sequence=np.array(numbers, dtype=np.int32)))
        handle.succeed(types.message(a.result, sequence=np.array(numbers, dtype=np.int32)))

    ActionServer(make_node("robot"), "/fibonacci", a, execute)
    client = PeerActionClient(peer, "/fibonacci", FIBONACCI)
    assert client.wait_for_server()
    outcome = client.run(idl.FibonacciGoal(order=5))
    assert (outcome.accepted, outcome.status) == (True, idl.STATUS_SUCCEEDED)
    assert outcome.result == idl.FibonacciResult([1, 1, 2, 3, 5])
    (goal_id,) = client.feedback
    assert wait_until(lambda: len(client.feedback[goal_id]) == 5)
    assert [list(f.sequence) for f in client.feedback[goal_id]] == [[1, 1, 2, 3, 5][:n] for n in range(1, 6)]


def test_peer_service_client_against_costbt_server(make_node: MakeNode, peer: Peer, types: RosTypes) -> None:
    service = types.service(TRIGGER)
    calls = Inbox()

    def trigger(request: Any, reply: Any) -> None:
        calls(request)
        reply(types.message(service.response, success=True, message=f"call {len(calls.items)}"))

    make_node("robot").service("/trigger", service.request, service.response, trigger)
    client = PeerServiceClient(peer, "/trigger", idl.TriggerRequest, idl.TriggerResponse)
    assert client.wait_for_service()
    first, second = client.call(idl.TriggerRequest()), client.call(idl.TriggerRequest())
    assert (first.success, first.message, first.sequence) == (True, "call 1", 1)
    assert (second.message, second.sequence, second.client_guid) == ("call 2", 2, client.guid)


# --- topics both ways


def _battery(types: RosTypes) -> Any:
    stamp = types.message("builtin_interfaces/msg/Time", sec=12, nanosec=34)
    return types.message(
        "sensor_msgs/msg/BatteryState",
        header=types.message("std_msgs/msg/Header", stamp=stamp, frame_id="base_link"),
        voltage=24.5,
        temperature=31.0,
        current=-1.5,
        charge=2.0,
        capacity=4.0,
        design_capacity=5.0,
        percentage=0.75,
        power_supply_status=2,
        power_supply_health=1,
        power_supply_technology=2,
        present=True,
        cell_voltage=np.array([4.0, 4.5], dtype=np.float32),
        cell_temperature=np.array([30.5], dtype=np.float32),
        location="bay",
        serial_number="SN-1",
    )


def test_costbt_publisher_to_peer_subscriber(make_node: MakeNode, peer: Peer, types: RosTypes) -> None:
    strings = PeerSubscriber(peer, "/chatter", idl.String)
    batteries = PeerSubscriber(peer, "/battery_state", idl.BatteryState, SENSOR_DATA)
    node = make_node("tree")
    chatter = node.publisher("/chatter", "std_msgs/msg/String")
    battery = node.publisher("/battery_state", "sensor_msgs/msg/BatteryState", ros_qos.SENSOR_DATA)
    assert wait_until(chatter.matched) and wait_until(battery.matched)
    assert wait_until(strings.matched) and wait_until(batteries.matched)
    chatter.publish(types.message("std_msgs/msg/String", data="héllo"))
    assert [s.data for s in strings.wait_for(1)] == ["héllo"]
    # best effort: publish until one arrives
    assert wait_until(lambda: battery.publish(_battery(types)) or batteries.received, step=0.02)
    got = batteries.received[0]
    assert got.header == idl.Header(idl.Time(12, 34), "base_link")
    assert (got.voltage, got.temperature, got.current, got.charge) == (24.5, 31.0, -1.5, 2.0)
    assert (got.capacity, got.design_capacity, got.percentage) == (4.0, 5.0, 0.75)
    assert (got.power_supply_status, got.power_supply_health, got.power_supply_technology) == (2, 1, 2)
    assert got.present is True and list(got.cell_voltage) == [4.0, 4.5] and list(got.cell_temperature) == [30.5]
    assert (got.location, got.serial_number) == ("bay", "SN-1")


def test_peer_publisher_to_costbt_subscription(make_node: MakeNode, peer: Peer, types: RosTypes) -> None:
    inbox = Inbox()
    sub = make_node("tree").subscription("/battery_state", "sensor_msgs/msg/BatteryState", inbox, ros_qos.SENSOR_DATA)
    pub = PeerPublisher(peer, "/battery_state", idl.BatteryState, SENSOR_DATA)
    assert pub.wait_for_reader() and wait_until(sub.matched)
    sample = idl.BatteryState(
        header=idl.Header(idl.Time(7, 8), "odom"),
        voltage=12.25,
        percentage=0.5,
        power_supply_health=3,
        present=True,
        cell_voltage=[3.5, 3.75, 4.0],
        location="dock",
        serial_number="B-42",
    )
    assert wait_until(lambda: pub.publish(sample) or inbox.items, step=0.02)
    got = inbox.items[0]
    assert (got.header.stamp.sec, got.header.stamp.nanosec, got.header.frame_id) == (7, 8, "odom")
    assert (got.voltage, got.percentage, got.power_supply_health, got.present) == (12.25, 0.5, 3, True)
    assert list(got.cell_voltage) == [3.5, 3.75, 4.0] and list(got.cell_temperature) == []
    assert (got.location, got.serial_number, got.temperature) == ("dock", "B-42", 0.0)


def test_costbt_publisher_to_peer_subprocess(make_node: MakeNode, types: RosTypes) -> None:
    with _peer_process("echo", "--name", "/chatter") as process:
        pub = make_node("tree").publisher("/chatter", "std_msgs/msg/String")
        assert wait_until(pub.matched)
        pub.publish(types.message("std_msgs/msg/String", data="to another process"))
        assert process.stdout is not None
        assert process.stdout.readline().strip() == "data: to another process"


class _peer_process:  # noqa: N801 - used as a context manager, like open()
    """``python -m peers KIND ARGS…`` in tests/ros2 (the ``domain`` fixture's environment), stopped on exit."""

    def __init__(self, *args: str) -> None:
        self.process = subprocess.Popen(
            [sys.executable, "-m", "peers", *args],
            cwd=HERE,
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            text=True,
        )

    def __enter__(self) -> subprocess.Popen[str]:
        assert self.process.stdout is not None
        line = self.process.stdout.readline().strip()
        if line != "ready":
            self.__exit__()
            raise AssertionError(f"the peer process did not start: {line!r}")
        return self.process

    def __exit__(self, *exc: object) -> None:
        assert self.process.stdin is not None
        self.process.stdin.close()
        try:
            self.process.wait(timeout=WAIT)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()


# --- the withheld type information: topics sharing a type, nodes made again, a binding of unknown layout


def test_one_type_on_many_topics_and_nodes(make_node: MakeNode, peer: Peer, types: RosTypes) -> None:
    """Each topic registers its own type with Cyclone, so topics and nodes sharing a ROS type all work."""
    first = make_node("first")
    for name in ("/a", "/b"):
        first.publisher(name, "std_msgs/msg/String")
    subscribers = [PeerSubscriber(peer, name, idl.String) for name in ("/a", "/b")]
    first.close()
    second = make_node("second")  # the same types again, after the first node's topics are gone
    publishers = [second.publisher(name, "std_msgs/msg/String") for name in ("/a", "/b")]
    for publisher, subscriber in zip(publishers, subscribers, strict=True):
        assert wait_until(publisher.matched) and wait_until(subscriber.matched)
        publisher.publish(types.message("std_msgs/msg/String", data=publisher.name))
    assert [[s.data for s in sub.wait_for(1)] for sub in subscribers] == [["/a"], ["/b"]]


def test_unknown_binding_layout_keeps_type_information_with_a_warning(
    make_node: MakeNode, types: RosTypes, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture
) -> None:
    """Where the sertype's fields cannot be found, nothing is written over: the topic works as before."""
    from costbt_backends.ros2 import wire

    monkeypatch.setattr(wire, "_SEARCH", 0)
    inbox = Inbox()
    with caplog.at_level("WARNING", logger=wire.__name__):
        make_node("tree").subscription("/kept", "std_msgs/msg/String", inbox)
        pub = make_node("robot").publisher("/kept", "std_msgs/msg/String")
    assert "std_msgs::msg::dds_::String_: this cyclonedds binding's type layout is unknown" in caplog.text
    assert wait_until(pub.matched)
    pub.publish(types.message("std_msgs/msg/String", data="still works"))
    assert [m.data for m in inbox.wait_for(1)] == ["still works"]


def test_peers_share_no_code_with_costbt() -> None:
    """The peers import nothing from costbt (so what they decode is what the definitions say, not what costbt says)."""
    import ast

    for path in sorted((HERE / "peers").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else []
            if isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            assert not [n for n in names if n.startswith("costbt")], f"{path.name} imports {names}"
