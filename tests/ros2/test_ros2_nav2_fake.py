"""The Nav2 example's fake Nav2 (examples/nav2/fake_nav2.py) driven with costbt's own clients over loopback DDS.

fake_nav2.py runs as a subprocess on the test's domain; the test is a Nav2 client: plan → path →
follow → success, a planning failure (``--fail-planning``) → ABORTED, cancel, the behaviors, the
costmap services; and the interface package loads with the fields Nav2 Humble defines.
"""

from __future__ import annotations

import math
import subprocess
import sys
from collections.abc import Iterator
from typing import Any

import pytest
from ros2_waits import WAIT, wait_until
from test_ros2_nav2_support import FAKE_NAV2, NAV2_INTERFACES, fake_nav2, nav2_types

from costbt_backends.ros2.action_client import ActionClient, GoalOutcome
from costbt_backends.ros2.action_common import GoalStatus
from costbt_backends.ros2.interfaces import RosTypes, load_types
from costbt_backends.ros2.node import Ros2Node, ServiceUnavailable

GOALS_SECTION = {
    "ComputePathToPose": ["goal", "start", "planner_id", "use_start"],
    "FollowPath": ["path", "controller_id", "goal_checker_id"],
    "Spin": ["target_yaw", "time_allowance"],
    "Wait": ["time"],
    "BackUp": ["target", "speed", "time_allowance"],
    "NavigateToPose": ["pose", "behavior_tree"],
}


@pytest.fixture(scope="module")
def types() -> RosTypes:
    """costbt_interfaces with the example's nav2_msgs (this module's own: the conftest's has no nav2_msgs)."""
    return nav2_types()


@pytest.fixture()
def node(domain: int, types: RosTypes) -> Iterator[Ros2Node]:
    """The test's client node on its loopback domain."""
    made = Ros2Node("nav2_client", types=types, domain_id=domain)
    yield made
    made.close()


def test_the_interface_package_has_nav2_humbles_fields() -> None:
    types = load_types(paths=[NAV2_INTERFACES])
    for name, fields in GOALS_SECTION.items():
        action = types.action(f"nav2_msgs/action/{name}")
        assert [f.name for f in types.fields(action.goal)] == fields
    plan = types.action("nav2_msgs/ComputePathToPose")
    assert types.field_path(plan.result, "path").ros_type_text == "nav_msgs/msg/Path"
    assert types.field_path(plan.goal, "goal.pose.position.x").base == "float64"
    follow = types.action("nav2_msgs/action/FollowPath")
    assert [f.name for f in types.fields(follow.feedback)] == ["distance_to_goal", "speed"]
    clear = types.service("nav2_msgs/srv/ClearEntireCostmap")
    assert [f.ros_type_text for f in types.fields(clear.request)] == ["std_msgs/msg/Empty"]


def _pose(types: RosTypes, x: float, y: float, frame: str = "map") -> Any:
    pose = types.default("geometry_msgs/msg/PoseStamped")
    pose.header.frame_id = frame
    pose.pose.position.x = x
    pose.pose.position.y = y
    pose.pose.orientation.w = 1.0
    return pose


def _client(node: Ros2Node, name: str, action: str, feedback: list[Any] | None = None) -> ActionClient:
    sink = None if feedback is None else (lambda _goal_id, message: feedback.append(message))
    client = ActionClient(node, name, node.types.action(action), feedback=sink)
    assert client.wait_for_server(WAIT)
    return client


def _run(client: ActionClient, goal: Any) -> GoalOutcome:
    handle = client.send_goal(goal, WAIT)
    assert handle.accepted
    return handle.result.result(3 * WAIT)


