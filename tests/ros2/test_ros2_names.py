"""ROS 2 names: node name and namespace, resolution (relative, ``~``, substitutions), remappings, ``--ros-args``.

The rules are ROS 2's (rcl's expansion and remapping); the end-to-end tests run ``costbt run
--backend ros2 --ros-args …`` as a subprocess against a robot written here in the namespace the
arguments give, and read the run's node from the ROS graph.
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading
from pathlib import Path
from typing import Any

import pytest
from ros2_waits import WAIT, MakeNode, wait_until

from costbt_backends.ros2 import Ros2Backend
from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.interfaces import RosTypes
from costbt_backends.ros2.names import RosNameError, expand_name, remap_name
from costbt_backends.ros2.ros_args import Remap, RosArgsError, parse_ros_args, split_ros_args
from costbt_backends.ros2.world import WorldTopics
from costbt_dsl.backend import RunRequest
from costbt_dsl.cli.main import ros_args_as_options
from costbt_dsl.diagnostics import DiagnosticError, render_concise
from costbt_dsl.loader import load
from costbt_dsl.runtime.runner import RunOptions

REPO = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize(
    "name,namespace,expected",
    [
        ("/chatter", "/robot1", "/chatter"),
        ("chatter", "/robot1", "/robot1/chatter"),
        ("chatter", "/", "/chatter"),
        ("a/b", "/fleet/robot1", "/fleet/robot1/a/b"),
        ("~/status", "/robot1", "/robot1/boxer/status"),
        ("~/status", "/", "/boxer/status"),
        ("~", "/robot1", "/robot1/boxer"),
        ("{node}/out", "/robot1", "/robot1/boxer/out"),
        ("{ns}/x", "/robot1", "/robot1/x"),
        ("_hidden/x", "/", "/_hidden/x"),
    ],
)
def test_names_expand_as_rcl_expands_them(name: str, namespace: str, expected: str) -> None:
    assert expand_name(name, "boxer", namespace) == expected


@pytest.mark.parametrize(
    "name,reason",
    [
        ("", "the name is empty"),
        ("a//b", "an empty token"),
        ("a/", "must not end with '/'"),
        ("9lives", "starts with a digit"),
        ("/a/9b", "starts with a digit"),
        ("a-b", "'-' is not allowed"),
        ("~a", "'~' must be followed by '/'"),
        ("a/~/b", "'~' is allowed only as its first character"),
        ("{robot}/x", "unknown substitution {robot}"),
        ("a{node", "unbalanced"),
        ("/", "'/' alone names nothing"),
    ],
)
def test_bad_names_say_why(name: str, reason: str) -> None:
    with pytest.raises(RosNameError, match="^.*" + __import__("re").escape(reason)):
        expand_name(name, "boxer", "/robot1")


def test_the_first_matching_remap_applies_and_only_once() -> None:
    rules = [("chatter", "/talk"), ("/robot1/chatter", "/never"), ("/talk", "/chained"), ("~/in", "cmd")]
    assert remap_name("/robot1/chatter", rules, "boxer", "/robot1") == "/talk"  # not /chained
    assert remap_name("/robot1/boxer/in", rules, "boxer", "/robot1") == "/robot1/cmd"
    assert remap_name("/other", rules, "boxer", "/robot1") == "/other"


def test_node_resolves_names_in_its_namespace_with_its_remappings(make_node: MakeNode) -> None:
    node = make_node("boxer", namespace="robot1", remappings=[("/chatter", "/talk"), ("pose", "/amcl_pose")])
    assert node.namespace == "/robot1"  # made absolute, as rclcpp does
    assert node.full_name == "/robot1/boxer"
    assert node.resolve_name("/chatter") == "/talk"
    assert node.resolve_name("pose") == "/amcl_pose"
    assert node.resolve_name("~/status") == "/robot1/boxer/status"
    publisher = node.publisher("~/status", "std_msgs/msg/Bool")
    assert publisher.name == "/robot1/boxer/status"


@pytest.mark.parametrize(
    "kwargs,message",
    [
        ({"name": "my-node"}, "node name 'my-node' is invalid: '-' is not allowed"),
        ({"name": "2nd"}, "node name '2nd' is invalid: the token '2nd' starts with a digit"),
        ({"name": "a/b"}, "node name 'a/b' is invalid: '/' is not allowed"),
        ({"name": "ok", "namespace": "/robot1/"}, "namespace '/robot1/' is invalid: it must not end with '/'"),
        ({"name": "ok", "namespace": "/fleet//r"}, "namespace '/fleet//r' is invalid: an empty token"),
        ({"name": "ok", "remappings": [("a b", "c")]}, "name 'a b' is invalid: ' ' is not allowed"),
    ],
)
def test_bad_node_names_are_refused_before_joining(
    kwargs: dict[str, Any], message: str, domain: int, types: RosTypes
) -> None:
    from costbt_backends.ros2.node import Ros2Node

    with pytest.raises(RosNameError) as info:
        Ros2Node(types=types, domain_id=domain, **kwargs)
    assert str(info.value).startswith(message)


def test_ros_args_as_a_ros_user_types_them() -> None:
    tokens = ["-r", "__ns:=/robot1", "-r", "__node:=boxer", "-p", "use_sim_time:=true", "-r", "/chatter:=/talk"]
    args = parse_ros_args(tokens)
    assert args.remaps[-1] == Remap("/chatter", "/talk")
    node = args.for_node("costbt")
    assert (node.name, node.namespace, node.remappings, node.use_sim_time) == (
        "boxer",
        "/robot1",
        (("/chatter", "/talk"),),
        True,
    )


def test_node_prefixed_rules_apply_to_that_node_only() -> None:
    args = parse_ros_args(
        ["--remap", "costbt:__node:=boxer", "-r", "other:__ns:=/x", "--param", "costbt:rate:=5", "-p", "rate:=2"]
    )
    mine = args.for_node("costbt")
    assert (mine.name, mine.namespace, mine.parameters) == ("boxer", "/", {"rate": 5})
    other = args.for_node("other")
    assert (other.name, other.namespace, other.parameters) == ("other", "/x", {"rate": 2})


def test_params_file_and_ignored_log_flags(tmp_path: Path) -> None:
    params = tmp_path / "params.yaml"
    params.write_text("/**:\n  ros__parameters:\n    use_sim_time: true\n    nav:\n      speed: 0.5\n")
    args = parse_ros_args(["--params-file", str(params), "--log-level", "debug", "--disable-rosout-logs"])
    assert args.for_node("costbt").parameters == {"use_sim_time": True, "nav.speed": 0.5}


@pytest.mark.parametrize(
    "tokens,message",
    [
        (["-r"], "ROS argument -r needs a value"),
        (["-r", "chatter"], "-r 'chatter': expected from:=to"),
        (["-r", "__ns:=robot1"], "-r __ns:=robot1: namespace 'robot1' is invalid: it must be absolute"),
        (["-r", "__node:=my-node"], "-r __node:=my-node: node name 'my-node' is invalid"),
        (["-r", "__foo:=x"], "-r __foo:=x: unknown special name '__foo'"),
        (["-r", "a:=b//c"], "-r a:=b//c: name 'b//c' is invalid"),
        (["-p", "use_sim_time:=yes please"], "-p use_sim_time:=yes please: use_sim_time must be true or false"),
        (["--params-file", "/nonexistent/p.yaml"], "--params-file /nonexistent/p.yaml: cannot read it"),
        (["--foo"], "unknown ROS argument '--foo'"),
    ],
)
def test_bad_ros_args_are_one_line(tokens: list[str], message: str) -> None:
    with pytest.raises(RosArgsError) as info:
        parse_ros_args(tokens)
    assert str(info.value).startswith(message)
    assert "\n" not in str(info.value)


def test_ros_args_blocks_are_split_off_the_command_line() -> None:
    argv = ["run", "t.xml", "--ros-args", "-r", "a:=b", "--", "--ticks", "2", "--ros-args", "-p", "x:=1"]
    assert split_ros_args(argv) == (["run", "t.xml", "--ticks", "2"], ["-r", "a:=b", "-p", "x:=1"])
    assert ros_args_as_options(argv) == [
        "run",
        "t.xml",
        "--ros-arg=-r",
        "--ros-arg=a:=b",
        "--ros-arg=-p",
        "--ros-arg=x:=1",
        "--ticks",
        "2",
    ]
    assert ros_args_as_options(["run", "t.xml"]) == ["run", "t.xml"]


def test_world_topics_are_settings_with_the_old_names_as_defaults(make_node: MakeNode) -> None:
    assert WorldTopics() == WorldTopics(
        "/costbt/human/present", "/costbt/human/pose", "costbt/robot/pose", "/costbt/human/intention"
    )
    root = WorldTopics().resolved(make_node("tree"))
    assert root.robot_pose == "/costbt/robot/pose"  # today's name in the root namespace
    fleet = WorldTopics.from_settings({"human_present": "presence"}).resolved(make_node("tree", namespace="/r1"))
    assert (fleet.human_present, fleet.robot_pose, fleet.human_intention) == (
        "/r1/presence",
        "/r1/costbt/robot/pose",
        "/costbt/human/intention",
    )
    with pytest.raises(ValueError, match="unknown world topic 'robot' \\(known: human_present, human_pose"):
        WorldTopics.from_settings({"robot": "/x"})


ONE_GOAL = """<root BTCPP_format="4" main_tree_to_execute="One">
  <BehaviorTree ID="One">
    <Sequence>
      <IsHumanPresent/>
      <PickAndPlace task="gear1"/>
    </Sequence>
  </BehaviorTree>
