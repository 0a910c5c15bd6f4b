"""Leaves for any ROS interface written in Python (ros_nodes): each kind end to end over loopback DDS.

The user subclasses ``RosActionNode``, ``RosServiceNode``, ``RosTopicPubNode`` or ``RosTopicSubNode``,
sets the type and default name and fills hooks; the servers are costbt's own ``ActionServer`` and
``ServiceServer`` on another participant of the test's private domain.
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest
from ros2_waits import WAIT, wait_until
from test_ros2_ros_nodes_support import TEST_INTERFACES, Runner, leaf_types, peer, runner, tree

from costbt_backends.ros2 import GoalStatus, RosActionNode, RosServiceNode, RosTopicPubNode, RosTopicSubNode
from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.interfaces import RosTypes
from costbt_backends.ros2.node import Reply, Ros2Node
from costbt_dsl import Factory, InputPort, NodeStatus, OutputPort
from costbt_dsl.runtime.status import FAILURE, RUNNING, SUCCESS

__all__ = ["leaf_types", "peer", "runner"]  # the fixtures, used by name

FIB = "costbt_test_interfaces/action/Fibonacci"
MakePeer = Callable[[str], Ros2Node]
MakeRunner = Callable[..., Runner]


class Fibonacci(RosActionNode):
    """Computes a Fibonacci sequence on the server; the partial sequences come as feedback."""

    node_id = "Fibonacci"
    action_type = FIB
    action_name = "fibonacci"
    server_timeout = WAIT
    provided_ports = (
        InputPort("order", int),
        OutputPort("sequence"),
        OutputPort("partial"),
        InputPort("stop_at", int, default=0),
    )

    def set_goal(self, goal: Any) -> bool:
        order = self.get_input("order")
        if order < 0:
            return False
        goal.order = order
        return True

    def on_feedback(self, feedback: Any) -> NodeStatus:
        partial = [int(v) for v in feedback.partial_sequence]
        self.set_output("partial", partial)
        stop_at = self.get_input("stop_at")
        return NodeStatus.SUCCESS if stop_at and len(partial) >= stop_at else NodeStatus.RUNNING

    def on_result(self, result: Any, status: GoalStatus) -> NodeStatus:
        self.set_output("sequence", [int(v) for v in result.sequence])
        return NodeStatus.SUCCESS if status == GoalStatus.SUCCEEDED else NodeStatus.FAILURE


def _factory(*classes: type) -> Factory:
    factory = Factory()
    for cls in classes:
        factory.register(cls)
    return factory


class FibServer:
    """A Fibonacci server: one feedback per number every ``step`` s; ``hold`` keeps goals until canceled."""

    def __init__(self, node: Ros2Node, *, hold: bool = False, accept: bool = True, step: float = 0.01) -> None:
        self.types = node.types
        self.action = node.types.action(FIB)
        self.hold = hold
        self.step = step
        self.canceled = threading.Event()
        self.started = threading.Event()
        self.server = ActionServer(node, "/fibonacci", self.action, self.execute, accept=lambda _g: accept)

    def execute(self, handle: ServerGoalHandle) -> None:
        self.started.set()
        pause = threading.Event()
        sequence = [0, 1]
        for _ in range(max(0, int(handle.goal.order) - 2)):
            if handle.cancel_requested.is_set():
                break
            sequence.append(sequence[-1] + sequence[-2])
            handle.publish_feedback(self._msg(self.action.feedback, partial_sequence=sequence))
            pause.wait(self.step)
        while self.hold and not handle.cancel_requested.wait(0.005):
            pass
        if handle.cancel_requested.is_set():
            self.canceled.set()
            handle.canceled(self._msg(self.action.result, sequence=sequence))
            return
        handle.succeed(self._msg(self.action.result, sequence=sequence[: int(handle.goal.order)]))

    def _msg(self, ros_type: str, **fields: Any) -> Any:
        message = self.types.default(ros_type)
        for name, value in fields.items():
            setattr(message, name, np.array(value, dtype=np.int32))
        return message


def test_an_action_leaf_sends_the_goal_reports_feedback_and_maps_the_result(peer: MakePeer, runner: MakeRunner) -> None:
    server = FibServer(peer("server"))
    r = runner(_factory(Fibonacci), tree('<Fibonacci order="7" sequence="{seq}" partial="{partial}"/>'))
    assert r.run() == SUCCESS
    assert r.value("seq") == [0, 1, 1, 2, 3, 5, 8]
    assert r.value("partial") == [0, 1, 1, 2, 3, 5, 8]  # the last feedback reached the blackboard
    assert [h.status for h in server.server.goals()] == [GoalStatus.SUCCEEDED]
    assert r.observer.goals == []


def test_set_goal_false_fails_without_sending(peer: MakePeer, runner: MakeRunner) -> None:
    server = FibServer(peer("server"))
    r = runner(_factory(Fibonacci), tree('<Fibonacci order="-1"/>'))
    assert r.run() == FAILURE
    assert r.observer.reasons() == ["/fibonacci: set_goal() refused to send the goal"]
    assert server.server.goals() == []


def test_feedback_that_ends_the_node_cancels_the_goal(peer: MakePeer, runner: MakeRunner) -> None:
    server = FibServer(peer("server"), hold=True)
    r = runner(_factory(Fibonacci), tree('<Fibonacci order="6" stop_at="4" partial="{partial}"/>'))
    assert r.run() == SUCCESS
    assert len(r.value("partial")) >= 4
    assert server.canceled.wait(WAIT)  # the server saw the cancel


def test_halting_an_action_leaf_cancels_the_goal_and_waits_for_the_answer(peer: MakePeer, runner: MakeRunner) -> None:
    server = FibServer(peer("server"), hold=True)
    r = runner(_factory(Fibonacci), tree('<Fibonacci order="3"/>'))
    assert wait_until(lambda: r.step() == RUNNING and server.started.is_set())
    assert r.session.halt() == []
    assert server.canceled.wait(WAIT)
    assert r.observer.goals == [("Fibonacci::1", "canceled", "halted")]


def test_a_server_that_appears_after_the_first_tick_gets_the_goal(peer: MakePeer, runner: MakeRunner) -> None:
    r = runner(_factory(Fibonacci), tree('<Fibonacci order="4" sequence="{seq}"/>'))
    for _ in range(5):
        assert r.step() == RUNNING  # waiting for the server: nothing sent, nothing failed
    FibServer(peer("late"))
    assert r.run() == SUCCESS
    assert r.value("seq") == [0, 1, 1, 2]


class Quick(Fibonacci):
    """Fibonacci with a short result timeout."""

    node_id = "Quick"
    result_timeout = 0.3


class NoServer(Fibonacci):
    """Fibonacci with a short server timeout."""

    node_id = "NoServer"
    server_timeout = 0.3


def test_a_server_that_never_appears_fails_after_server_timeout(runner: MakeRunner) -> None:
    r = runner(_factory(NoServer), tree('<NoServer order="4"/>'))
    assert r.run() == FAILURE
    assert r.observer.goals == [("NoServer::1", "failed", "/fibonacci: no action server was discovered within 0.3 s")]


def test_a_rejected_goal_fails(peer: MakePeer, runner: MakeRunner) -> None:
    FibServer(peer("server"), accept=False)
    r = runner(_factory(Fibonacci), tree('<Fibonacci order="4"/>'))
    assert r.run() == FAILURE
    assert r.observer.reasons() == ["/fibonacci: the goal was rejected"]


def test_no_result_within_result_timeout_fails_and_cancels(peer: MakePeer, runner: MakeRunner) -> None:
    server = FibServer(peer("server"), hold=True)
    r = runner(_factory(Quick), tree('<Quick order="3"/>'))
    assert r.run() == FAILURE
    assert r.observer.reasons() == ["/fibonacci: no result within 0.3 s (the goal was canceled)"]
    assert server.canceled.wait(WAIT)


class Forgiving(NoServer):
    """on_failure turns a failure into SUCCESS (as BehaviorTree.ROS2's onFailure may)."""

    node_id = "Forgiving"

    def on_failure(self, reason: str) -> NodeStatus:
        self.set_output("sequence", reason)
        return NodeStatus.SUCCESS


def test_on_failure_decides_the_status_of_a_transport_failure(runner: MakeRunner) -> None:
    r = runner(_factory(Forgiving), tree('<Forgiving order="4" sequence="{why}"/>'))
    assert r.run() == SUCCESS
    assert r.value("why") == "/fibonacci: no action server was discovered within 0.3 s"
    assert r.observer.goals == []


def test_an_aborted_goal_fails_with_the_reason(peer: MakePeer, runner: MakeRunner) -> None:
    node = peer("server")
    action = node.types.action(FIB)
    ActionServer(node, "/fibonacci", action, lambda h: h.abort(node.types.default(action.result)))
    r = runner(_factory(Fibonacci), tree('<Fibonacci order="4"/>'))
    assert r.run() == FAILURE
    assert r.observer.reasons() == ["/fibonacci: the goal was aborted by the server"]


_KILLED_SERVER = """
import threading
from costbt_backends.ros2.action_server import ActionServer
from costbt_backends.ros2.interfaces import load_types
from costbt_backends.ros2.node import Ros2Node
node = Ros2Node("doomed")
action = node.types.action("costbt_test_interfaces/action/Fibonacci")
def execute(handle):
    print("running", flush=True)
    handle.cancel_requested.wait()
ActionServer(node, "/fibonacci", action, execute)
print("ready", flush=True)
threading.Event().wait()
"""


def test_a_server_killed_mid_goal_is_a_failure_within_the_lease(runner: MakeRunner, leaf_types: RosTypes) -> None:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path), "COSTBT_INTERFACE_PATH": str(TEST_INTERFACES)}
    proc = subprocess.Popen([sys.executable, "-c", _KILLED_SERVER], stdout=subprocess.PIPE, text=True, env=env)
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline().strip() == "ready"
        r = runner(_factory(Fibonacci), tree('<Fibonacci order="3"/>'))
        assert r.step() == RUNNING
        assert proc.stdout.readline().strip() == "running"
        proc.kill()
        proc.wait(WAIT)
        # ros_qos.SERVER_LEASE (2 s) after the kill, well before the participant's 10 s lease
        assert r.run(timeout=ros_qos.SERVER_LEASE + WAIT) == FAILURE
        assert r.observer.reasons() == ["/fibonacci: the action server went away while the goal ran"]
    finally:
        proc.kill()
        proc.wait(WAIT)


