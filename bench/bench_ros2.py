#!/usr/bin/env python3
"""ROS 2 transport latencies over loopback DDS (``make bench``).

Three processes on one private domain, Cyclone bound to the loopback interface:

* a robot process (this script with ``--serve``): costbt's own ``ActionServer`` on
  ``/costbt/execute_task`` (one feedback, then success, for every goal), an echo of
  ``/bench/ping`` on ``/bench/pong``, and, for every ``/bench/pose_ping``, a
  ``geometry_msgs/PoseStamped`` on ``/costbt/robot/pose`` whose x is the round number (it notes the
  monotonic time just before each publish and reports the times when its standard input closes);
* an independent test server (``tests/ros2/peers``: plain Cyclone DDS, hand-written types, no costbt
  code) serving the same action type on ``/bench/peer_task``, with the same one feedback and success;
* this process, which times, with costbt's ``ActionClient``, ``Subscription`` and ``WorldState``:

  - ``goal→result``: ``send_goal_async`` until the result has arrived (send_goal request and
    reply, get_result request and reply, the status and feedback between), against each server;
  - ``topic→callback``: the robot's pose publish until costbt's subscription callback runs here
    (a node with only that subscription);
  - ``topic→blackboard``: a pose publish until the position is in the ``WorldState`` snapshot and
    written to a tree's root blackboard (``write_world``), as a tick reads it (a node with only the
    world state's subscriptions; the waiting thread wakes on the world's update);
  - ``topic ping``: one ``std_msgs/Bool`` out and its echo back, the DDS floor of a round trip.

  Both servers keep the last 256 ended goals and republish the whole status array at every state
  change, as rcl_action does; goal→result grows with that array, so the table also gives the
  first goals apart from the last ones.

  The topic latencies are one way, from the robot's clock to this process's: both read the
  system-wide monotonic clock.

Prints a table of median and p99 in milliseconds; ``--json PATH`` also writes the records. The
domain is ``--domain`` (default 201) with a discovery tag of this run. Never asserts a time.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import threading
import time
import uuid
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
PEERS_DIR = ROOT / "tests" / "ros2"

ACTION = "/costbt/execute_task"
PEER_ACTION = "/bench/peer_task"
ROBOT_POSE = "/costbt/robot/pose"
#: Ended goals both servers keep and republish in every status array (costbt's ActionServer's bound).
KEEP_ENDED_GOALS = 256
#: Seconds to wait for one reply or sample before the round counts as lost.
ROUND_TIMEOUT = 5.0


def _loopback_uri(tag: str) -> str:
    return (
        "<CycloneDDS><Domain><General><Interfaces><NetworkInterface name='lo'/></Interfaces></General>"
        f"<Discovery><Tag>{tag}</Tag></Discovery></Domain></CycloneDDS>"
    )


def _serve(domain: int) -> None:
    """The robot side (see the module docstring); on stdin's end, prints the pose send times as JSON."""
    from costbt_backends.ros2 import qos as ros_qos
    from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
    from costbt_backends.ros2.interfaces import load_types
    from costbt_backends.ros2.node import Ros2Node

    types = load_types()
    a = types.execute_task
    sent: dict[int, int] = {}
    with Ros2Node("bench_robot", types=types, domain_id=domain) as node:

        def execute(handle: ServerGoalHandle) -> None:
            handle.publish_feedback(types.message(a.feedback, progress=1.0, phase="done"))
            handle.succeed(types.message(a.result, success=True, message=handle.goal.task_id))

        ActionServer(node, ACTION, a, execute)
        pong = node.publisher("/bench/pong", "std_msgs/msg/Bool")
        node.subscription("/bench/ping", "std_msgs/msg/Bool", pong.publish)
        pose = node.publisher(ROBOT_POSE, "geometry_msgs/msg/PoseStamped", ros_qos.SENSOR_DATA)
        counter = iter(range(1, 1 << 30))

        def publish_pose(_message: Any) -> None:
            number = next(counter)
            position = types.message("geometry_msgs/msg/Point", x=float(number), y=0.0, z=0.0)
            message = types.default("geometry_msgs/msg/PoseStamped")
            message.pose.position = position
            sent[number] = time.monotonic_ns()
            pose.publish(message)

        node.subscription("/bench/pose_ping", "std_msgs/msg/Bool", publish_pose)
        print("ready", flush=True)
        sys.stdin.read()
    print(json.dumps(sent), flush=True)


def _percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))]


def _summary(values: list[float]) -> dict[str, float]:
    return {"median": statistics.median(values), "p99": _percentile(values, 0.99), "n": len(values)}