def test_plan_then_follow_succeeds_with_a_straight_path_and_feedback(node: Ros2Node, types: RosTypes) -> None:
    with fake_nav2("--speed", "20") as nav2:
        plan = types.action("nav2_msgs/action/ComputePathToPose")
        goal = types.default(plan.goal)
        goal.goal = _pose(types, 2.0, 1.0)
        goal.planner_id = "GridBased"
        planned = _run(_client(node, "/compute_path_to_pose", plan.name), goal)
        assert planned.status == GoalStatus.SUCCEEDED
        path = planned.result.path
        first, last = path.poses[0].pose.position, path.poses[-1].pose.position
        assert (first.x, first.y) == (0.0, 0.0)  # from the robot, at the origin
        assert (last.x, last.y) == (2.0, 1.0)
        assert path.header.frame_id == "map"
        assert len(path.poses) == math.ceil(math.hypot(2.0, 1.0) / 0.1) + 1

        follow = types.action("nav2_msgs/action/FollowPath")
        feedback: list[Any] = []
        order = types.default(follow.goal)
        order.path = path
        order.controller_id = "FollowPath"
        followed = _run(_client(node, "/follow_path", follow.name, feedback), order)
        assert followed.status == GoalStatus.SUCCEEDED
        # feedback and result come on different topics: the last feedback may follow the result
        assert wait_until(lambda: bool(feedback) and feedback[-1].distance_to_goal < 1e-6), feedback[-1:]
        distances = [f.distance_to_goal for f in feedback]
        assert distances == sorted(distances, reverse=True)
        assert distances[-1] == pytest.approx(0.0, abs=1e-6)

        # the robot is at the path's end now: the next plan starts there
        goal.goal = _pose(types, 0.0, 0.0)
        again = _run(_client(node, "/compute_path_to_pose", plan.name), goal)
        start = again.result.path.poses[0].pose.position
        assert (start.x, start.y) == pytest.approx((2.0, 1.0))
    assert nav2.events() == [
        ("/compute_path_to_pose", "goal"),
        ("/compute_path_to_pose", "succeeded"),
        ("/follow_path", "goal"),
        ("/follow_path", "succeeded"),
        ("/compute_path_to_pose", "goal"),
        ("/compute_path_to_pose", "succeeded"),
    ]


def test_fail_planning_aborts_the_first_goals_then_plans(node: Ros2Node, types: RosTypes) -> None:
    with fake_nav2("--fail-planning", "2", "--speed", "20") as nav2:
        plan = types.action("nav2_msgs/action/ComputePathToPose")
        client = _client(node, "/compute_path_to_pose", plan.name)
        goal = types.default(plan.goal)
        goal.goal = _pose(types, 1.0, 0.0)
        outcomes = [_run(client, goal) for _ in range(3)]
    assert [o.status for o in outcomes] == [GoalStatus.ABORTED, GoalStatus.ABORTED, GoalStatus.SUCCEEDED]
    assert list(outcomes[0].result.path.poses) == []
    assert [e for s, e in nav2.events() if s == "/compute_path_to_pose"] == ["goal", "aborted"] * 2 + [
        "goal",
        "succeeded",
    ]


def test_use_start_plans_from_the_given_start(node: Ros2Node, types: RosTypes) -> None:
    with fake_nav2("--speed", "20"):
        plan = types.action("nav2_msgs/action/ComputePathToPose")
        goal = types.default(plan.goal)
        goal.goal = _pose(types, 1.0, 1.0)
        goal.start = _pose(types, -1.0, 1.0)
        goal.use_start = True
        path = _run(_client(node, "/compute_path_to_pose", plan.name), goal).result.path
    assert (path.poses[0].pose.position.x, path.poses[0].pose.position.y) == (-1.0, 1.0)
    assert len(path.poses) == 21


def test_behaviors_take_their_time_and_report_progress(node: Ros2Node, types: RosTypes) -> None:
    with fake_nav2("--speed", "50") as nav2:
        spin = types.action("nav2_msgs/action/Spin")
        spun: list[Any] = []
        goal = types.default(spin.goal)
        goal.target_yaw = 1.57
        goal.time_allowance.sec = 10
        outcome = _run(_client(node, "/spin", spin.name, spun), goal)
        assert outcome.status == GoalStatus.SUCCEEDED
        assert outcome.result.total_elapsed_time.sec >= 1  # 1.57 rad at 1 rad/s, simulated
        assert wait_until(lambda: bool(spun) and abs(spun[-1].angular_distance_traveled - 1.57) < 1e-5)

        backup = types.action("nav2_msgs/action/BackUp")
        goal = types.default(backup.goal)
        goal.target.x = 0.3
        goal.speed = 0.05
        goal.time_allowance.sec = 10
        assert _run(_client(node, "/backup", backup.name), goal).status == GoalStatus.SUCCEEDED

        goal.time_allowance.sec = 2  # 0.3 m at 0.05 m/s needs 6 s
        assert _run(_client(node, "/backup", backup.name), goal).status == GoalStatus.ABORTED

        wait = types.action("nav2_msgs/action/Wait")
        left: list[Any] = []
        goal = types.default(wait.goal)
        goal.time.sec = 5
        assert _run(_client(node, "/wait", wait.name, left), goal).status == GoalStatus.SUCCEEDED
        assert wait_until(lambda: bool(left) and (left[-1].time_left.sec, left[-1].time_left.nanosec) == (0, 0))
    assert [(s, e) for s, e in nav2.events() if e != "goal"] == [
        ("/spin", "succeeded"),
        ("/backup", "succeeded"),
        ("/backup", "aborted"),
        ("/wait", "succeeded"),
    ]