# --- services -------------------------------------------------------------------------------------

ADD = "costbt_test_interfaces/srv/AddTwoInts"


class Add(RosServiceNode):
    """Adds two integers on the server."""

    node_id = "Add"
    service_type = ADD
    service_name = "/add"
    server_timeout = WAIT
    timeout = WAIT
    provided_ports = (InputPort("a", int), InputPort("b", int), OutputPort("sum"))

    def set_request(self, request: Any) -> bool:
        request.a, request.b = self.get_input("a"), self.get_input("b")
        return True

    def on_response(self, response: Any) -> bool:
        self.set_output("sum", int(response.sum))
        return True


def _adder(node: Ros2Node, answer: bool = True) -> list[Any]:
    service = node.types.service(ADD)
    seen: list[Any] = []

    def handle(request: Any, reply: Reply) -> None:
        seen.append(request)
        if answer:
            reply(node.types.message(service.response, sum=int(request.a) + int(request.b)))

    node.service("/add", service.request, service.response, handle)
    return seen


def test_a_service_leaf_calls_and_maps_the_response(peer: MakePeer, runner: MakeRunner) -> None:
    _adder(peer("server"))
    r = runner(_factory(Add), tree('<Add a="40" b="2" sum="{sum}"/>'))
    assert r.run() == SUCCESS
    assert r.value("sum") == 42


