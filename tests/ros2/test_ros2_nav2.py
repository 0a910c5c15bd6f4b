"""The Nav2 example end to end: ``costbt run`` of examples/nav2/navigate_w_recovery.xml against fake_nav2.py.

Both run as subprocesses on the test's loopback domain, as a user runs them in two shells: the
fake Nav2 first, then ``costbt run … --backend ros2 --nodes examples/nav2/nav2_nodes.py --scenario
examples/nav2/goal.scenario.yaml --until-done --trace …``. What happened is read from both sides:
the fake's log (``<t> <server> <event>``, in the order the calls arrived) and costbt's trace. The
last test serves the tree with ``costbt ros2 serve`` instead, the goal coming in an ExecuteTree
goal's payload. These tests need the declared ROS leaves (contract B) and their whole-message ports.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

from ros2_waits import WAIT, MakeNode
from test_ros2_nav2_support import EXAMPLE, fake_nav2

from costbt_backends.ros2.action_client import ActionClient
from costbt_backends.ros2.action_common import GoalStatus
from costbt_backends.ros2.interfaces import RosTypes

TREE = EXAMPLE / "navigate_w_recovery.xml"
NODES = EXAMPLE / "nav2_nodes.py"
SCENARIO = EXAMPLE / "goal.scenario.yaml"
PLAN, FOLLOW = "/compute_path_to_pose", "/follow_path"
GLOBAL = "/global_costmap/clear_entirely_global_costmap"
LOCAL = "/local_costmap/clear_entirely_local_costmap"
#: Seconds a whole run may take on a loaded machine (an upper bound, never asserted as a timing).
RUN_LIMIT = 120.0


def _command(trace: Path) -> list[str]:
    return [
        sys.executable,
        "-m",
        "costbt_dsl",
        "run",
        str(TREE),
        "--backend",
        "ros2",
        "--nodes",
        str(NODES),
        "--scenario",
        str(SCENARIO),
        "--until-done",
        "--trace",
        str(trace),
    ]


def _costbt(trace: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(_command(trace), capture_output=True, text=True, timeout=RUN_LIMIT, check=False)


def _events(trace: Path) -> list[dict[str, Any]]:
    return [json.loads(line) for line in trace.read_text().splitlines()]


def _completed_leaves(events: list[dict[str, Any]]) -> list[str]:
    """``name:STATUS`` of every leaf tick that completed, GoalUpdated left out (it fails on every tick it runs)."""
    return [
        f"{e['node']}:{e['status']}"
        for e in events
        if e["event"] == "leaf" and e["status"] in ("SUCCESS", "FAILURE") and e["id"] != "GoalUpdated"
    ]


def test_the_tree_plans_follows_and_replans_at_1_hz_to_success(domain: int, tmp_path: Path) -> None:
    trace = tmp_path / "nav2.jsonl"
    with fake_nav2("--speed", "2") as nav2:  # following the 2.24 m path takes about 2.2 s
        done = _costbt(trace)
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.startswith("SUCCESS after")
    calls = nav2.events()
    assert calls[:4] == [(PLAN, "goal"), (PLAN, "succeeded"), (FOLLOW, "goal"), (PLAN, "goal")]  # a replan
    assert calls[-1] == (FOLLOW, "succeeded")
    assert calls.count((FOLLOW, "goal")) == 1
    assert not [c for c in calls if c[1] == "aborted"]
    follow = next(line for line in nav2.lines() if line.split()[1:3] == [FOLLOW, "goal"])
    assert "24 poses controller_id=FollowPath" in follow  # the planned path, from the blackboard
    events = _events(trace)
    assert events[-1]["status"] == "SUCCESS"
    assert not [e for e in events if e["event"] == "error"]
    distances = [e["values"]["distance_to_goal"] for e in events if e["event"] == "blackboard"]
    heard = [d for d in distances if d is not None]
    assert heard and heard[0] > heard[-1]  # FollowPath's feedback, on the blackboard


def test_planning_failures_run_the_context_recovery_then_the_round_robins_first(domain: int, tmp_path: Path) -> None:
    """--fail-planning 2: the inner RecoveryNode clears the global costmap and plans again (aborted too);
    the outer one then runs the RoundRobin's first recovery (both costmaps cleared) and the pipeline again."""
    trace = tmp_path / "nav2.jsonl"
    with fake_nav2("--fail-planning", "2", "--speed", "10") as nav2:
        done = _costbt(trace)
    assert done.returncode == 0, done.stdout + done.stderr
    calls = nav2.events()
    assert calls[:10] == [
        (PLAN, "goal"),
        (PLAN, "aborted"),
        (GLOBAL, "called"),
        (PLAN, "goal"),
        (PLAN, "aborted"),
        (LOCAL, "called"),
        (GLOBAL, "called"),
        (PLAN, "goal"),
        (PLAN, "succeeded"),
        (FOLLOW, "goal"),
    ]
    assert calls[-1] == (FOLLOW, "succeeded")
    leaves = _completed_leaves(_events(trace))
    assert leaves[:6] == [
        "ComputePathToPose:FAILURE",
        "ClearGlobalCostmap-Context:SUCCESS",
        "ComputePathToPose:FAILURE",
        "ClearLocalCostmap-Subtree:SUCCESS",
        "ClearGlobalCostmap-Subtree:SUCCESS",
        "ComputePathToPose:SUCCESS",
    ]
    assert leaves[-1] == "FollowPath:SUCCESS"
    failed = [e for e in _events(trace) if e["event"] == "goal" and e["outcome"] == "failed"]
    assert [e["reason"] for e in failed] == ["/compute_path_to_pose: the goal was aborted by the server"] * 2


