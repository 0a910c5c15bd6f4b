"""The tree execution server (``costbt ros2 serve``) over loopback DDS, driven by costbt's own action client.

A client starts a tree by ID and gets its result and feedback; a goal for an unknown tree, or one
while a tree runs, is rejected; a cancel halts the tree, so the robot-side ExecuteTask server sees
its goal canceled, and the goal ends CANCELED; a payload reaches the root blackboard; the command
itself serves until SIGINT, which aborts the running goal and exits 130.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
from ros2_waits import WAIT, MakeNode, wait_until

from costbt_backends.ros2 import Ros2Backend
from costbt_backends.ros2.action_client import ActionClient, ClientGoalHandle
from costbt_backends.ros2.action_common import GoalStatus
from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.interfaces import ActionTypes, RosTypes
from costbt_backends.ros2.tree_server import (
    ACTION_TYPE,
    CODES,
    TraceTarget,
    TreeServer,
    apply_payload,
    served_trees,
)
from costbt_dsl.backend import RunRequest
from costbt_dsl.diagnostics import DiagnosticError
from costbt_dsl.loader import Loaded, load
from costbt_dsl.runtime.blackboard import Blackboard
from costbt_dsl.runtime.runner import RunOptions
from costbt_dsl.runtime.status import FAILURE, RUNNING, SUCCESS

REPO = Path(__file__).resolve().parents[2]
TREES = """\
<root BTCPP_format="4" main_tree_to_execute="Boxing">
  <BehaviorTree ID="Boxing">
    <Sequence>
      <PickAndPlace name="box gear1" task="gear1"/>
      <PickAndPlace name="box gear2" task="gear2"/>
    </Sequence>
  </BehaviorTree>
  <BehaviorTree ID="Check">
    <ScriptCondition code="speed == 3 &amp;&amp; mode == 'fast'"/>
  </BehaviorTree>
  <BehaviorTree ID="Raw">
    <ScriptCondition code="payload == 'hello'"/>
  </BehaviorTree>
  <BehaviorTree ID="Fails">
    <AlwaysFailure/>
  </BehaviorTree>
  <BehaviorTree ID="Raises">
    <Script code="x := missing + 1"/>
  </BehaviorTree>
</root>
"""
EXECUTE_TREE = ActionTypes.of(ACTION_TYPE)  # the names rosidl derives (what RosTypes.action gives)


def _loaded(tmp_path: Path, text: str = TREES, name: str = "trees.xml") -> Loaded:
    path = tmp_path / name
    path.write_text(text)
    loaded = load(str(path), known_leaves=Ros2Backend().leaf_names(RunRequest(RunOptions())))
    assert loaded.ok, loaded.diagnostics
    return loaded


def _request(**extra: object) -> RunRequest:
    quick: dict[str, object] = {"discovery_grace": 0.05, "world_timeout": 0.05, "halt_bound": WAIT}
    return RunRequest(RunOptions(), extra={**quick, **extra})


class Robot:
    """An ExecuteTask server: each goal runs until released (``release``) or canceled."""

    def __init__(self, node: Any, types: RosTypes, hold: bool) -> None:
        self.types = types
        self.hold = hold
        self.release = threading.Event()
        self.started: list[str] = []
        self.server = ActionServer(node, "/costbt/execute_task", types.execute_task, self._execute)

    def _execute(self, handle: ServerGoalHandle) -> None:
        self.started.append(str(handle.goal.task_id))
        result = self.types.execute_task.result
        if self.hold:
            while not self.release.is_set():
                if handle.cancel_requested.wait(0.005):
                    handle.canceled(self.types.message(result, success=False, message="stopped"))
                    return
        handle.succeed(self.types.message(result, success=True, message="done"))

    def statuses(self) -> list[str]:
        return [h.status.name for h in self.server.goals()]


@pytest.fixture()
def client(make_node: MakeNode) -> Iterator[tuple[ActionClient, list[Any]]]:
    """costbt's action client of /costbt/execute_tree, and the feedback it got."""
    feedback: list[Any] = []
    action = ActionClient(make_node("caller"), "/costbt/execute_tree", EXECUTE_TREE, lambda _g, f: feedback.append(f))
    yield action, feedback


def _serve(tmp_path: Path, **options: Any) -> TreeServer:
    return TreeServer.open([_loaded(tmp_path)], _request(), "costbt", period=0.01, feedback_interval=0.0, **options)


def _goal(types: RosTypes, target: str, payload: str = "") -> Any:
    return types.message(EXECUTE_TREE.goal, target_tree=target, payload=payload)


def _start(action: ActionClient, types: RosTypes, target: str, payload: str = "") -> ClientGoalHandle:
    assert action.wait_for_server(WAIT)
    return action.send_goal(_goal(types, target, payload), WAIT)


