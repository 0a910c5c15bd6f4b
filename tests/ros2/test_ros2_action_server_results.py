"""The action server's own results (an executor that forgets to end its goal, an unknown goal id) for any result type.

The server made them from hand-written defaults that knew only base fields and sequences, so an
action whose result holds a nested message (Nav2's ComputePathToPose: a ``nav_msgs/Path``) could
not be aborted or answered: the goal never ended.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from pathlib import Path

import pytest
from ros2_waits import WAIT

from costbt_backends.ros2.action_client import ActionClient
from costbt_backends.ros2.action_common import GoalStatus, new_goal_id, uuid_message
from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.interfaces import RosTypes, load_types
from costbt_backends.ros2.node import Ros2Node

NAV2 = Path(__file__).resolve().parents[2] / "examples" / "nav2" / "interfaces"
PLAN = "nav2_msgs/action/ComputePathToPose"


@pytest.fixture()
def nav2() -> RosTypes:
    return load_types(paths=[NAV2])


@pytest.fixture()
def nav2_node(domain: int, nav2: RosTypes) -> Iterator[Callable[[str], Ros2Node]]:
    """Nodes with Nav2's types on the test's domain, closed afterwards."""
    made: list[Ros2Node] = []

    def make(name: str) -> Ros2Node:
        made.append(Ros2Node(name, types=nav2, domain_id=domain))
        return made[-1]

    yield make
    for node in reversed(made):
        node.close()


def test_a_goal_the_executor_leaves_open_is_aborted_with_a_nested_result(
    nav2: RosTypes, nav2_node: Callable[[str], Ros2Node]
) -> None:
    types = nav2
    action = types.action(PLAN)

    def execute(handle: ServerGoalHandle) -> None:
        return None  # forgets to succeed or abort

    ActionServer(nav2_node("planner"), "/compute_path_to_pose", action, execute)
    client = ActionClient(nav2_node("tree"), "/compute_path_to_pose", action)
    assert client.wait_for_server(WAIT)
    handle = client.send_goal(types.default(action.goal), timeout=WAIT)
    outcome = handle.result.result(timeout=WAIT)
    assert outcome.status == GoalStatus.ABORTED
    assert list(outcome.result.path.poses) == []


def test_an_unknown_goal_id_is_answered_with_a_default_nested_result(
    nav2: RosTypes, nav2_node: Callable[[str], Ros2Node]
) -> None:
    types = nav2
    action = types.action(PLAN)
    ActionServer(nav2_node("planner"), "/compute_path_to_pose", action, lambda h: None)
    node = nav2_node("asker")
    client = node.client(
        "/compute_path_to_pose/_action/get_result", action.get_result_request, action.get_result_response
    )
    assert client.wait_for_service(WAIT)
    response = client.call(types.message(action.get_result_request, goal_id=uuid_message(types, new_goal_id())), WAIT)
    assert GoalStatus(int(response.status)) == GoalStatus.UNKNOWN
    assert response.result.planning_time.sec == 0
