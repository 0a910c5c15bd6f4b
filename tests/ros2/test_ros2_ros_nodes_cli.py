"""``costbt run TREE --backend ros2 --nodes my_nodes.py``: a tree of the user's ROS leaves against ROS peers.

The node package subclasses the ros_nodes base classes (an action, a service, a publisher, a
subscriber); the servers and the topics' other ends run in the test process on the test's domain.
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

import numpy as np
import pytest
from ros2_waits import WAIT, wait_until
from test_ros2_ros_nodes_support import TEST_INTERFACES, leaf_types, peer

from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.node import Reply, Ros2Node

__all__ = ["leaf_types", "peer"]

NODES = """
from costbt_backends.ros2 import RosActionNode, RosServiceNode, RosTopicPubNode, RosTopicSubNode
from costbt_dsl import InputPort, OutputPort


class Fibonacci(RosActionNode):
    action_type = "costbt_test_interfaces/action/Fibonacci"
    action_name = "fibonacci"
    provided_ports = (InputPort("order", int), OutputPort("sequence"))

    def set_goal(self, goal):
        goal.order = self.get_input("order")
        return True

    def on_result(self, result, status):
        self.set_output("sequence", [int(v) for v in result.sequence])
        return status == 4


class Reset(RosServiceNode):
    service_type = "costbt_test_interfaces/srv/Trigger"
    service_name = "/reset"

    def on_response(self, response):
        return bool(response.success)


class Say(RosTopicPubNode):
    topic_type = "std_msgs/msg/String"
    topic_name = "/chatter"
    provided_ports = (InputPort("text", str),)

    def set_message(self, message):
        message.data = self.get_input("text")
        return True


class BatteryOk(RosTopicSubNode):
    topic_type = "sensor_msgs/msg/BatteryState"
    topic_name = "/battery_state"
    qos = "transient_local"

    def on_message(self, message):
        return message is not None and message.present


def register(factory):
    for cls in (Fibonacci, Reset, Say, BatteryOk):
        factory.register(cls)
"""

TREE = """<root BTCPP_format="4" main_tree_to_execute="Main"><BehaviorTree ID="Main">
  <Sequence>
    <RetryUntilSuccessful num_attempts="-1"><BatteryOk/></RetryUntilSuccessful>
    <Reset/>
    <Fibonacci order="5" sequence="{seq}"/>
    <Say text="{seq}"/>
  </Sequence>
</BehaviorTree></root>
"""


def _serve(node: Ros2Node) -> threading.Event:
    types = node.types
    action = types.action("costbt_test_interfaces/action/Fibonacci")
    done = threading.Event()

    def execute(handle: ServerGoalHandle) -> None:
        sequence = [0, 1, 1, 2, 3][: int(handle.goal.order)]
        result = types.default(action.result)
        result.sequence = np.array(sequence, dtype=np.int32)
        handle.succeed(result)
        done.set()

    ActionServer(node, "/fibonacci", action, execute)
    trigger = types.service("costbt_test_interfaces/srv/Trigger")

    def reset(_request: Any, reply: Reply) -> None:
        reply(types.message(trigger.response, success=True, message="ok"))

    node.service("/reset", trigger.request, trigger.response, reset)
    return done


def test_costbt_run_runs_a_tree_of_python_ros_leaves(tmp_path: Path, peer: Callable[[str], Ros2Node]) -> None:
    node = peer("robot")
    done = _serve(node)
    heard: list[str] = []
    node.subscription("/chatter", "std_msgs/msg/String", lambda m: heard.append(m.data))
    battery = node.publisher("/battery_state", "sensor_msgs/msg/BatteryState", ros_qos.TRANSIENT_LOCAL)
    message = node.types.default("sensor_msgs/msg/BatteryState")
    message.present = True
    battery.publish(message)  # latched: the tree gets it when it joins
    (tmp_path / "my_nodes.py").write_text(NODES)
    (tmp_path / "tree.xml").write_text(TREE)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path), "COSTBT_INTERFACE_PATH": str(TEST_INTERFACES)}
    cmd = [sys.executable, "-m", "costbt_dsl.cli", "run", str(tmp_path / "tree.xml"), "--backend", "ros2"]
    cmd += ["--nodes", str(tmp_path / "my_nodes.py"), "--trace", str(tmp_path / "trace.jsonl")]
    proc = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=6 * WAIT)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.strip().startswith("SUCCESS after")
    assert done.is_set()
    # a publisher's sample may go out before the listener is matched (DDS): the leaf is SUCCESS either way
    wait_until(lambda: bool(heard), timeout=0.5)
    assert heard in ([], ["[0, 1, 1, 2, 3]"])


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_cancels_the_goal_of_a_python_action_leaf(
    tmp_path: Path, peer: Callable[[str], Ros2Node], signum: int
) -> None:
    node = peer("robot")
    types = node.types
    action = types.action("costbt_test_interfaces/action/Fibonacci")
    started, canceled = threading.Event(), threading.Event()

    def execute(handle: ServerGoalHandle) -> None:
        started.set()
        handle.cancel_requested.wait(6 * WAIT)
        canceled.set()
        handle.canceled(types.default(action.result))

    ActionServer(node, "/fibonacci", action, execute)
    (tmp_path / "my_nodes.py").write_text(NODES)
    (tmp_path / "tree.xml").write_text(
        TREE.replace('<Fibonacci order="5"', '<Fibonacci order="50"').replace(
            '<RetryUntilSuccessful num_attempts="-1"><BatteryOk/></RetryUntilSuccessful>\n    <Reset/>\n', ""
        )
    )
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path), "COSTBT_INTERFACE_PATH": str(TEST_INTERFACES)}
    cmd = [sys.executable, "-m", "costbt_dsl.cli", "run", str(tmp_path / "tree.xml"), "--backend", "ros2"]
    cmd += ["--nodes", str(tmp_path / "my_nodes.py")]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    try:
        assert started.wait(6 * WAIT)
        proc.send_signal(signum)
        _out, err = proc.communicate(timeout=6 * WAIT)
    finally:
        proc.kill()
    assert proc.returncode == 128 + signum, err
    assert canceled.wait(WAIT)  # the server saw the cancel