</root>
"""


def _loaded(tmp_path: Path) -> Any:
    path = tmp_path / "one.xml"
    path.write_text(ONE_GOAL)
    loaded = load(str(path), known_leaves=Ros2Backend().leaf_names(RunRequest(RunOptions())))
    assert loaded.ok, loaded.diagnostics
    return loaded


@pytest.mark.parametrize(
    "extra,line",
    [
        (
            {"ros_args": ["-r", "__ns:=robot1"]},
            "--ros-args:1:1: error[ROS102]: -r __ns:=robot1: namespace 'robot1' is invalid: it must be absolute "
            "(start with '/')",
        ),
        (
            {"world_topics": {"robot_pose": "9/pose"}},
            "--ros-args:1:1: error[ROS102]: name '9/pose' is invalid: the token '9' starts with a digit",
        ),
    ],
)
def test_bad_names_in_a_run_are_located_diagnostics(
    extra: dict[str, object], line: str, tmp_path: Path, domain: int
) -> None:
    with pytest.raises(DiagnosticError) as info:
        Ros2Backend().run(_loaded(tmp_path), RunRequest(RunOptions(ticks=1), extra=extra))
    assert [render_concise(d) for d in info.value.diagnostics] == [line]


def test_cli_bad_ros_args_is_a_usage_error(tmp_path: Path, domain: int) -> None:
    path = tmp_path / "one.xml"
    path.write_text(ONE_GOAL)
    done = subprocess.run(
        [sys.executable, "-m", "costbt_dsl.cli", "run", str(path), "--backend", "ros2", "--ros-args", "-r", "x"],
        capture_output=True,
        text=True,
        timeout=60,
        env=_env(),
    )
    assert done.returncode == 2
    assert done.stderr == "error: --ros-args: -r 'x': expected from:=to (e.g. -r /chatter:=/talk)\n"


def _env() -> dict[str, str]:
    paths = [str(REPO), str(REPO / "backends"), os.environ.get("PYTHONPATH", "")]
    return {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in paths if p)}


def test_cli_run_in_a_namespace_with_a_remapped_world_topic(
    tmp_path: Path, make_node: MakeNode, types: RosTypes
) -> None:
    """``--ros-args -r __ns:=/robot1 -r __node:=boxer -r /costbt/human/present:=/cell/presence``: the goal goes
    to ``/robot1/costbt/execute_task``, presence is read from ``/cell/presence``, and the ROS graph lists
    ``/robot1/boxer`` while the tree runs."""
    robot = make_node("robot", namespace="/robot1")
    goals: list[str] = []
    seen_in_graph = threading.Event()
    graph_reader = make_node("observer")

    def execute(handle: ServerGoalHandle) -> None:
        goals.append(str(handle.goal.task_id))
        if wait_until(lambda: "/robot1/boxer" in {n.full_name for n in graph_reader.graph()}):
            seen_in_graph.set()
        handle.succeed(types.message(types.execute_task.result, success=True, message="ok"))

    ActionServer(robot, "costbt/execute_task", types.execute_task, execute)
    presence = make_node("cell").publisher("/cell/presence", "std_msgs/msg/Bool", ros_qos.SENSOR_DATA)
    stop = threading.Event()

    def publish() -> None:
        while not stop.wait(0.01):
            presence.publish(types.message("std_msgs/msg/Bool", data=True))

    thread = threading.Thread(target=publish, daemon=True)
    thread.start()
    path = tmp_path / "one.xml"
    path.write_text(ONE_GOAL)
    try:
        done = subprocess.run(
            [
                sys.executable,
                "-m",
                "costbt_dsl.cli",
                "run",
                str(path),
                "--backend",
                "ros2",
                "--period",
                "0.01",
                "--ros-args",
                "-r",
                "__ns:=/robot1",
                "-r",
                "__node:=boxer",
                "-r",
                "/costbt/human/present:=/cell/presence",
                "--",
            ],  # fmt: skip
            capture_output=True,
            text=True,
            timeout=60,
            env=_env(),
        )
    finally:
        stop.set()
        thread.join(WAIT)
    assert done.returncode == 0, done.stderr
    assert "SUCCESS after" in done.stdout, done.stdout
    assert goals == ["gear1"]
    assert seen_in_graph.is_set()


PAPER_TREE = REPO / "trees" / "paper" / "experiment.xml"
PAPER_SCENARIO = REPO / "trees" / "paper" / "cooperative.scenario.yaml"


def test_robot_process_in_a_namespace(make_node: MakeNode, types: RosTypes) -> None:
    """``python -m costbt_backends.ros2.robot … --ros-args -r __ns:=/robot1``: its action and pose move into
    ``/robot1``, the cell's topics stay global, and the graph lists ``/robot1/costbt_robot``."""
    from costbt_backends.ros2.action_client import ActionClient

    cmd = [sys.executable, "-m", "costbt_backends.ros2.robot", "--tree", str(PAPER_TREE)]
    cmd += ["--scenario", str(PAPER_SCENARIO), "--period", "0.01", "--ros-args", "-r", "__ns:=/robot1"]
    robot = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=_env())
    try:
        assert robot.stdout is not None
        ready = robot.stdout.readline()
        assert "/robot1/costbt/execute_task (node /robot1/costbt_robot)" in ready, ready
        tree = make_node("tree")
        poses: list[Any] = []
        tree.subscription(
            "/robot1/costbt/robot/pose", "geometry_msgs/msg/PoseStamped", poses.append, ros_qos.SENSOR_DATA
        )
        presence: list[Any] = []
        tree.subscription("/costbt/human/present", "std_msgs/msg/Bool", presence.append, ros_qos.SENSOR_DATA)
        client = ActionClient(tree, "/robot1/costbt/execute_task", types.execute_task)
        assert client.wait_for_server(WAIT)
        assert wait_until(lambda: poses and presence)
        assert wait_until(lambda: "/robot1/costbt_robot" in {n.full_name for n in tree.graph()})
    finally:
        robot.terminate()
        _out, err = robot.communicate(timeout=30)
    assert robot.returncode == 0, err


def test_robot_process_bad_ros_args_is_a_usage_error() -> None:
    cmd = [sys.executable, "-m", "costbt_backends.ros2.robot", "--tree", str(PAPER_TREE)]
    cmd += ["--scenario", str(PAPER_SCENARIO), "--ros-args", "-r", "__node:=9"]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=60, env=_env())
    assert done.returncode == 2
    assert done.stderr.splitlines()[-1].endswith(
        "error: --ros-args: -r __node:=9: node name '9' is invalid: the token '9' starts with a digit"
    )