def test_a_canceled_goal_ends_canceled(node: Ros2Node, types: RosTypes) -> None:
    with fake_nav2() as nav2:
        wait = types.action("nav2_msgs/action/Wait")
        client = _client(node, "/wait", wait.name)
        goal = types.default(wait.goal)
        goal.time.sec = 600
        handle = client.send_goal(goal, WAIT)
        assert nav2.wait_for("/wait", "goal")
        assert handle.cancel(WAIT)
        assert handle.result.result(WAIT).status == GoalStatus.CANCELED
    assert nav2.events()[-1] == ("/wait", "canceled")


def test_a_newer_goal_preempts_the_older_one(node: Ros2Node, types: RosTypes) -> None:
    with fake_nav2():
        wait = types.action("nav2_msgs/action/Wait")
        client = _client(node, "/wait", wait.name)
        goal = types.default(wait.goal)
        goal.time.sec = 600
        older = client.send_goal(goal, WAIT)
        goal.time.sec = 0
        newer = client.send_goal(goal, WAIT)
        assert newer.result.result(WAIT).status == GoalStatus.SUCCEEDED
        assert older.result.result(WAIT).status == GoalStatus.ABORTED


def _call(client: Any, request: Any, attempts: int = 3) -> Any:
    """The response to ``request``, asking again when a reply is lost.

    A service's reply writer may not have matched a new client's reply reader yet (discovery is
    not symmetric); ``ServiceServer`` waits ``REPLY_MATCH_TIMEOUT`` (1 s) for it, then replies anyway,
    and on a loaded machine that reply can be lost. The next request finds the match made.
    """
    for _ in range(attempts - 1):
        try:
            return client.call(request, WAIT)
        except ServiceUnavailable:
            continue
    return client.call(request, WAIT)


def test_the_costmap_services_answer_and_are_logged(node: Ros2Node, types: RosTypes) -> None:
    clear = types.service("nav2_msgs/srv/ClearEntireCostmap")
    names = ["/global_costmap/clear_entirely_global_costmap", "/local_costmap/clear_entirely_local_costmap"]
    with fake_nav2() as nav2:
        for name in names:
            client = node.client(name, clear.request, clear.response)
            assert client.wait_for_service(WAIT)
            assert _call(client, types.default(clear.request)) is not None
    logged = [server for server, event in nav2.events() if event == "called"]
    assert [s for k, s in enumerate(logged) if k == 0 or logged[k - 1] != s] == names  # a retried call: logged twice


def test_sigterm_while_a_goal_runs_aborts_it_and_exits_0(node: Ros2Node, types: RosTypes) -> None:
    with fake_nav2() as nav2:
        wait = types.action("nav2_msgs/action/Wait")
        goal = types.default(wait.goal)
        goal.time.sec = 600
        handle = _client(node, "/wait", wait.name).send_goal(goal, WAIT)
        assert nav2.wait_for("/wait", "goal")
        code, err = nav2.stop()
        assert code == 0, err
        assert handle.result.result(WAIT).status == GoalStatus.ABORTED


@pytest.mark.parametrize("flags", [["--speed", "0"], ["--speed", "nan"], ["--fail-planning", "-1"]])
def test_bad_flags_are_one_line_and_exit_2(flags: list[str]) -> None:
    done = subprocess.run(
        [sys.executable, str(FAKE_NAV2), *flags], capture_output=True, text=True, timeout=3 * WAIT, check=False
    )
    assert done.returncode == 2
    assert "Traceback" not in done.stderr
    assert "error: --" in done.stderr.strip().splitlines()[-1]


def test_a_bad_domain_id_is_one_line_and_exit_1(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ROS_DOMAIN_ID", "robot")
    command = [sys.executable, str(FAKE_NAV2)]
    done = subprocess.run(command, capture_output=True, text=True, timeout=3 * WAIT, check=False)
    assert done.returncode == 1
    assert done.stderr.strip().splitlines() == ["fake_nav2: ROS_DOMAIN_ID='robot' is not an integer"]