def test_a_goal_runs_the_tree_to_success_with_feedback(
    tmp_path: Path, make_node: MakeNode, types: RosTypes, client: tuple[ActionClient, list[Any]]
) -> None:
    robot = Robot(make_node("robot"), types, hold=True)
    server = _serve(tmp_path)
    action, feedback = client
    try:
        assert server.name == "/costbt/execute_tree"
        handle = _start(action, types, "Boxing")
        assert handle.accepted
        assert wait_until(lambda: any(f.message.endswith("running box gear1 (PickAndPlace)") for f in feedback))
        robot.release.set()
        outcome = handle.result.result(timeout=WAIT)
    finally:
        server.close()
    assert outcome.status == GoalStatus.SUCCEEDED
    assert (outcome.result.status, outcome.result.ticks > 1) == (SUCCESS, True)
    assert outcome.result.return_message == f"Boxing: SUCCESS after {outcome.result.ticks} tick(s)"
    assert robot.started == ["gear1", "gear2"]
    assert wait_until(lambda: feedback[-1].running_node == "")
    running = {f.running_node for f in feedback if f.running_node}
    assert running == {f.running_nodes[0] for f in feedback if f.running_nodes}
    assert "box gear1" in running and running <= {"box gear1", "box gear2"}, running  # a named node's path: its name
    assert [f.tick for f in feedback] == sorted(f.tick for f in feedback)


def test_an_empty_target_runs_the_main_tree_and_failure_aborts(
    tmp_path: Path, make_node: MakeNode, types: RosTypes, client: tuple[ActionClient, list[Any]]
) -> None:
    Robot(make_node("robot"), types, hold=False)
    server = _serve(tmp_path)
    action, _feedback = client
    try:
        main = _start(action, types, "").result.result(timeout=WAIT)
        fails = _start(action, types, "Fails").result.result(timeout=WAIT)
    finally:
        server.close()
    assert (main.status, main.result.status) == (GoalStatus.SUCCEEDED, SUCCESS)
    assert (fails.status, fails.result.status, fails.result.ticks) == (GoalStatus.ABORTED, FAILURE, 1)


def test_a_tree_that_raises_ends_aborted_with_the_error(
    tmp_path: Path, make_node: MakeNode, types: RosTypes, client: tuple[ActionClient, list[Any]]
) -> None:
    Robot(make_node("robot"), types, hold=False)  # the start-up waits for it: Boxing uses it
    server = _serve(tmp_path)
    action, _feedback = client
    try:
        outcome = _start(action, types, "Raises").result.result(timeout=WAIT)
        after = _start(action, types, "Fails").result.result(timeout=WAIT)  # the server goes on
    finally:
        server.close()
    assert outcome.status == GoalStatus.ABORTED
    message = outcome.result.return_message
    assert message.startswith("node 'Script' (Script) raised at tick 1: Variable not found: missing"), message
    assert after.status == GoalStatus.ABORTED and after.result.status == FAILURE


def test_a_stopping_server_rejects_goals(
    tmp_path: Path, make_node: MakeNode, types: RosTypes, client: tuple[ActionClient, list[Any]]
) -> None:
    Robot(make_node("robot"), types, hold=False)  # the start-up waits for it: Boxing uses it
    said: list[str] = []
    server = _serve(tmp_path, say=said.append)
    action, _feedback = client
    try:
        assert server.stop("test over")
        assert server.wait(0.0)
        assert not _start(action, types, "Fails").accepted
    finally:
        server.close()
    assert said[-1].endswith("rejected a goal for 'Fails': the server is stopping")


def test_an_unknown_tree_and_a_second_goal_are_rejected(
    tmp_path: Path, make_node: MakeNode, types: RosTypes, client: tuple[ActionClient, list[Any]]
) -> None:
    robot = Robot(make_node("robot"), types, hold=True)
    said: list[str] = []
    server = _serve(tmp_path, say=said.append)
    action, _feedback = client
    try:
        assert not _start(action, types, "Nope").accepted
        first = _start(action, types, "Boxing")
        assert first.accepted
        assert wait_until(lambda: robot.started)
        assert not _start(action, types, "Check").accepted
        robot.release.set()
        assert first.result.result(timeout=WAIT).status == GoalStatus.SUCCEEDED
        assert _start(action, types, "Fails").accepted  # free again
    finally:
        server.close()
    rejections = [line for line in said if "rejected" in line]
    assert "no tree 'Nope' (trees: Boxing, Check, Fails, Raises, Raw)" in rejections[0]
    assert "a tree is already running" in rejections[1]


