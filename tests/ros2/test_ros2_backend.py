"""The ros2 backend runs trees against an ExecuteTask server and the world topics, over loopback DDS."""

from __future__ import annotations

import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from costbt_backends.ros2 import Ros2Backend
from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.backend import CODES
from costbt_backends.ros2.interfaces import RosTypes
from costbt_backends.ros2.node import Ros2Node
from costbt_backends.ros2.world import HUMAN_INTENTION, HUMAN_PRESENT
from costbt_dsl.backend import RunRequest
from costbt_dsl.diagnostics import DiagnosticError, render_concise
from costbt_dsl.loader import load
from costbt_dsl.runtime.runner import RunObserver, RunOptions
from costbt_dsl.runtime.status import FAILURE, SUCCESS

WAIT = 5.0  # upper bound for loopback round trips; never asserted as a timing
MakeNode = Callable[..., Ros2Node]

TWO_TASKS = """<root BTCPP_format="4" main_tree_to_execute="Two">
  <BehaviorTree ID="Two">
    <Sequence>
      <IsHumanPresent/>
      <PickAndPlace task="gear1" speed="slow"/>
      <Fallback>
        <IsHumanDoing task="rotor"/>
        <PickAndPlace task="rotor"/>
      </Fallback>
      <PickAndPlace task="stator"/>
    </Sequence>
  </BehaviorTree>
</root>
"""


class Robot:
    """Ends every goal at once, except ``stator``, which runs until canceled or released."""

    def __init__(self, node: Ros2Node, types: RosTypes) -> None:
        self.types = types
        self.goals: list[tuple[str, str, dict[str, str]]] = []
        self.release = threading.Event()
        self.server = ActionServer(node, "/costbt/execute_task", types.execute_task, self.execute)

    def execute(self, handle: ServerGoalHandle) -> None:
        goal = handle.goal
        self.goals.append((goal.task_id, goal.action_type, {kv.key: kv.value for kv in goal.parameters}))
        result = self.types.message(self.types.execute_task.result, success=True, message="placed")
        while goal.task_id == "stator" and not self.release.wait(0.005):
            if handle.cancel_requested.is_set():
                handle.canceled(self.types.message(self.types.execute_task.result, success=False, message="stop"))
                return
        handle.succeed(result)

    def running(self) -> list[ServerGoalHandle]:
        return [h for h in self.server.goals() if not h.status.terminal]


class Events(RunObserver):
    """Records run events; raises KeyboardInterrupt at a tick once ``interrupt_when`` holds."""

    def __init__(self, interrupt_when: Callable[[], bool] | None = None) -> None:
        self.events: list[tuple[str, dict[str, object]]] = []
        self.interrupt_when = interrupt_when

    def on_event(self, event: str, **fields: object) -> None:
        self.events.append((event, fields))

    def on_tick(self, tick: int, time: float) -> None:
        if self.interrupt_when is not None and self.interrupt_when():
            raise KeyboardInterrupt


def _loaded(tmp_path: Path) -> Any:
    path = tmp_path / "two.xml"
    path.write_text(TWO_TASKS)
    loaded = load(str(path), known_leaves=Ros2Backend().leaf_names(RunRequest(RunOptions())))
    assert loaded.ok, loaded.diagnostics
    return loaded


def _request(**extra: object) -> RunRequest:
    return RunRequest(RunOptions(ticks=int(WAIT / 0.005), until_done=True, period=0.005), extra=dict(extra))


class Worker:
    """A cell node publishing presence every 10 ms like a sensor, and a claim once a reader is there."""

    def __init__(self, node: Ros2Node, types: RosTypes, present: bool, claim: str | None = None) -> None:
        self.stop = threading.Event()
        presence = node.publisher(HUMAN_PRESENT, "std_msgs/msg/Bool", ros_qos.SENSOR_DATA)
        intentions = node.publisher(HUMAN_INTENTION, "costbt_interfaces/msg/HumanIntention", ros_qos.DEFAULT)
        stamp = types.message("builtin_interfaces/msg/Time", sec=0, nanosec=0)
        message = types.message("std_msgs/msg/Bool", data=present)

        def loop() -> None:
            pending = claim
            while not self.stop.wait(0.01):
                if pending is not None and intentions.matched():
                    intentions.publish(
                        types.message(
                            "costbt_interfaces/msg/HumanIntention",
                            stamp=stamp,
                            worker_id="human",
                            task_id=pending,
                            intention=1,
                        )
                    )
                    pending = None
                presence.publish(message)

        self.thread = threading.Thread(target=loop, daemon=True)
        self.thread.start()

    def close(self) -> None:
        self.stop.set()
        self.thread.join(WAIT)


