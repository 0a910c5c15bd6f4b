"""ROS leaves declared in a document (declared.py): port ↔ field mappings, check_types, and the leaves end to end.

The declarations are built as the front ends build them (``RosLeaf``/``RosPortMap``); the servers,
publishers and subscribers are costbt's own on other participants of the test's private domain.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from ros2_waits import WAIT, wait_until
from test_ros2_ros_nodes_support import Runner, leaf_types, peer, runner, tree

from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.declared import CODES, check_types, with_declared
from costbt_backends.ros2.fields import convert, message_value, port_value
from costbt_backends.ros2.interfaces import FieldInfo, RosTypes
from costbt_backends.ros2.node import Reply, Ros2Node
from costbt_dsl import Factory
from costbt_dsl.diagnostics import SourceSpan
from costbt_dsl.ir.ros import RosLeaf, RosPortMap, RosSettings
from costbt_dsl.runtime.status import FAILURE, RUNNING, SUCCESS

__all__ = ["leaf_types", "peer", "runner"]  # the fixtures, used by name

NAV = "costbt_test_interfaces/action/NavigateToPose"
TRIGGER = "costbt_test_interfaces/srv/Trigger"
MakePeer = Callable[[str], Ros2Node]
MakeRunner = Callable[..., Runner]
DOC = "nodes.xml"


def _at(line: int) -> SourceSpan:
    return SourceSpan(DOC, line, 5)


def _map(port: str, field: str, role: str = "input", default: str | None = None, line: int = 1) -> RosPortMap:
    return RosPortMap(port, field, role, default, span=_at(line), field_spans=(("field", SourceSpan(DOC, line, 20)),))  # type: ignore[arg-type]


NAVIGATE = RosLeaf(
    "NavigateToPose",
    "action",
    "navigate_to_pose",
    NAV,
    ports=(
        _map("x", "pose.pose.position.x"),
        _map("y", "pose.pose.position.y", default="0.5"),
        _map("frame", "pose.header.frame_id", default="map"),
        _map("error_code", "error_code", "output"),
        _map("distance", "distance_remaining", "feedback"),
    ),
    options=(("server_timeout", str(WAIT)), ("result_timeout", "30")),
    span=_at(1),
)
RESET = RosLeaf(
    "Reset",
    "service",
    "/reset",
    TRIGGER,
    ports=(_map("message", "message", "output"),),
    options=(("success_field", "success"),),
)
SAY = RosLeaf("Say", "publisher", "/chatter", "std_msgs/msg/String", ports=(_map("text", "data"),))
BATTERY = RosLeaf(
    "BatteryOk",
    "subscriber",
    "/battery_state",
    "sensor_msgs/msg/BatteryState",
    ports=(_map("percentage", "percentage", "output"),),
    options=(("qos", "sensor_data"), ("success_field", "present")),
)
SETTINGS = RosSettings(interfaces=("interfaces",))


# --- fields ---------------------------------------------------------------------------------------


def _info(text: str, base: str | None, is_array: bool = False, size: int = 0) -> FieldInfo:
    return FieldInfo("f", text, base, None, is_array, size)


def test_port_values_convert_to_the_field_type() -> None:
    assert convert("42", _info("int32", "int32")) == 42
    assert convert(3, _info("float64", "float64")) == 3.0
    assert convert("TRUE", _info("bool", "bool")) is True
    assert convert(7, _info("string", "string")) == "7"
    array = convert("1;2;3", _info("int32[]", "int32", True))
    assert array.dtype == np.int32 and array.tolist() == [1, 2, 3]
    assert convert("a; b", _info("string[]", "string", True)) == ["a", "b"]
    assert convert([1.5, 2], _info("float64[2]", "float64", True, 2)).tolist() == [1.5, 2.0]
    assert convert("", _info("float64[]", "float64", True)).tolist() == []
    assert port_value(np.array([1, 2], dtype=np.int32)) == [1, 2]
    assert type(port_value(np.float32(0.5))) is float


@pytest.mark.parametrize(
    ("value", "info", "why"),
    [
        ("3.5", _info("int32", "int32"), "not an integer"),
        ("300", _info("uint8", "uint8"), "outside uint8's range 0..255"),
        ("maybe", _info("bool", "bool"), "not a bool"),
        ("x", _info("float64", "float64"), "not a number"),
        ("1;2", _info("float64[3]", "float64", True, 3), "needs 3 values, got 2"),
        ("1", _info("geometry_msgs/msg/Pose", None), "which a port value cannot set"),
    ],
)
def test_port_values_that_do_not_fit_say_why(value: str, info: FieldInfo, why: str) -> None:
    with pytest.raises(ValueError, match=why):
        convert(value, info)


# --- check_types ----------------------------------------------------------------------------------


def _check(*leaves: RosLeaf) -> list[str]:
    diagnostics = check_types(leaves, SETTINGS, Path(__file__).parent)
    assert all(d.code in CODES for d in diagnostics)
    return [f"{d.span}: {d.code}: {d.message}" for d in diagnostics]


def test_well_typed_declarations_have_no_diagnostics(leaf_types: RosTypes) -> None:
    assert _check(NAVIGATE, RESET, SAY, BATTERY) == []


def test_an_unknown_type_or_one_of_another_kind_is_ros201(leaf_types: RosTypes) -> None:
    unknown = RosLeaf("Go", "action", "/go", "nav9_msgs/action/Go", span=_at(3), field_spans=(("type", _at(4)),))
    wrong_kind = RosLeaf("Talk", "service", "/talk", "std_msgs/msg/String", span=_at(7))
    lines = _check(unknown, wrong_kind)
    assert len(lines) == 2
    assert lines[0].startswith(f"{DOC}:4:5: ROS201: 'Go': nav9_msgs/action/Go is not an action type: ")
    assert "nav9_msgs" in lines[0]
    assert lines[1].startswith(f"{DOC}:7:5: ROS201: 'Talk': std_msgs/msg/String is not a service type")


def test_an_unknown_field_lists_the_fields_at_its_level(leaf_types: RosTypes) -> None:
    leaf = RosLeaf("Go", "action", "/go", NAV, ports=(_map("x", "pose.pose.positon.x", line=9),))
    (line,) = _check(leaf)
    assert line.startswith(f"{DOC}:9:20: ROS202: 'Go': the goal of {NAV} has no field pose.pose.positon.x: ")
    assert "its fields: position (geometry_msgs/msg/Point), orientation (geometry_msgs/msg/Quaternion)" in line


def test_a_field_in_the_wrong_section_is_ros202(leaf_types: RosTypes) -> None:
    leaf = RosLeaf("Go", "action", "/go", NAV, ports=(_map("code", "error_code", "feedback", line=2),))
    (line,) = _check(leaf)
    assert f"ROS202: 'Go': the feedback of {NAV} has no field error_code" in line
    assert "distance_remaining (float32)" in line


def test_a_field_a_port_cannot_set_is_ros203(leaf_types: RosTypes) -> None:
    leaf = RosLeaf("Path", "publisher", "/plan", "nav_msgs/msg/Path", ports=(_map("poses", "poses", line=5),))
    (line,) = _check(leaf)
    assert line.startswith(f"{DOC}:5:20: ROS203: 'Path': port 'poses' maps to poses, a geometry_msgs/msg/PoseStamped[]")


def test_a_whole_message_field_takes_a_message_or_a_mapping(leaf_types: RosTypes) -> None:
    """Nav2's trees pass whole messages between leaves (``goal="{goal}"``, ``path="{path}"``)."""
    leaf = RosLeaf(
        "Go", "action", "/go", NAV, ports=(_map("pose", "pose", default="{header: {frame_id: map}}", line=5),)
    )
    assert _check(leaf) == []
    bad_default = RosLeaf("Go", "action", "/go", NAV, ports=(_map("pose", "pose", default="{heading: 1}", line=7),))
    (line,) = _check(bad_default)
    assert "ROS204" in line and "has no field 'heading'; its fields: header, pose" in line
    pose = message_value(
        leaf_types, "{header: {frame_id: map}, pose: {position: {x: 2.5}}}", "geometry_msgs/msg/PoseStamped"
    )
    assert (pose.header.frame_id, pose.pose.position.x, pose.pose.orientation.w) == ("map", 2.5, 1.0)
    assert message_value(leaf_types, pose, "geometry_msgs/msg/PoseStamped") is pose
    from_blackboard = {"header": {"frame_id": "odom"}, "pose": {"position": {"x": 1, "y": "2"}}}
    assert message_value(leaf_types, from_blackboard, "geometry_msgs/msg/PoseStamped").pose.position.y == 2.0
    path = message_value(leaf_types, {"poses": [{"pose": {"position": {"x": 1}}}, pose]}, "nav_msgs/msg/Path")
    assert [p.pose.position.x for p in path.poses] == [1.0, 2.5]
    with pytest.raises(ValueError, match="a geometry_msgs/msg/PoseStamped is not a nav_msgs/msg/Path"):
        message_value(leaf_types, pose, "nav_msgs/msg/Path")
    with pytest.raises(ValueError, match="is not a geometry_msgs/msg/Point nor a mapping"):
        message_value(leaf_types, "3.5", "geometry_msgs/msg/Point")


