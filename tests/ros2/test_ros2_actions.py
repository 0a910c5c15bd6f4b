"""ROS 2 actions over loopback DDS: goals, feedback, status, results, rejection, cancel, absent server."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from typing import Any

import pytest
from ros2_waits import WAIT, MakeNode, wait_until

from costbt_backends.ros2.action_client import ActionClient
from costbt_backends.ros2.action_common import GoalStatus
from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.interfaces import RosTypes
from costbt_backends.ros2.node import Ros2Node, ServiceUnavailable
from costbt_backends.ros2.qos import ACTION_STATUS

NAME = "/costbt/execute_task"


class Robot:
    """An ExecuteTask server whose goals run until the test releases them (or they are canceled)."""

    def __init__(self, node: Ros2Node, types: RosTypes) -> None:
        self.types = types
        self.release = threading.Event()
        self.started = threading.Semaphore(0)
        self.server = ActionServer(node, NAME, types.execute_task, self.execute, accept=self.accept)

    def accept(self, goal: Any) -> bool:
        return bool(goal.task_id != "refused")

    def execute(self, handle: ServerGoalHandle) -> None:
        a = self.types.execute_task
        handle.publish_feedback(self.types.message(a.feedback, progress=0.25, phase="moving"))
        self.started.release()
        if handle.goal.task_id == "explodes":
            raise RuntimeError("gripper jammed")
        if handle.goal.task_id == "fails":
            handle.abort(self.types.message(a.result, success=False, message="object not found"))
            return
        while not self.release.wait(0.005):
            if handle.cancel_requested.is_set():
                handle.canceled(self.types.message(a.result, success=False, message="canceled"))
                return
        handle.succeed(self.types.message(a.result, success=True, message=f"did {handle.goal.task_id}"))


@pytest.fixture()
def setup(make_node: MakeNode, types: RosTypes) -> Iterator[tuple[Robot, ActionClient, list[Any]]]:
    robot = Robot(make_node("robot"), types)
    feedback: list[Any] = []
    client = ActionClient(make_node("tree"), NAME, types.execute_task, feedback=lambda _g, f: feedback.append(f))
    assert client.wait_for_server(WAIT)
    yield robot, client, feedback
    robot.release.set()
    assert robot.server.join(WAIT)


def _goal(types: RosTypes, task: str) -> Any:
    kv = types.message("costbt_interfaces/msg/KeyValue", key="object", value=task)
    return types.message(types.execute_task.goal, task_id=task, action_type="PickAndPlace", parameters=[kv])


def test_goal_runs_reports_feedback_and_status_then_succeeds(setup: Any, types: RosTypes) -> None:
    robot, client, feedback = setup
    handle = client.send_goal(_goal(types, "gear1"), timeout=WAIT)
    assert handle.accepted
    assert robot.started.acquire(timeout=WAIT)
    assert wait_until(lambda: handle.status == GoalStatus.EXECUTING)
    assert wait_until(lambda: bool(feedback))
    assert feedback[0].phase == "moving" and feedback[0].progress == pytest.approx(0.25)
    assert not handle.result.done()
    robot.release.set()
    outcome = handle.result.result(timeout=WAIT)
    assert outcome.status == GoalStatus.SUCCEEDED
    assert (outcome.result.success, outcome.result.message) == (True, "did gear1")
    (server_goal,) = robot.server.goals()
    assert server_goal.goal.parameters[0].value == "gear1"
    assert client.goals() == []


def test_rejected_goal(setup: Any, types: RosTypes) -> None:
    _robot, client, _feedback = setup
    handle = client.send_goal(_goal(types, "refused"), timeout=WAIT)
    assert not handle.accepted
    assert not handle.result.done()  # no result is asked for a rejected goal
    assert client.goals() == []


def test_aborted_goal(setup: Any, types: RosTypes) -> None:
    _robot, client, _feedback = setup
    outcome = client.send_goal(_goal(types, "fails"), timeout=WAIT).result.result(timeout=WAIT)
    assert outcome.status == GoalStatus.ABORTED
    assert outcome.result.message == "object not found"


def test_raising_executor_aborts_with_a_warning(make_node: MakeNode, types: RosTypes) -> None:
    warnings: list[str] = []
    robot = Robot(make_node("robot", warn=warnings.append), types)
    client = ActionClient(make_node("tree"), NAME, types.execute_task)
    assert client.wait_for_server(WAIT)
    outcome = client.send_goal(_goal(types, "explodes"), timeout=WAIT).result.result(timeout=WAIT)
    assert outcome.status == GoalStatus.ABORTED
    assert outcome.result.message == "the executor returned without ending the goal"
    assert any("raised RuntimeError: gripper jammed" in w for w in warnings)
    assert robot.server.join(WAIT)


def test_cancel_is_acknowledged_and_the_goal_ends_canceled(setup: Any, types: RosTypes) -> None:
    robot, client, _feedback = setup
    handle = client.send_goal(_goal(types, "rotor"), timeout=WAIT)
    assert robot.started.acquire(timeout=WAIT)
    assert handle.cancel(timeout=WAIT)
    outcome = handle.result.result(timeout=WAIT)
    assert outcome.status == GoalStatus.CANCELED
    assert robot.server.goals()[0].status == GoalStatus.CANCELED


def test_cancel_of_an_ended_goal_is_not_acknowledged(setup: Any, types: RosTypes) -> None:
    robot, client, _feedback = setup
    robot.release.set()
    handle = client.send_goal(_goal(types, "stator"), timeout=WAIT)
    assert handle.result.result(timeout=WAIT).status == GoalStatus.SUCCEEDED
    assert not handle.cancel(timeout=WAIT)


def test_cancel_of_an_unknown_goal_is_not_acknowledged(setup: Any) -> None:
    _robot, client, _feedback = setup
    assert client.cancel_goal_async(b"\x01" * 16).result(timeout=WAIT) is False


def test_several_goals_at_once_each_get_their_result(setup: Any, types: RosTypes) -> None:
    robot, client, _feedback = setup
    handles = [client.send_goal(_goal(types, f"task{i}"), timeout=WAIT) for i in range(4)]
    for _ in handles:
        assert robot.started.acquire(timeout=WAIT)
    assert len(client.goals()) == 4
    robot.release.set()
    messages = [h.result.result(timeout=WAIT).result.message for h in handles]
    assert messages == [f"did task{i}" for i in range(4)]


def test_late_client_sees_the_status_of_running_goals(make_node: MakeNode, types: RosTypes) -> None:
    """The status topic is transient-local: a status array published before a reader joined reaches it."""
    robot = Robot(make_node("robot"), types)
    first = ActionClient(make_node("tree"), NAME, types.execute_task)
    assert first.wait_for_server(WAIT)
    first.send_goal(_goal(types, "gear2"), timeout=WAIT)
    assert robot.started.acquire(timeout=WAIT)
    late = make_node("late")
    seen: list[Any] = []
    late.subscription(f"{NAME}/_action/status", "action_msgs/msg/GoalStatusArray", seen.append, ACTION_STATUS)
    assert wait_until(lambda: bool(seen) and [s.status for s in seen[-1].status_list] == [GoalStatus.EXECUTING])
    robot.release.set()
    assert robot.server.join(WAIT)


def test_server_absent_send_goal_fails_within_the_timeout(make_node: MakeNode, types: RosTypes) -> None:
    client = ActionClient(make_node("tree"), NAME, types.execute_task)
    assert not client.wait_for_server(0.2)
    with pytest.raises(ServiceUnavailable, match="the goal was not answered within 0.3 s"):
        client.send_goal(_goal(types, "gear1"), timeout=0.3)


def test_get_result_for_an_unknown_goal_is_unknown(setup: Any, types: RosTypes, make_node: MakeNode) -> None:
    a = types.execute_task
    caller = make_node("raw")
    get_result = caller.client(f"{NAME}/_action/get_result", a.get_result_request, a.get_result_response)
    assert get_result.wait_for_service(WAIT)
    import numpy as np

    uuid = types.message("unique_identifier_msgs/msg/UUID", uuid=np.full(16, 9, dtype=np.uint8))
    response = get_result.call(types.message(a.get_result_request, goal_id=uuid), timeout=WAIT)
    assert response.status == GoalStatus.UNKNOWN
    assert (response.result.success, response.result.message) == (False, "")
