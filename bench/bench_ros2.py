#!/usr/bin/env python3
"""ExecuteTask goal → result round trips over loopback DDS (``make bench``).

A robot process (this script with ``--serve``, a separate DDS participant in its own process)
serves ``/costbt/execute_task`` and ends every goal at once, and echoes ``/bench/ping`` on
``/bench/pong``. The bench process then times, in the same run and on the same private domain:

* ``goal→result``: ``send_goal_async`` until the result arrives: send_goal request and reply,
  get_result request and (after the goal ends) its reply, with the status updates between;
* ``topic ping``: one ``std_msgs/Bool`` published and its echo received, the DDS floor under a
  single request/reply.

Prints median and p99 in milliseconds and the goal / ping ratio of the medians; ``--json PATH``
also writes the records. Cyclone is bound to the loopback interface (``CYCLONEDDS_URI``) and the
domain is private (``--domain``, default 201). Never asserts a time.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

LOOPBACK_URI = (
    "<CycloneDDS><Domain><General><Interfaces><NetworkInterface name='lo'/></Interfaces>"
    "</General></Domain></CycloneDDS>"
)
ACTION = "/costbt/execute_task"


def _serve(domain: int) -> None:
    """The robot side: end every goal at once; echo pings. Runs until SIGTERM."""
    from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
    from costbt_backends.ros2.interfaces import load_types
    from costbt_backends.ros2.node import Ros2Node

    types = load_types()
    a = types.execute_task
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    with Ros2Node("bench_robot", types=types, domain_id=domain) as node:

        def execute(handle: ServerGoalHandle) -> None:
            handle.succeed(types.message(a.result, success=True, message=handle.goal.task_id))

        ActionServer(node, ACTION, a, execute)
        pong = node.publisher("/bench/pong", "std_msgs/msg/Bool")
        node.subscription("/bench/ping", "std_msgs/msg/Bool", pong.publish)
        print("ready", flush=True)
        stop.wait()


def _percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(round(q * (len(ordered) - 1))))]


def _measure(domain: int, rounds: int, warmup: int) -> dict[str, Any]:
    from costbt_backends.ros2.action_client import ActionClient
    from costbt_backends.ros2.interfaces import load_types
    from costbt_backends.ros2.node import Ros2Node

    types = load_types()
    a = types.execute_task
    with Ros2Node("bench_tree", types=types, domain_id=domain) as node:
        client = ActionClient(node, ACTION, a)
        if not client.wait_for_server(10.0):
            raise SystemExit("bench_ros2: the robot process did not come up within 10 s")
        goal = types.message(a.goal, task_id="gear1", action_type="PickAndPlace", parameters=[])
        goal_ms: list[float] = []
        for i in range(warmup + rounds):
            start = time.perf_counter()
            handle = client.send_goal_async(goal).result(timeout=10.0)
            handle.result.result(timeout=10.0)
            if i >= warmup:
                goal_ms.append((time.perf_counter() - start) * 1e3)

        pongs = threading.Semaphore(0)
        node.subscription("/bench/pong", "std_msgs/msg/Bool", lambda _m: pongs.release())
        ping = node.publisher("/bench/ping", "std_msgs/msg/Bool")
        deadline = time.monotonic() + 10.0
        while ping.matched() == 0 and time.monotonic() < deadline:
            time.sleep(0.01)
        time.sleep(0.2)  # let the echo path match both ways
        message = types.message("std_msgs/msg/Bool", data=True)
        ping_ms: list[float] = []
        for i in range(warmup + rounds):
            start = time.perf_counter()
            ping.publish(message)
            if not pongs.acquire(timeout=10.0):
                raise SystemExit("bench_ros2: a ping was not echoed within 10 s")
            if i >= warmup:
                ping_ms.append((time.perf_counter() - start) * 1e3)
    return {
        "rounds": rounds,
        "goal_result_ms": {"median": statistics.median(goal_ms), "p99": _percentile(goal_ms, 0.99)},
        "topic_ping_ms": {"median": statistics.median(ping_ms), "p99": _percentile(ping_ms, 0.99)},
    }


def main(argv: list[str] | None = None) -> int:
    """Run the bench (or, with ``--serve``, the robot side)."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    parser.add_argument("--rounds", type=int, default=300)
    parser.add_argument("--warmup", type=int, default=20)
    parser.add_argument("--domain", type=int, default=201)
    parser.add_argument("--json", type=Path, default=None)
    parser.add_argument("--serve", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    os.environ.setdefault("CYCLONEDDS_URI", LOOPBACK_URI)
    os.environ.setdefault("COSTBT_INTERFACES_DIR", str(ROOT / "backends" / "costbt_interfaces"))
    if args.serve:
        _serve(args.domain)
        return 0
    robot = subprocess.Popen(
        [sys.executable, __file__, "--serve", "--domain", str(args.domain)],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        assert robot.stdout is not None
        if robot.stdout.readline().strip() != "ready":
            raise SystemExit("bench_ros2: the robot process failed to start")
        record = _measure(args.domain, args.rounds, args.warmup)
    finally:
        robot.terminate()
        robot.wait(timeout=10)
    goal, ping = record["goal_result_ms"], record["topic_ping_ms"]
    print(f"ros2 loopback, {args.rounds} rounds (robot in its own process)")
    print(f"  goal→result   median {goal['median']:7.3f} ms   p99 {goal['p99']:7.3f} ms")
    print(f"  topic ping    median {ping['median']:7.3f} ms   p99 {ping['p99']:7.3f} ms")
    print(f"  goal / ping   {goal['median'] / ping['median']:.1f}x")
    if args.json is not None:
        args.json.write_text(json.dumps(record, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