def test_a_default_that_does_not_convert_is_ros204(leaf_types: RosTypes) -> None:
    leaf = RosLeaf("Go", "action", "/go", NAV, ports=(_map("x", "pose.pose.position.x", default="far", line=6),))
    (line,) = _check(leaf)
    assert line.startswith(f"{DOC}:6:5: ROS204: 'Go': the default 'far' of port 'x' does not fit pose.pose.position.x")


def test_success_field_must_exist_and_be_a_bool(leaf_types: RosTypes) -> None:
    missing = RosLeaf("A", "service", "/a", TRIGGER, options=(("success_field", "ok"),), span=_at(2))
    not_bool = RosLeaf("B", "service", "/b", TRIGGER, options=(("success_field", "message"),), span=_at(3))
    lines = _check(missing, not_bool)
    assert lines[0].startswith(f"{DOC}:2:5: ROS202: 'A': the response of {TRIGGER} has no field ok: ")
    assert lines[1] == f"{DOC}:3:5: ROS205: 'B': success_field message is a string, not a bool"


def test_unreadable_interface_folders_are_ros206(tmp_path: Path, leaf_types: RosTypes) -> None:
    bad = tmp_path / "bad_pkg" / "msg"
    bad.mkdir(parents=True)
    (bad / "Broken.msg").write_text("notatype field\n")
    settings = RosSettings(interfaces=(str(tmp_path),), span=_at(1))
    diagnostics = check_types([SAY], settings, tmp_path)
    assert [d.code for d in diagnostics] == ["ROS206"]