def test_cancel_halts_the_tree_and_the_robot_sees_its_goal_canceled(
    tmp_path: Path, make_node: MakeNode, types: RosTypes, client: tuple[ActionClient, list[Any]]
) -> None:
    robot = Robot(make_node("robot"), types, hold=True)
    trace = tmp_path / "out" / "goal-{n}-{tree}.jsonl"
    server = _serve(tmp_path, trace=TraceTarget(str(trace)))
    action, _feedback = client
    try:
        handle = _start(action, types, "Boxing")
        assert wait_until(lambda: robot.started == ["gear1"])
        assert handle.cancel(WAIT)
        outcome = handle.result.result(timeout=WAIT)
        assert robot.server.join(WAIT)
    finally:
        server.close()
    assert outcome.status == GoalStatus.CANCELED
    assert outcome.result.status == RUNNING
    assert "canceled at tick" in outcome.result.return_message
    assert robot.statuses() == ["CANCELED"]
    events = [json.loads(line) for line in (tmp_path / "out" / "goal-1-Boxing.jsonl").read_text().splitlines()]
    assert events[0]["event"] == "start" and events[0]["tree"] == "Boxing"
    assert "halt_tree" in [e["event"] for e in events]
    assert events[-1]["event"] == "end" and events[-1]["status"] == "RUNNING"


def test_the_payload_reaches_the_root_blackboard(
    tmp_path: Path, make_node: MakeNode, types: RosTypes, client: tuple[ActionClient, list[Any]]
) -> None:
    Robot(make_node("robot"), types, hold=False)  # the start-up waits for it: Boxing uses it
    trace = tmp_path / "trace.jsonl"  # no {n}: each goal's trace replaces the last one's
    server = _serve(tmp_path, trace=TraceTarget(str(trace)))
    action, _feedback = client
    try:
        good = _start(action, types, "Check", json.dumps({"speed": 3, "mode": "fast"})).result.result(timeout=WAIT)
        bad = _start(action, types, "Check", json.dumps({"speed": 4, "mode": "fast"})).result.result(timeout=WAIT)
        raw = _start(action, types, "Raw", "hello").result.result(timeout=WAIT)
    finally:
        server.close()
    assert [o.result.status for o in (good, bad, raw)] == [SUCCESS, FAILURE, SUCCESS]
    events = [json.loads(line) for line in trace.read_text().splitlines()]
    assert [e["tree"] for e in events if e["event"] == "start"] == ["Raw"]
    assert {"payload": "hello"}.items() <= events[-2]["values"].items()  # the blackboard after the tick


def test_the_action_is_under_the_node_in_its_namespace(tmp_path: Path, make_node: MakeNode, types: RosTypes) -> None:
    """``--ros-args -r __ns:=/robot1 -r __node:=cell`` moves the action with the node (the ROS-arguments parser)."""
    request = _request(ros_args=["-r", "__ns:=/robot1", "-r", "__node:=cell"])
    server = TreeServer.open([_loaded(tmp_path)], request, "costbt", period=0.01)
    action = ActionClient(make_node("caller"), "/robot1/cell/execute_tree", EXECUTE_TREE)
    try:
        assert server.name == "/robot1/cell/execute_tree"
        outcome = _start(action, types, "Fails").result.result(timeout=WAIT)
    finally:
        server.close()
    assert outcome.result.status == FAILURE


def test_trees_without_execute_task_leaves_do_not_wait_for_its_server(tmp_path: Path, domain: int) -> None:
    """No ExecuteTask server and a one-minute answer bound: the start-up still ends at once."""
    only_builtins = '<root BTCPP_format="4"><BehaviorTree ID="T"><AlwaysSuccess/></BehaviorTree></root>'
    opened: list[TreeServer] = []
    loaded = _loaded(tmp_path, only_builtins, "builtins.xml")
    thread = threading.Thread(
        target=lambda: opened.append(TreeServer.open([loaded], _request(answer_timeout=60.0), period=0.01)),
        daemon=True,
    )
    thread.start()
    thread.join(WAIT)
    for server in opened:
        server.close()
    assert opened and not thread.is_alive()


def test_apply_payload() -> None:
    bb = Blackboard()
    assert apply_payload(bb, '{"a": 1, "b": [1, 2], "c": null}') == ["a", "b", "c"]
    assert (bb.get("a"), bb.get("b")) == (1, [1, 2])
    assert apply_payload(bb, "[1, 2]") == ["payload"] and bb.get("payload") == "[1, 2]"
    assert apply_payload(bb, "  ") == []


