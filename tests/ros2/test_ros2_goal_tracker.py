"""The action leaf's view of a goal: RUNNING, SUCCESS, FAILURE with a reason; halt and Ctrl-C cancel."""

from __future__ import annotations

import threading
from typing import Any

import pytest
from ros2_waits import WAIT, MakeNode

from costbt_backends.ros2.action_client import ActionClient
from costbt_backends.ros2.action_common import GoalStatus
from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.goal_tracker import GoalTracker, Verdict, cancel_all
from costbt_backends.ros2.interfaces import RosTypes
from costbt_backends.ros2.node import Ros2Node
from costbt_dsl.runtime.status import FAILURE, RUNNING, SUCCESS

NAME = "/costbt/execute_task"


class Robot:
    """Ends goals by task id: ``ok``, ``nope`` (success false), ``fails`` (abort), ``gives_up`` (canceled),
    ``refused`` (rejected); any other task runs until canceled or released."""

    def __init__(self, node: Ros2Node, types: RosTypes) -> None:
        self.types = types
        self.release = threading.Event()
        self.started = threading.Semaphore(0)
        self.server = ActionServer(
            node, NAME, types.execute_task, self.execute, accept=lambda g: g.task_id != "refused"
        )

    def execute(self, handle: ServerGoalHandle) -> None:
        a, task = self.types.execute_task, handle.goal.task_id
        self.started.release()
        result = {
            "ok": (handle.succeed, True, "placed"),
            "nope": (handle.succeed, False, "gripper empty"),
            "fails": (handle.abort, False, "object not found"),
            "gives_up": (handle.canceled, False, "worker in the way"),
        }.get(task)
        if result is not None:
            end, success, message = result
            end(self.types.message(a.result, success=success, message=message))
            return
        while not self.release.wait(0.005):
            if handle.cancel_requested.is_set():
                handle.canceled(self.types.message(a.result, success=False, message="canceled"))
                return
        handle.succeed(self.types.message(a.result, success=True, message="done"))

    def running(self) -> list[ServerGoalHandle]:
        return [h for h in self.server.goals() if not h.status.terminal]


def _goal(types: RosTypes, task: str) -> Any:
    return types.message(types.execute_task.goal, task_id=task, action_type="PickAndPlace", parameters=[])


def _settle(tracker: GoalTracker) -> Verdict:
    """Poll as ticks would until the verdict is final."""
    pause = threading.Event()
    for _ in range(int(WAIT / 0.005)):
        verdict = tracker.poll()
        if verdict.status != RUNNING:
            return verdict
        pause.wait(0.005)
    return tracker.poll()


@pytest.fixture()
def robot_and_client(make_node: MakeNode, types: RosTypes) -> tuple[Robot, ActionClient]:
    robot = Robot(make_node("robot"), types)
    client = ActionClient(make_node("tree"), NAME, types.execute_task)
    assert client.wait_for_server(WAIT)
    return robot, client


@pytest.mark.parametrize(
    ("task", "expected"),
    [
        ("ok", Verdict(SUCCESS, "placed")),
        ("nope", Verdict(FAILURE, "the robot reports failure: gripper empty")),
        ("fails", Verdict(FAILURE, "the goal was aborted by the robot: object not found")),
        ("gives_up", Verdict(FAILURE, "the goal was canceled by the robot: worker in the way")),
        ("refused", Verdict(FAILURE, "/costbt/execute_task: the goal was rejected")),
    ],
)
def test_verdicts(robot_and_client: Any, types: RosTypes, task: str, expected: Verdict) -> None:
    _robot, client = robot_and_client
    tracker = GoalTracker(client, answer_timeout=WAIT)
    assert tracker.start(_goal(types, task)).status in (RUNNING, expected.status)
    assert _settle(tracker) == expected
    assert tracker.poll() == expected  # final