# --- end to end -----------------------------------------------------------------------------------


def _factory(*leaves: RosLeaf) -> Factory:
    return with_declared(Factory(), leaves)


class Navigator:
    """A NavigateToPose server: feedback with the distance left, then SUCCEEDED with error_code 0 (or ``code``)."""

    def __init__(self, node: Ros2Node, code: int = 0, hold: bool = False) -> None:
        self.types = node.types
        self.action = node.types.action(NAV)
        self.code = code
        self.hold = hold
        self.goals: list[Any] = []
        self.canceled = threading.Event()
        ActionServer(node, "/navigate_to_pose", self.action, self.execute)

    def execute(self, handle: ServerGoalHandle) -> None:
        self.goals.append(handle.goal)
        feedback = self.types.default(self.action.feedback)
        for left in (2.0, 1.0):
            feedback.distance_remaining = left
            handle.publish_feedback(feedback)
            threading.Event().wait(0.02)
        while self.hold and not handle.cancel_requested.wait(0.005):
            pass
        result = self.types.default(self.action.result)
        if handle.cancel_requested.is_set():
            self.canceled.set()
            handle.canceled(result)
            return
        result.error_code = self.code
        handle.succeed(result) if self.code == 0 else handle.abort(result)


def test_a_declared_action_sets_goal_fields_and_writes_feedback_and_result(peer: MakePeer, runner: MakeRunner) -> None:
    server = Navigator(peer("nav2"))
    r = runner(
        _factory(NAVIGATE),
        tree('<NavigateToPose x="1.5" error_code="{code}" distance="{left}"/>'),
    )
    assert r.run() == SUCCESS
    (goal,) = server.goals
    assert (goal.pose.pose.position.x, goal.pose.pose.position.y, goal.pose.header.frame_id) == (1.5, 0.5, "map")
    assert r.value("code") == 0
    assert r.value("left") == pytest.approx(1.0)  # the last feedback


def test_a_declared_action_whose_goal_is_aborted_fails_with_the_result_written(
    peer: MakePeer, runner: MakeRunner
) -> None:
    Navigator(peer("nav2"), code=104)
    r = runner(_factory(NAVIGATE), tree('<NavigateToPose x="1" error_code="{code}"/>'))
    assert r.run() == FAILURE
    assert r.value("code") == 104
    assert r.observer.reasons() == ["/navigate_to_pose: the goal was aborted by the server"]