class Impatient(Add):
    node_id = "Impatient"
    timeout = 0.5


def test_a_service_that_does_not_answer_fails_after_timeout(peer: MakePeer, runner: MakeRunner) -> None:
    seen = _adder(peer("server"), answer=False)
    r = runner(_factory(Impatient), tree('<Impatient a="1" b="2"/>'))
    assert r.run() == FAILURE
    assert len(seen) == 1
    assert r.observer.reasons() == ["/add: no response within 0.5 s"]


class Absent(Add):
    node_id = "Absent"
    server_timeout = 0.2


def test_a_service_server_that_never_appears_fails_after_server_timeout(runner: MakeRunner) -> None:
    r = runner(_factory(Absent), tree('<Absent a="1" b="2"/>'))
    assert r.run() == FAILURE
    assert r.observer.reasons() == ["/add: no service server was discovered within 0.2 s"]


# --- topics ---------------------------------------------------------------------------------------


class Say(RosTopicPubNode):
    """Publishes a String."""

    node_id = "Say"
    topic_type = "std_msgs/msg/String"
    topic_name = "/chatter"
    provided_ports = (InputPort("text", str),)

    def set_message(self, message: Any) -> bool:
        message.data = self.get_input("text")
        return True


def test_a_publisher_leaf_publishes_and_succeeds(peer: MakePeer, runner: MakeRunner) -> None:
    heard: list[str] = []
    listener = peer("listener")
    listener.subscription("/chatter", "std_msgs/msg/String", lambda m: heard.append(m.data))
    r = runner(_factory(Say), tree('<Say text="hello"/>'))
    publisher = r.session.services.endpoints().publisher("/chatter", "std_msgs/msg/String", ros_qos.DEFAULT)
    assert wait_until(lambda: publisher.matched() > 0)
    assert r.step() == SUCCESS
    assert wait_until(lambda: heard == ["hello"])