def test_two_documents_with_the_same_tree_id_are_refused(tmp_path: Path) -> None:
    other = '<root BTCPP_format="4">\n  <BehaviorTree ID="Check"><AlwaysSuccess/></BehaviorTree>\n</root>\n'
    with pytest.raises(DiagnosticError) as caught:
        served_trees([_loaded(tmp_path), _loaded(tmp_path, other, "other.xml")])
    (diag,) = caught.value.diagnostics
    assert (diag.code, diag.span.path.endswith("other.xml"), diag.span.line) == ("ROS301", True, 2)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_the_command_serves_until_a_stop_signal_which_aborts_the_running_goal(
    signum: signal.Signals,
    tmp_path: Path,
    make_node: MakeNode,
    types: RosTypes,
    client: tuple[ActionClient, list[Any]],
) -> None:
    robot = Robot(make_node("robot"), types, hold=True)
    tree = tmp_path / "trees.xml"
    tree.write_text(TREES)
    env = {**os.environ, "PYTHONPATH": f"{REPO}{os.pathsep}{REPO / 'backends'}"}
    command = [sys.executable, "-m", "costbt_dsl.cli", "ros2", "serve", str(tree), "--period", "0.01"]
    if signum == signal.SIGTERM:
        command += ["--tick-mode", "exactly-once", "--trace", str(tmp_path / "trace.jsonl")]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    action, _feedback = client
    try:
        assert process.stdout is not None
        assert process.stdout.readline().startswith("serving /costbt/execute_tree")
        handle = _start(action, types, "Boxing")
        assert handle.accepted
        assert wait_until(lambda: robot.started == ["gear1"])
        process.send_signal(signum)
        outcome = handle.result.result(timeout=WAIT)
        _out, err = process.communicate(timeout=4 * WAIT)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait(WAIT)
    assert process.returncode == 128 + signum, err
    assert "Traceback" not in err
    assert err.strip().splitlines()[-1] == (
        f"costbt: interrupted by {signum.name}; the running tree was halted and its goal aborted"
    )
    assert outcome.status == GoalStatus.ABORTED
    assert outcome.result.return_message.startswith(f"Boxing: the server was stopped by {signum.name} at tick ")
    assert robot.server.join(WAIT) and robot.statuses() == ["CANCELED"]
    if signum == signal.SIGTERM:
        lines = [json.loads(line) for line in (tmp_path / "trace.jsonl").read_text().splitlines()]
        assert (lines[0]["tick_mode"], lines[-1]["event"]) == ("exactly-once", "end")


def test_a_document_without_trees_is_refused(tmp_path: Path) -> None:
    empty = _loaded(tmp_path, '<root BTCPP_format="4">\n  <TreeNodesModel/>\n</root>\n', "empty.xml")
    with pytest.raises(DiagnosticError) as caught:
        served_trees([empty])
    assert [(d.code, d.span.line) for d in caught.value.diagnostics] == [("ROS302", 1)]


def test_an_action_name_that_is_no_ros_name_is_refused(tmp_path: Path, domain: int) -> None:
    with pytest.raises(DiagnosticError) as caught:
        _serve(tmp_path, name="/costbt/execute tree")
    (diag,) = caught.value.diagnostics
    assert (diag.code, diag.span.path) == ("ROS303", "--action")
    assert diag.message.startswith("action name '/costbt/execute tree': ")


def test_every_code_is_tested_above() -> None:
    assert set(CODES) == {"ROS301", "ROS302", "ROS303"}


def test_the_command_reports_bad_documents_and_exits_1(tmp_path: Path) -> None:
    bad = tmp_path / "bad.xml"
    bad.write_text('<root BTCPP_format="4">\n  <BehaviorTree ID="T"><NoSuchNode/></BehaviorTree>\n</root>\n')
    env = {**os.environ, "PYTHONPATH": f"{REPO}{os.pathsep}{REPO / 'backends'}"}
    done = subprocess.run(
        [sys.executable, "-m", "costbt_dsl.cli", "ros2", "serve", str(bad)],
        capture_output=True,
        text=True,
        timeout=60,
        env=env,
    )
    assert done.returncode == 1, done.stderr
    assert done.stderr.startswith(f"{bad}:2:"), done.stderr
    assert "Traceback" not in done.stderr


def test_the_command_line_loads_no_dds_until_a_ros2_command_runs() -> None:
    code = (
        "import sys\n"
        "from typer.testing import CliRunner\n"
        "from costbt_dsl.cli.app import app\n"
        "for args in (['ros2', 'serve', '--help'], ['ros2', 'interface', '--help']):\n"
        "    result = CliRunner().invoke(app, args)\n"
        "    assert result.exit_code == 0, result.output\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] in ('cyclonedds', 'rosbags')))\n"
    )
    env = {**os.environ, "PYTHONPATH": f"{REPO}{os.pathsep}{REPO / 'backends'}"}
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, env=env)
    assert (done.returncode, done.stdout.strip()) == (0, "[]"), done.stderr