def test_a_declared_action_can_be_retargeted_and_is_canceled_on_halt(peer: MakePeer, runner: MakeRunner) -> None:
    node = peer("nav2")
    action = node.types.action(NAV)
    canceled = threading.Event()

    def execute(handle: ServerGoalHandle) -> None:
        handle.cancel_requested.wait(WAIT)
        canceled.set()
        handle.canceled(node.types.default(action.result))

    ActionServer(node, "/robot2/navigate", action, execute)
    r = runner(_factory(NAVIGATE), tree('<NavigateToPose x="1" action_name="/robot2/navigate"/>'))
    assert wait_until(lambda: r.step() == RUNNING and bool(r.session.services.endpoints().action_clients()[0].goals()))
    r.session.halt()
    assert canceled.wait(WAIT)


def test_a_bad_port_value_fails_the_leaf_with_the_reason(peer: MakePeer, runner: MakeRunner) -> None:
    Navigator(peer("nav2"))
    r = runner(_factory(NAVIGATE), tree('<NavigateToPose x="{where}"/>'))
    r.session.root_bb.set("where", "nowhere")
    assert r.run() == FAILURE
    (reason,) = r.observer.reasons()
    assert reason.startswith("'NavigateToPose': port 'x' cannot set pose.pose.position.x: 'nowhere' is not a number")


def _trigger(node: Ros2Node, success: bool) -> None:
    service = node.types.service(TRIGGER)

    def handle(_request: Any, reply: Reply) -> None:
        reply(node.types.message(service.response, success=success, message="reset done" if success else "stuck"))

    node.service("/reset", service.request, service.response, handle)


@pytest.mark.parametrize(("success", "status"), [(True, SUCCESS), (False, FAILURE)])
def test_a_declared_service_maps_the_response_and_checks_success_field(
    peer: MakePeer, runner: MakeRunner, success: bool, status: int
) -> None:
    _trigger(peer("server"), success)
    r = runner(_factory(RESET), tree('<Reset message="{msg}"/>'))
    assert r.run() == status
    assert r.value("msg") == ("reset done" if success else "stuck")
    assert r.observer.reasons() == ([] if success else ["'Reset': the response's success is false"])


def test_declared_topic_leaves_publish_and_read(peer: MakePeer, runner: MakeRunner) -> None:
    node = peer("robot")
    heard: list[str] = []
    node.subscription("/chatter", "std_msgs/msg/String", lambda m: heard.append(m.data))
    battery = node.publisher("/battery_state", "sensor_msgs/msg/BatteryState", ros_qos.SENSOR_DATA)
    r = runner(
        _factory(SAY, BATTERY),
        tree('<Sequence><BatteryOk percentage="{pct}"/><Say text="charged"/></Sequence>'),
    )
    assert r.step() == FAILURE  # no battery message yet
    assert wait_until(lambda: battery.matched() > 0)
    message = node.types.default("sensor_msgs/msg/BatteryState")
    message.percentage, message.present = 0.8, True
    battery.publish(message)
    endpoints = r.session.services.endpoints()
    chatter = endpoints.publisher("/chatter", "std_msgs/msg/String", ros_qos.DEFAULT)
    assert wait_until(lambda: chatter.matched() > 0)
    assert wait_until(lambda: r.step() == SUCCESS)
    assert r.value("pct") == pytest.approx(0.8)
    assert wait_until(lambda: heard[:1] == ["charged"])


def test_a_declared_leaf_is_a_node_type_with_its_ports_and_options() -> None:
    from costbt_backends.ros2 import RosActionNode, RosTopicSubNode
    from costbt_backends.ros2.declared import declared_class

    nav, battery = declared_class(NAVIGATE), declared_class(BATTERY)
    assert issubclass(nav, RosActionNode) and issubclass(battery, RosTopicSubNode)
    ports = {p.name: (p.direction, p.default) for p in nav.provided_ports}
    assert ports == {
        "action_name": ("input", "navigate_to_pose"),
        "x": ("input", None),
        "y": ("input", "0.5"),
        "frame": ("input", "map"),
        "error_code": ("output", None),
        "distance": ("output", None),
    }
    assert (nav.server_timeout, nav.accept_timeout, nav.result_timeout, nav.cancel_timeout) == (WAIT, 5.0, 30.0, 2.0)
    assert (battery.qos, battery.max_age, battery.success_field) == ("sensor_data", 0.0, "present")
    registered = with_declared(Factory(), [NAVIGATE, BATTERY]).registrations
    assert sorted(registered) == ["BatteryOk", "NavigateToPose"]
    assert registered["NavigateToPose"].kind == "action" and registered["BatteryOk"].kind == "condition"
    assert registered["NavigateToPose"].origin == "document"