def _goal_round_trips(node: Any, types: Any, name: str, rounds: int, warmup: int) -> list[float]:
    from costbt_backends.ros2.action_client import ActionClient

    a = types.execute_task
    client = ActionClient(node, name, a)
    if not client.wait_for_server(10.0):
        raise SystemExit(f"bench_ros2: no action server on {name} within 10 s")
    goal = types.message(a.goal, task_id="gear1", action_type="PickAndPlace", parameters=[])
    times: list[float] = []
    for i in range(warmup + rounds):
        start = time.perf_counter()
        handle = client.send_goal_async(goal).result(timeout=ROUND_TIMEOUT)
        handle.result.result(timeout=ROUND_TIMEOUT)
        if i >= warmup:
            times.append((time.perf_counter() - start) * 1e3)
    return times


def _wait_matched(matched: Any) -> None:
    deadline = time.monotonic() + 10.0
    while matched() == 0 and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(0.2)  # let the other direction match too


def _ping_round_trips(node: Any, types: Any, rounds: int, warmup: int) -> list[float]:
    pongs = threading.Semaphore(0)
    node.subscription("/bench/pong", "std_msgs/msg/Bool", lambda _m: pongs.release())
    ping = node.publisher("/bench/ping", "std_msgs/msg/Bool")
    _wait_matched(ping.matched)
    message = types.message("std_msgs/msg/Bool", data=True)
    times: list[float] = []
    for i in range(warmup + rounds):
        start = time.perf_counter()
        ping.publish(message)
        if not pongs.acquire(timeout=ROUND_TIMEOUT):
            raise SystemExit("bench_ros2: a ping was not echoed within 5 s")
        if i >= warmup:
            times.append((time.perf_counter() - start) * 1e3)
    return times


def _pose_rounds(node: Any, types: Any, rounds: int, arrived: Any) -> None:
    """Ask the robot for ``rounds`` poses, one at a time; ``arrived(number, timeout)`` waits for each."""
    trigger = node.publisher("/bench/pose_ping", "std_msgs/msg/Bool")
    _wait_matched(trigger.matched)
    message = types.message("std_msgs/msg/Bool", data=True)
    for _ in range(rounds):
        trigger.publish(message)
        arrived(ROUND_TIMEOUT)


def _topic_to_callback(domain: int, types: Any, rounds: int) -> dict[int, int]:
    """Per pose number, when costbt's subscription callback ran here (monotonic ns)."""
    from costbt_backends.ros2 import qos as ros_qos
    from costbt_backends.ros2.node import Ros2Node

    called: dict[int, int] = {}
    arrivals = threading.Semaphore(0)

    def on_pose(message: Any) -> None:
        called[int(message.pose.position.x)] = time.monotonic_ns()
        arrivals.release()

    with Ros2Node("bench_callback", types=types, domain_id=domain) as node:
        node.subscription(ROBOT_POSE, "geometry_msgs/msg/PoseStamped", on_pose, ros_qos.SENSOR_DATA)
        _pose_rounds(node, types, rounds, lambda timeout: arrivals.acquire(timeout=timeout))
    return called


def _topic_to_blackboard(domain: int, types: Any, rounds: int) -> dict[int, int]:
    """Per pose number, when a tree's root blackboard held it, through the world state (monotonic ns)."""
    from costbt_backends.ros2.feed import write_world
    from costbt_backends.ros2.node import Ros2Node
    from costbt_backends.ros2.world import WorldState
    from costbt_dsl.cost.world import ROBOT_POSITION
    from costbt_dsl.runtime.blackboard import Blackboard

    on_board: dict[int, int] = {}
    bb = Blackboard()
    with Ros2Node("bench_blackboard", types=types, domain_id=domain) as node:
        world = WorldState(node)

        def arrived(timeout: float) -> None:
            deadline = time.monotonic() + timeout
            version = world.version()
            while time.monotonic() < deadline:
                snapshot = world.snapshot()
                if snapshot.robot_position is not None and int(snapshot.robot_position[0]) not in on_board:
                    write_world(bb, snapshot)
                    seen = bb.get(ROBOT_POSITION)
                    if isinstance(seen, list):
                        on_board[int(seen[0])] = time.monotonic_ns()
                    return
                version = world.wait_for_update(version, deadline - time.monotonic())

        _pose_rounds(node, types, rounds, arrived)
    return on_board