def test_more_planning_failures_take_the_next_recovery_in_turn(domain: int, tmp_path: Path) -> None:
    """--fail-planning 4: the RoundRobin's first recovery (clearing), and on the next failure its second (Spin)."""
    trace = tmp_path / "nav2.jsonl"
    with fake_nav2("--fail-planning", "4", "--speed", "20") as nav2:
        done = _costbt(trace)
    assert done.returncode == 0, done.stdout + done.stderr
    calls = [c for c in nav2.events() if c[1] != "goal" or c[0] != PLAN]
    assert calls[:11] == [
        (PLAN, "aborted"),
        (GLOBAL, "called"),
        (PLAN, "aborted"),
        (LOCAL, "called"),
        (GLOBAL, "called"),
        (PLAN, "aborted"),
        (GLOBAL, "called"),
        (PLAN, "aborted"),
        ("/spin", "goal"),
        ("/spin", "succeeded"),
        (PLAN, "succeeded"),
    ]
    assert calls[-1] == (FOLLOW, "succeeded")
    assert "Spin:SUCCESS" in _completed_leaves(_events(trace))


def test_ctrl_c_cancels_the_running_follow_path_goal(domain: int, tmp_path: Path) -> None:
    trace = tmp_path / "nav2.jsonl"
    with fake_nav2("--speed", "0.1") as nav2:  # following takes about 45 s: it is running when Ctrl-C comes
        run = subprocess.Popen(_command(trace), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            assert nav2.wait_for(FOLLOW, "goal"), nav2.lines()
            run.send_signal(signal.SIGINT)
            out, err = run.communicate(timeout=RUN_LIMIT)
        finally:
            if run.poll() is None:
                run.kill()
                run.communicate(timeout=WAIT)
        assert run.returncode == 130, out + err
        assert nav2.wait_for(FOLLOW, "canceled"), nav2.lines()
    assert (FOLLOW, "succeeded") not in nav2.events()
    assert any(e["event"] == "halt" and e["id"] == "FollowPath" for e in _events(trace))


def test_a_served_tree_takes_its_goal_from_the_execute_tree_payload(
    domain: int, make_node: MakeNode, types: RosTypes
) -> None:
    """``costbt ros2 serve`` of the tree: each ExecuteTree goal's JSON payload puts ``goal`` on the blackboard."""
    serve = [sys.executable, "-m", "costbt_dsl", "ros2", "serve", str(TREE), "--nodes", str(NODES), "--period", "0.01"]
    with fake_nav2("--speed", "10") as nav2:
        server = subprocess.Popen(serve, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            assert server.stdout is not None
            assert server.stdout.readline().startswith("serving /costbt/execute_tree")
            action = types.action("costbt_interfaces/action/ExecuteTree")
            client = ActionClient(make_node("sender"), "/costbt/execute_tree", action)
            assert client.wait_for_server(WAIT)
            pose = {"header": {"frame_id": "map"}, "pose": {"position": {"x": 1.0, "y": 0.0}}}
            goal = types.message(action.goal, target_tree="MainTree", payload=json.dumps({"goal": pose}))
            handle = client.send_goal(goal, WAIT)
            assert handle.accepted
            outcome = handle.result.result(RUN_LIMIT)
            assert outcome.status == GoalStatus.SUCCEEDED, outcome.result.return_message
        finally:
            server.send_signal(signal.SIGTERM)
            _out, err = server.communicate(timeout=RUN_LIMIT)
        assert server.returncode == 143, err
    plan = next(line for line in nav2.lines() if line.split()[1:3] == [PLAN, "goal"])
    assert "x=1.00 y=0.00" in plan
    assert nav2.events()[-1] == (FOLLOW, "succeeded")