def test_running_until_the_result(robot_and_client: Any, types: RosTypes) -> None:
    robot, client = robot_and_client
    tracker = GoalTracker(client, answer_timeout=WAIT)
    tracker.start(_goal(types, "long"))
    assert robot.started.acquire(timeout=WAIT)
    assert tracker.poll() == Verdict(RUNNING)
    robot.release.set()
    assert _settle(tracker) == Verdict(SUCCESS, "done")


def test_server_absent_fails_when_the_answer_timeout_passes(make_node: MakeNode, types: RosTypes) -> None:
    client = ActionClient(make_node("tree"), NAME, types.execute_task)
    now = [100.0]
    tracker = GoalTracker(client, answer_timeout=2.0, clock=lambda: now[0])
    assert tracker.start(_goal(types, "ok")) == Verdict(RUNNING)
    now[0] = 101.9
    assert tracker.poll() == Verdict(RUNNING)
    now[0] = 102.0
    assert tracker.poll() == Verdict(FAILURE, "/costbt/execute_task: no action server answered within 2 s")


def test_halt_cancels_and_waits_for_the_acknowledgement(robot_and_client: Any, types: RosTypes) -> None:
    robot, client = robot_and_client
    tracker = GoalTracker(client, answer_timeout=WAIT)
    tracker.start(_goal(types, "long"))
    assert robot.started.acquire(timeout=WAIT)
    assert _until_running(tracker)
    assert tracker.halt(WAIT)
    assert tracker.verdict == Verdict(FAILURE, "halted")
    assert tracker.handle is not None
    assert tracker.handle.result.result(timeout=WAIT).status == GoalStatus.CANCELED
    assert robot.running() == []


def _until_running(tracker: GoalTracker) -> bool:
    pause = threading.Event()
    for _ in range(int(WAIT / 0.005)):
        if tracker.handle is not None:
            return True
        tracker.poll()
        pause.wait(0.005)
    return False


def test_halt_of_an_ended_goal_sends_nothing(robot_and_client: Any, types: RosTypes) -> None:
    _robot, client = robot_and_client
    tracker = GoalTracker(client, answer_timeout=WAIT)
    tracker.start(_goal(types, "ok"))
    assert _settle(tracker).status == SUCCESS
    assert tracker.halt(WAIT)
    assert tracker.verdict == Verdict(SUCCESS, "placed")


def test_ctrl_c_cancels_every_goal(robot_and_client: Any, types: RosTypes) -> None:
    robot, client = robot_and_client
    trackers = [GoalTracker(client, answer_timeout=WAIT) for _ in range(3)]
    for i, tracker in enumerate(trackers):
        tracker.start(_goal(types, f"long{i}"))
    for _ in trackers:
        assert robot.started.acquire(timeout=WAIT)
    assert all(_until_running(t) for t in trackers)
    assert len(robot.running()) == 3
    assert cancel_all(client, WAIT) == []
    assert robot.server.join(WAIT)
    assert robot.running() == []
    assert [t.handle.result.result(timeout=WAIT).status for t in trackers if t.handle] == [GoalStatus.CANCELED] * 3


def test_server_going_away_fails_the_running_goal(make_node: MakeNode, types: RosTypes) -> None:
    warnings: list[str] = []
    robot_node = make_node("robot", warn=warnings.append)
    robot = Robot(robot_node, types)
    client = ActionClient(make_node("tree"), NAME, types.execute_task)
    assert client.wait_for_server(WAIT)
    tracker = GoalTracker(client, answer_timeout=WAIT)
    tracker.start(_goal(types, "long"))
    assert robot.started.acquire(timeout=WAIT)
    assert _until_running(tracker)
    robot_node.close()  # the robot process dies with the goal running
    assert _settle(tracker) == Verdict(FAILURE, "/costbt/execute_task: the action server went away while the goal ran")
    robot.release.set()  # its goal thread ends; writing on the closed node is a warning there
    assert robot.server.join(WAIT)
