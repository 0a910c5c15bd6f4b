"""``costbt run doc.xml --backend ros2`` with leaves declared in the document: no Python for the user.

A NavigateToPose action (a Nav2-shaped interface file beside the document), a Trigger service, a
String publisher and a BatteryState subscriber, declared in XML, run against peers in the test
process; then SIGINT while the action runs cancels its goal on the server.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ros2_waits import WAIT, wait_until
from test_ros2_ros_nodes_support import TEST_INTERFACES, leaf_types, peer

from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.node import Reply, Ros2Node

__all__ = ["leaf_types", "peer"]

DOC = """<?xml version="1.0"?>
<root BTCPP_format="4" main_tree_to_execute="Main" xmlns:costbt="https://costbt.dev/xml/1">
  <BehaviorTree ID="Main">
    <Sequence>
      <RetryUntilSuccessful num_attempts="-1"><BatteryOk percentage="{battery}"/></RetryUntilSuccessful>
      <Reset message="{reset}"/>
      <NavigateToPose x="2.5" error_code="{code}" distance="{left}"/>
      <Say text="arrived"/>
    </Sequence>
  </BehaviorTree>
  <costbt:RosInterfaces path="{interfaces}"/>
  <costbt:RosNodes>
    <costbt:Action ID="NavigateToPose" action_name="navigate_to_pose"
                   type="costbt_test_interfaces/action/NavigateToPose" cancel_timeout="{cancel}">
      <costbt:Input port="x" field="pose.pose.position.x"/>
      <costbt:Input port="frame" field="pose.header.frame_id" default="map"/>
      <costbt:Output port="error_code" field="error_code"/>
      <costbt:Feedback port="distance" field="distance_remaining"/>
    </costbt:Action>
    <costbt:Service ID="Reset" service_name="reset" type="costbt_test_interfaces/srv/Trigger" success_field="success">
      <costbt:Output port="message" field="message"/>
    </costbt:Service>
    <costbt:Publisher ID="Say" topic_name="/chatter" type="std_msgs/msg/String">
      <costbt:Input port="text" field="data"/>
    </costbt:Publisher>
    <costbt:Subscriber ID="BatteryOk" topic_name="/battery_state" type="sensor_msgs/msg/BatteryState"
                       qos="transient_local" success_field="present">
      <costbt:Output port="percentage" field="percentage"/>
    </costbt:Subscriber>
  </costbt:RosNodes>
</root>
"""


class Robot:
    """The peers: a navigator (``hold``: until canceled), a reset service, a latched battery, a chatter listener."""

    def __init__(self, node: Ros2Node, hold: bool = False) -> None:
        types = node.types
        self.goals: list[Any] = []
        self.canceled = threading.Event()
        self.heard: list[str] = []
        action = types.action("costbt_test_interfaces/action/NavigateToPose")

        def execute(handle: ServerGoalHandle) -> None:
            self.goals.append(handle.goal)
            feedback = types.default(action.feedback)
            feedback.distance_remaining = 0.25
            handle.publish_feedback(feedback)
            while hold and not handle.cancel_requested.wait(0.005):
                pass
            if handle.cancel_requested.is_set():
                self.canceled.set()
                handle.canceled(types.default(action.result))
            else:
                handle.succeed(types.default(action.result))

        ActionServer(node, "/navigate_to_pose", action, execute)
        trigger = types.service("costbt_test_interfaces/srv/Trigger")

        def reset(_request: Any, reply: Reply) -> None:
            reply(types.message(trigger.response, success=True, message="reset"))

        node.service("/reset", trigger.request, trigger.response, reset)
        node.subscription("/chatter", "std_msgs/msg/String", lambda m: self.heard.append(m.data))
        battery = types.default("sensor_msgs/msg/BatteryState")
        battery.present, battery.percentage = True, 0.5
        node.publisher("/battery_state", "sensor_msgs/msg/BatteryState", ros_qos.TRANSIENT_LOCAL).publish(battery)


def _document(tmp_path: Path, cancel: float = 2.0) -> Path:
    path = tmp_path / "robot.xml"
    path.write_text(DOC.replace("{interfaces}", str(TEST_INTERFACES)).replace("{cancel}", str(cancel)))
    return path


def _command(doc: Path, *more: str) -> tuple[list[str], dict[str, str]]:
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    env.pop("COSTBT_INTERFACE_PATH", None)  # the document names its interface folder
    return [sys.executable, "-m", "costbt_dsl.cli", "run", str(doc), "--backend", "ros2", *more], env


def test_costbt_run_runs_declared_leaves(tmp_path: Path, peer: Callable[[str], Ros2Node]) -> None:
    robot = Robot(peer("robot"))
    cmd, env = _command(_document(tmp_path))
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=6 * WAIT)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.startswith("SUCCESS after")
    (goal,) = robot.goals
    assert (goal.pose.pose.position.x, goal.pose.header.frame_id) == (2.5, "map")


def test_sigint_cancels_a_declared_action_goal(tmp_path: Path, peer: Callable[[str], Ros2Node]) -> None:
    robot = Robot(peer("robot"), hold=True)
    cmd, env = _command(_document(tmp_path, cancel=WAIT))
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        assert wait_until(lambda: bool(robot.goals), timeout=6 * WAIT)
        proc.send_signal(signal.SIGINT)
        _out, err = proc.communicate(timeout=6 * WAIT)
    finally:
        proc.kill()
    assert proc.returncode == 130, err
    assert robot.canceled.wait(WAIT)  # the server saw the cancel