@pytest.fixture()
def worker(make_node: MakeNode, types: RosTypes) -> Iterator[Callable[..., Worker]]:
    made: list[Worker] = []

    def make(present: bool, claim: str | None = None) -> Worker:
        made.append(Worker(make_node("cell"), types, present, claim))
        return made[-1]

    yield make
    for w in made:
        w.close()


def test_check_and_leaves() -> None:
    backend = Ros2Backend()
    assert backend.name == "ros2"
    assert backend.check() is None
    assert backend.leaf_names(RunRequest(RunOptions())) >= {"PickAndPlace", "IsHumanDoing", "IsHumanPresent"}


def test_tree_runs_goals_in_order_with_the_world_from_topics(
    tmp_path: Path, make_node: MakeNode, types: RosTypes, worker: Any
) -> None:
    robot = Robot(make_node("robot"), types)
    robot.release.set()
    worker(present=True, claim="rotor")
    outcome = Ros2Backend().run(_loaded(tmp_path), _request())
    assert outcome.status == SUCCESS
    assert robot.goals == [
        ("gear1", "PickAndPlace", {"speed": "slow", "task": "gear1"}),
        ("stator", "PickAndPlace", {"task": "stator"}),
    ]  # rotor was the worker's


def test_condition_fails_without_the_worker(tmp_path: Path, make_node: MakeNode, types: RosTypes, worker: Any) -> None:
    robot = Robot(make_node("robot"), types)
    worker(present=False)
    outcome = Ros2Backend().run(_loaded(tmp_path), _request())
    assert outcome.status == FAILURE
    assert robot.goals == []


def test_server_absent_fails_the_leaf_with_a_reason(
    tmp_path: Path, make_node: MakeNode, types: RosTypes, worker: Any
) -> None:
    worker(present=True)
    events = Events()
    outcome = Ros2Backend().run(_loaded(tmp_path), _request(answer_timeout=0.3), events)
    assert outcome.status == FAILURE
    reasons = [f["reason"] for e, f in events.events if e == "goal" and f["outcome"] == "failed"]
    assert reasons == ["/costbt/execute_task: no action server answered within 0.3 s"]


def test_ctrl_c_halts_the_tree_and_leaves_no_goal_running(
    tmp_path: Path, make_node: MakeNode, types: RosTypes, worker: Any
) -> None:
    robot = Robot(make_node("robot"), types)
    worker(present=True)
    events = Events(interrupt_when=lambda: bool(robot.running()))
    with pytest.raises(KeyboardInterrupt):
        Ros2Backend().run(_loaded(tmp_path), _request(), events)
    assert robot.server.join(WAIT)
    assert robot.running() == []
    assert [h.status.name for h in robot.server.goals()][-1] == "CANCELED"
    assert any(e == "goal" and f["outcome"] == "canceled" for e, f in events.events)


def test_bad_domain_id_is_a_located_diagnostic(tmp_path: Path, monkeypatch: pytest.MonkeyPatch, domain: int) -> None:
    monkeypatch.setenv("ROS_DOMAIN_ID", "lab")
    with pytest.raises(DiagnosticError) as info:
        Ros2Backend().run(_loaded(tmp_path), _request())
    assert [render_concise(d) for d in info.value.diagnostics] == [
        "$ROS_DOMAIN_ID:1:1: error[ROS101]: ROS_DOMAIN_ID='lab' is not an integer"
    ]


def test_every_backend_code_is_tested() -> None:
    """Each code of the backend's CODES table has a test above that checks its exact line:col."""
    assert set(CODES) == {"ROS101"}