def _one_way(sent: dict[int, int], arrived: dict[int, int], warmup: int) -> list[float]:
    """Milliseconds from each publish to its arrival, the first ``warmup`` arrivals left out."""
    numbers = sorted(n for n in arrived if n in sent)[warmup:]
    return [(arrived[n] - sent[n]) / 1e6 for n in numbers]


def _start(command: list[str], cwd: Path | None = None) -> subprocess.Popen[str]:
    process = subprocess.Popen(command, cwd=cwd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert process.stdout is not None
    if process.stdout.readline().strip() != "ready":
        process.kill()
        raise SystemExit(f"bench_ros2: {' '.join(command)} failed to start")
    return process


def _stop(process: subprocess.Popen[str]) -> str:
    assert process.stdin is not None and process.stdout is not None
    process.stdin.close()
    out = process.stdout.read()
    process.wait(timeout=10)
    return out


def _measure(domain: int, rounds: int, warmup: int) -> dict[str, Any]:
    from costbt_backends.ros2.interfaces import load_types
    from costbt_backends.ros2.node import Ros2Node

    robot = _start([sys.executable, __file__, "--serve", "--domain", str(domain)])
    peer = _start([sys.executable, "-m", "peers", "action", "--name", PEER_ACTION], cwd=PEERS_DIR)
    types = load_types()
    try:
        with Ros2Node("bench_tree", types=types, domain_id=domain) as node:
            own = _goal_round_trips(node, types, ACTION, rounds, warmup)
            independent = _goal_round_trips(node, types, PEER_ACTION, rounds, warmup)
            ping = _ping_round_trips(node, types, rounds, warmup)
        called = _topic_to_callback(domain, types, warmup + rounds)
        on_board = _topic_to_blackboard(domain, types, warmup + rounds)
    finally:
        _stop(peer)
        sent = {int(k): v for k, v in json.loads(_stop(robot).strip().splitlines()[-1]).items()}
    lost = 2 * (warmup + rounds) - len(called) - len(on_board)
    window = max(1, min(50, rounds // 4))
    return {
        "rounds": rounds,
        "goal_result_ms": _summary(own),
        "goal_result_first_ms": _summary(own[:window]),
        "goal_result_last_ms": _summary(own[-window:]),
        "goal_result_window": window,
        "goal_result_independent_ms": _summary(independent),
        "topic_callback_ms": _summary(_one_way(sent, called, warmup)),
        "topic_blackboard_ms": _summary(_one_way(sent, on_board, warmup)),
        "topic_ping_ms": _summary(ping),
        "topic_samples_lost": lost,
    }


ROWS = (
    ("goal→result, costbt's ActionServer", "goal_result_ms"),
    ("goal→result, independent test server", "goal_result_independent_ms"),
    ("topic→callback (one way)", "topic_callback_ms"),
    ("topic→blackboard (one way)", "topic_blackboard_ms"),
    ("topic ping (Bool round trip)", "topic_ping_ms"),
)


def _table(record: dict[str, Any]) -> str:
    width = max(len(label) for label, _key in ROWS)
    lines = [
        f"ros2 over loopback DDS, {record['rounds']} rounds; servers and publisher in their own processes",
        f"  {'measure':<{width}}   median ms      p99 ms",
    ]
    for label, key in ROWS:
        row = record[key]
        lines.append(f"  {label:<{width}}   {row['median']:9.3f}   {row['p99']:9.3f}")
    first, last = record["goal_result_first_ms"], record["goal_result_last_ms"]
    lines.append(
        f"  goal→result on costbt's server: first {record['goal_result_window']} timed goals median "
        f"{first['median']:.3f} ms, last {record['goal_result_window']} (status arrays of up to "
        f"{KEEP_ENDED_GOALS} ended goals) median {last['median']:.3f} ms"
    )
    if record["topic_samples_lost"]:
        lines.append(f"  ({record['topic_samples_lost']} best-effort pose samples lost, not counted)")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the bench (or, with ``--serve``, the robot side)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--rounds", type=int, default=300)
    parser.add_argument("--warmup", type=int, default=20)
    parser.add_argument("--domain", type=int, default=201)
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--serve", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    os.environ.setdefault("CYCLONEDDS_URI", _loopback_uri(f"costbt-bench-{uuid.uuid4().hex[:12]}"))
    os.environ.setdefault("COSTBT_INTERFACES_DIR", str(ROOT / "backends" / "costbt_interfaces"))
    os.environ["ROS_DOMAIN_ID"] = str(args.domain)
    if args.serve:
        _serve(args.domain)
        return 0
    record = _measure(args.domain, args.rounds, args.warmup)
    print(_table(record))
    if args.json is not None:
        args.json.write_text(json.dumps(record, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
