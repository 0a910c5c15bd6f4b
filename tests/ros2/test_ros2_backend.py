"""The ros2 backend runs trees against an ExecuteTask server and the world topics, over loopback DDS."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pytest
from ros2_waits import WAIT, MakeNode

from costbt_backends.ros2 import Ros2Backend
from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.action_client import ActionClient
from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.backend import CODES, run_options
from costbt_backends.ros2.interfaces import RosTypes
from costbt_backends.ros2.node import Ros2Node
from costbt_backends.ros2.world import HUMAN_INTENTION, HUMAN_PRESENT
from costbt_dsl.backend import RunRequest
from costbt_dsl.diagnostics import DiagnosticError, render_concise
from costbt_dsl.loader import load
from costbt_dsl.runtime.runner import RunObserver, RunOptions
from costbt_dsl.runtime.status import FAILURE, SUCCESS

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
    # the ros2 leaves are registered node types with their ports declared in Python (no model needed)
    assert {cls.node_id for cls in backend.node_types()} >= {"PickAndPlace", "IsHumanDoing", "IsHumanPresent"}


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


@contextmanager
def _server_process(uri: str) -> Iterator[None]:
    """An ExecuteTask server in its own process on this test's domain, its Cyclone configured by ``uri``."""
    cmd = [sys.executable, str(Path(__file__).with_name("foreign_server.py"))]
    env = {**os.environ, "CYCLONEDDS_URI": uri}
    proc = subprocess.Popen(
        cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env
    )
    try:
        assert proc.stdout is not None
        ready = proc.stdout.readline()
        assert ready == "ready\n", proc.stderr.read() if proc.stderr else ready
        yield
    finally:
        _out, err = proc.communicate(timeout=WAIT)  # closes its stdin: the server closes its node and exits
    assert proc.returncode == 0, err


def test_a_server_in_another_test_process_on_the_same_domain_is_not_seen(
    tmp_path: Path, make_node: MakeNode, types: RosTypes, worker: Any
) -> None:
    """A pytest process that drew this domain id too (another discovery tag) cannot answer our goals."""
    ours = os.environ["CYCLONEDDS_URI"]  # set by the domain fixture
    theirs = re.sub(r"<Tag>[^<]*</Tag>", "<Tag>another-pytest-process</Tag>", ours)
    assert theirs != ours
    with _server_process(theirs):
        test_server_absent_fails_the_leaf_with_a_reason(tmp_path, make_node, types, worker)


def test_a_server_in_a_process_this_test_starts_is_seen(make_node: MakeNode, types: RosTypes) -> None:
    """The tag isolates runs, not processes: a child process with this run's tag serves our goals."""
    with _server_process(os.environ["CYCLONEDDS_URI"]):
        client = ActionClient(make_node("tree"), "/costbt/execute_task", types.execute_task)
        assert client.wait_for_server(WAIT)
        goal = types.message(types.execute_task.goal, task_id="gear1", action_type="PickAndPlace", parameters=[])
        handle = client.send_goal(goal, WAIT)
        assert handle.result.result(WAIT).result.message == "foreign robot"


def test_ctrl_c_halts_the_tree_and_leaves_no_goal_running(
    tmp_path: Path, make_node: MakeNode, types: RosTypes, worker: Any
) -> None:
    robot = Robot(make_node("robot"), types)
    worker(present=True)
    events = Events(interrupt_when=lambda: bool(robot.running()))
    outcome = Ros2Backend().run(_loaded(tmp_path), _request(), events)
    assert outcome.interrupted == signal.SIGINT  # the run loop halted the tree; the command exits 130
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


def _scenario(tmp_path: Path, text: str) -> str:
    path = tmp_path / "cell.scenario.yaml"
    path.write_text(text)
    return str(path)


def test_run_options_without_a_scenario_are_the_requests() -> None:
    options = run_options(_request())
    assert (options.period, options.tick_mode, options.ticks, options.until_done) == (0.005, "once", 1000, True)


def test_run_options_take_the_scenarios_period_and_tick_mode(tmp_path: Path) -> None:
    path = _scenario(tmp_path, "period: 0.25\ntick_mode: exactly-once\nduration: 60\n")
    options = run_options(RunRequest(RunOptions(ticks=7, period=0.01), scenario=path))
    assert (options.period, options.tick_mode, options.ticks) == (0.25, "exactly-once", 7)
    given = RunRequest(RunOptions(tick_mode="once"), scenario=path, tick_mode_given=True)
    assert run_options(given).tick_mode == "once"  # --tick-mode wins over the scenario's


def test_an_extra_period_wins_over_the_scenarios(tmp_path: Path) -> None:
    path = _scenario(tmp_path, "period: 0.25\n")
    assert run_options(RunRequest(RunOptions(), scenario=path, extra={"period": 0.05})).period == 0.05
    with pytest.raises(ValueError, match="positive number of seconds, got 0.0"):
        run_options(RunRequest(RunOptions(), extra={"period": 0}))


def test_a_bad_scenario_fails_the_run_before_joining_dds(tmp_path: Path, domain: int) -> None:
    path = _scenario(tmp_path, "duration: 60\nperiod: -1\n")
    with pytest.raises(DiagnosticError) as info:
        Ros2Backend().run(_loaded(tmp_path), RunRequest(RunOptions(), scenario=path))
    expected = f"{path}:2:9: error[SIM004]: period must be > 0, got -1"
    assert [render_concise(d) for d in info.value.diagnostics] == [expected]


def test_every_backend_code_is_tested() -> None:
    """Each code of the backend's CODES table has a test that checks its exact line:col (ROS101 above,
    ROS102 in test_ros2_names.py, ROS103 in test_ros2_sim_time.py)."""
    assert set(CODES) == {"ROS101", "ROS102", "ROS103"}