class BatteryOk(RosTopicSubNode):
    """SUCCESS while the battery is present; writes its percentage."""

    node_id = "BatteryOk"
    topic_type = "sensor_msgs/msg/BatteryState"
    topic_name = "/battery_state"
    qos = "sensor_data"
    provided_ports = (OutputPort("percentage"),)

    def on_message(self, message: Any) -> bool:
        if message is None:
            return False
        self.set_output("percentage", float(message.percentage))
        return bool(message.present)


class FreshBattery(BatteryOk):
    node_id = "FreshBattery"
    max_age = 0.3


def _battery(node: Ros2Node, percentage: float, present: bool = True) -> Any:
    message = node.types.default("sensor_msgs/msg/BatteryState")
    message.percentage, message.present = percentage, present
    return message


def test_a_subscriber_condition_sees_messages_from_before_the_first_tick(peer: MakePeer, runner: MakeRunner) -> None:
    node = peer("battery")
    publisher = node.publisher("/battery_state", "sensor_msgs/msg/BatteryState", ros_qos.SENSOR_DATA)
    r = runner(_factory(BatteryOk), tree('<BatteryOk percentage="{pct}"/>'))
    assert wait_until(lambda: publisher.matched() > 0)
    latest = r.session.services.endpoints().subscription(
        "/battery_state", "sensor_msgs/msg/BatteryState", ros_qos.SENSOR_DATA
    )
    publisher.publish(_battery(node, 0.75))
    assert wait_until(lambda: latest.count > 0)  # arrived before any tick
    assert r.step() == SUCCESS
    assert r.value("pct") == pytest.approx(0.75)
    publisher.publish(_battery(node, 0.5, present=False))
    assert wait_until(lambda: latest.count > 1)
    assert r.step() == FAILURE


def test_a_subscriber_with_max_age_ignores_a_stale_message(peer: MakePeer, runner: MakeRunner) -> None:
    node = peer("battery")
    publisher = node.publisher("/battery_state", "sensor_msgs/msg/BatteryState", ros_qos.SENSOR_DATA)
    r = runner(_factory(FreshBattery), tree("<FreshBattery/>"))
    assert r.step() == FAILURE  # nothing yet
    assert wait_until(lambda: publisher.matched() > 0)
    publisher.publish(_battery(node, 0.9))
    assert wait_until(lambda: r.step() == SUCCESS)
    assert wait_until(lambda: r.step() == FAILURE)  # older than max_age now


def test_stop_goals_cancels_a_running_action_leaf_without_a_halt(peer: MakePeer, runner: MakeRunner) -> None:
    from costbt_backends.ros2.backend import stop_goals

    server = FibServer(peer("server"), hold=True)
    r = runner(_factory(Fibonacci), tree('<Fibonacci order="3"/>'))
    assert wait_until(lambda: r.step() == RUNNING and server.started.is_set())
    stop_goals(r.session.tree, 0.0)  # the ExecuteTask bound; a RosActionNode waits its own cancel_timeout
    assert server.canceled.wait(WAIT)
    assert r.observer.goals == []  # a stop reports nothing, unlike a halt


def test_leaves_of_one_action_share_one_client(peer: MakePeer, runner: MakeRunner) -> None:
    FibServer(peer("server"))
    r = runner(
        _factory(Fibonacci),
        tree('<Sequence><Fibonacci order="3" sequence="{a}"/><Fibonacci order="4" sequence="{b}"/></Sequence>'),
    )
    assert r.run() == SUCCESS
    assert (r.value("a"), r.value("b")) == ([0, 1, 1], [0, 1, 1, 2])
    assert len(r.session.services.endpoints().action_clients()) == 1
