"""A fake Nav2 in one process: the planner, controller and behavior servers a Nav2 tree calls.

::

    python examples/nav2/fake_nav2.py [--fail-planning N] [--speed X]

It serves, under Nav2's default names and with the ``nav2_msgs`` types of ``interfaces/`` (Nav2
Humble's fields), over costbt's own ROS 2 transport (no ROS install needed):

- ``/compute_path_to_pose`` (``nav2_msgs/action/ComputePathToPose``): a straight-line
  ``nav_msgs/Path`` from the start (when ``use_start``) or the robot to the goal; with
  ``--fail-planning N`` the first N goals abort;
- ``/follow_path`` (``FollowPath``): drives along the path at 0.5 m/s, feedback ``distance_to_goal``
  and ``speed``; succeeds at the path's end;
- ``/spin`` (``Spin``): turns by ``target_yaw`` at 1 rad/s; ``/backup`` (``BackUp``): backs up
  ``target.x`` m at ``speed``; ``/wait`` (``Wait``): waits ``time``, feedback ``time_left``;
- ``/global_costmap/clear_entirely_global_costmap`` and ``/local_costmap/clear_entirely_local_costmap``
  (``nav2_msgs/srv/ClearEntireCostmap``): answer at once.

Time is simulated: ``--speed X`` runs X simulated seconds per wall second (default 1), from the
first goal or service call on (the clock stands at 0 until then). The robot is
a point with a heading, starting at the origin of ``map``; following a path moves it to the path's
end, spinning turns it, backing up moves it back. A goal whose ``time_allowance`` (Spin, BackUp) is
shorter than it needs aborts when the allowance is used up. Every goal can be canceled; a new goal
on a server that is still busy with an older one preempts it (the older goal aborts), as Nav2's
servers take a new goal. Each goal, its end and each service call is one line on stdout,
``<simulated time> <server> <event> [details]`` with the events ``goal``, ``succeeded``,
``aborted``, ``canceled`` and ``called``, so a test can check the order of the calls. The
line ``ready`` says the servers exist. Ctrl-C or SIGTERM ends the running goals (aborted) and exits
with status 0.
"""

from __future__ import annotations

import argparse
import math
import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from costbt_backends.ros2.action_common import stamp_now
from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.interfaces import ActionTypes, RosTypes, load_types
from costbt_backends.ros2.node import Reply, Ros2Node, domain_id_from_env

__all__ = [
    "ACTIONS",
    "INTERFACES",
    "SERVICES",
    "FakeNav2",
    "Pose2D",
    "SimClock",
    "main",
]

#: The interface package folder of this example (nav2_msgs with Nav2 Humble's fields).
INTERFACES = Path(__file__).resolve().parent / "interfaces"
#: Nav2's default action names and their types.
ACTIONS: dict[str, str] = {
    "/compute_path_to_pose": "nav2_msgs/action/ComputePathToPose",
    "/follow_path": "nav2_msgs/action/FollowPath",
    "/spin": "nav2_msgs/action/Spin",
    "/wait": "nav2_msgs/action/Wait",
    "/backup": "nav2_msgs/action/BackUp",
}
#: Nav2's default costmap-clearing services and their type.
SERVICES: dict[str, str] = {
    "/global_costmap/clear_entirely_global_costmap": "nav2_msgs/srv/ClearEntireCostmap",
    "/local_costmap/clear_entirely_local_costmap": "nav2_msgs/srv/ClearEntireCostmap",
}
#: Simulated motion: metres per second along a path, radians per second turning.
LINEAR_SPEED = 0.5
ANGULAR_SPEED = 1.0
#: BackUp's speed when a goal gives none (m/s).
DEFAULT_BACKUP_SPEED = 0.025
#: Simulated seconds a plan takes.
PLANNING_TIME = 0.1
#: Distance between the poses of a planned path (m).
PATH_RESOLUTION = 0.1
#: Wall seconds between two steps of a running goal (feedback is published at each step).
STEP = 0.02
#: Largest --speed accepted (simulated seconds per wall second).
MAX_SPEED = 1000.0


@dataclass
class Pose2D:
    """The robot's pose in ``map``: position (m) and heading (rad)."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0


class SimClock:
    """Simulated seconds since the first call (goal or service request): ``speed`` of them per wall second."""

    def __init__(self, speed: float = 1.0) -> None:
        """Stand still at 0 until :meth:`start`."""
        self.speed = speed
        self._start: float | None = None
        self._lock = threading.Lock()

    def start(self) -> None:
        """Start the clock (once; later calls do nothing)."""
        with self._lock:
            if self._start is None:
                self._start = time.monotonic()

    def now(self) -> float:
        """The simulated time (s); 0 before :meth:`start`."""
        started = self._start
        return 0.0 if started is None else (time.monotonic() - started) * self.speed


def _yaw_of(q: Any) -> float:
    """The heading of quaternion ``q`` (rotation about z)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def _seconds(duration: Any) -> float:
    """A ``builtin_interfaces`` Duration in seconds."""
    return float(duration.sec) + float(duration.nanosec) * 1e-9


class FakeNav2:
    """The servers of the module docstring on ``node``.

    Args:
        node: the node to serve on (its type store must have nav2_msgs: :data:`INTERFACES`).
        fail_planning: how many planning goals abort, the first ones.
        speed: simulated seconds per wall second.
        report: receives one line per goal, goal end and service call (default: print to stdout).
    """

    def __init__(
        self,
        node: Ros2Node,
        fail_planning: int = 0,
        speed: float = 1.0,
        report: Callable[[str], None] | None = None,
    ) -> None:
        """Create the action servers and the services."""
        self.node = node
        self.types: RosTypes = node.types
        self.clock = SimClock(speed)
        self.pose = Pose2D()
        self.stop = threading.Event()
        self._failures_left = fail_planning
        self._report = report if report is not None else _print_line
        self._lock = threading.Lock()
        self._current: dict[str, ServerGoalHandle] = {}  # per action: the goal that preempted the others
        executors: dict[str, Callable[[str, ActionTypes, ServerGoalHandle], None]] = {
            "/compute_path_to_pose": self._plan,
            "/follow_path": self._follow,
            "/spin": self._spin,
            "/wait": self._wait,
            "/backup": self._backup,
        }
        self.servers: dict[str, ActionServer] = {}
        for name, type_name in ACTIONS.items():
            action = self.types.action(type_name)
            self.servers[name] = ActionServer(node, name, action, self._executor(name, action, executors[name]))
        for name, type_name in SERVICES.items():
            service = self.types.service(type_name)
            node.service(name, service.request, service.response, self._clearer(name, service.response))

    # --- reporting

    def log(self, server: str, event: str, details: str = "") -> None:
        """Report one line: ``<simulated time> <server> <event> [details]``."""
        line = f"{self.clock.now():.2f} {server} {event}"
        with self._lock:
            self._report(f"{line} {details}" if details else line)

    # --- goals

    def _executor(
        self, name: str, action: ActionTypes, run: Callable[[str, ActionTypes, ServerGoalHandle], None]
    ) -> Callable[[ServerGoalHandle], None]:
        def execute(handle: ServerGoalHandle) -> None:
            self.clock.start()
            with self._lock:
                self._current[name] = handle
            run(name, action, handle)

        return execute

    def _run_for(self, name: str, handle: ServerGoalHandle, seconds: float, step: Callable[[float], None]) -> str:
        """Let ``seconds`` of simulated time pass, calling ``step(elapsed)`` every :data:`STEP` wall seconds.

        Returns ``done``, or why it ended early: ``canceled``, ``preempted`` (a newer goal on the
        same server), ``stopped`` (the process is ending).
        """
        start = self.clock.now()
        while True:
            elapsed = min(seconds, self.clock.now() - start)
            step(elapsed)
            if elapsed >= seconds:
                return "done"
            if handle.cancel_requested.is_set():
                return "canceled"
            with self._lock:
                if self._current.get(name) is not handle:
                    return "preempted"
            if self.stop.wait(STEP):
                return "stopped"

    def _end(self, name: str, handle: ServerGoalHandle, why: str, result: Any, details: str = "") -> None:
        """Report the goal's end, then end it as ``_run_for``'s ``why`` says, with ``result``.

        Reported first, so the line is out before the client can know the outcome.
        """
        if why == "done":
            self.log(name, "succeeded", details)
            handle.succeed(result)
        elif why == "canceled":
            self.log(name, "canceled")
            handle.canceled(result)
        else:
            self.log(name, "aborted", why)
            handle.abort(result)

    def _duration(self, seconds: float) -> Any:
        """``seconds`` (not below 0) as a ``builtin_interfaces/msg/Duration``."""
        sec, nanosec = divmod(max(0, round(seconds * 1e9)), 1_000_000_000)
        return self.types.message("builtin_interfaces/msg/Duration", sec=int(sec), nanosec=int(nanosec))

    def _plan(self, name: str, action: ActionTypes, handle: ServerGoalHandle) -> None:
        goal = handle.goal
        target = goal.goal.pose.position
        self.log(name, "goal", f"x={target.x:.2f} y={target.y:.2f} planner_id={goal.planner_id or '-'}")
        with self._lock:
            fail = self._failures_left > 0
            if fail:
                self._failures_left -= 1
        why = self._run_for(name, handle, PLANNING_TIME, lambda _elapsed: None)
        result = self.types.default(action.result)
        if why == "done" and fail:
            self.log(name, "aborted", "no valid path (--fail-planning)")
            handle.abort(result)
            return
        if why == "done":
            result.path = self._straight_path(goal)
            result.planning_time = self._duration(PLANNING_TIME)
        self._end(name, handle, why, result, f"{len(result.path.poses)} poses")

    def _straight_path(self, goal: Any) -> Any:
        """A straight path from the start (``use_start``) or the robot to ``goal.goal``, a pose every 0.1 m."""
        types = self.types
        end = goal.goal.pose
        frame = str(goal.goal.header.frame_id) or "map"
        if goal.use_start:
            x0, y0 = float(goal.start.pose.position.x), float(goal.start.pose.position.y)
        else:
            with self._lock:
                x0, y0 = self.pose.x, self.pose.y
        x1, y1 = float(end.position.x), float(end.position.y)
        length = math.hypot(x1 - x0, y1 - y0)
        count = max(1, math.ceil(length / PATH_RESOLUTION))
        heading = math.atan2(y1 - y0, x1 - x0) if length > 0 else 0.0
        header = types.message("std_msgs/msg/Header", stamp=stamp_now(types), frame_id=frame)
        poses = []
        for k in range(count + 1):
            f = k / count
            if k == count:
                orientation = end.orientation
            else:
                orientation = types.message(
                    "geometry_msgs/msg/Quaternion", x=0.0, y=0.0, z=math.sin(heading / 2), w=math.cos(heading / 2)
                )
            point = types.message("geometry_msgs/msg/Point", x=x0 + f * (x1 - x0), y=y0 + f * (y1 - y0), z=0.0)
            pose = types.message("geometry_msgs/msg/Pose", position=point, orientation=orientation)
            poses.append(types.message("geometry_msgs/msg/PoseStamped", header=header, pose=pose))
        return types.message("nav_msgs/msg/Path", header=header, poses=poses)

    def _follow(self, name: str, action: ActionTypes, handle: ServerGoalHandle) -> None:
        goal = handle.goal
        points = [(float(p.pose.position.x), float(p.pose.position.y)) for p in goal.path.poses]
        self.log(name, "goal", f"{len(points)} poses controller_id={goal.controller_id or '-'}")
        result = self.types.default(action.result)
        if not points:
            self.log(name, "aborted", "empty path")
            handle.abort(result)
            return
        segments = [math.hypot(b[0] - a[0], b[1] - a[1]) for a, b in zip(points, points[1:], strict=False)]
        length = sum(segments)

        def step(elapsed: float) -> None:
            travelled = min(length, LINEAR_SPEED * elapsed)
            x, y = _along(points, segments, travelled)
            with self._lock:
                self.pose.x, self.pose.y = x, y
            feedback = self.types.message(
                action.feedback, distance_to_goal=float(length - travelled), speed=float(LINEAR_SPEED)
            )
            handle.publish_feedback(feedback)

        why = self._run_for(name, handle, length / LINEAR_SPEED, step)
        if why == "done":
            with self._lock:
                self.pose.yaw = _yaw_of(goal.path.poses[-1].pose.orientation)
        self._end(name, handle, why, result, f"at x={self.pose.x:.2f} y={self.pose.y:.2f}")

    def _spin(self, name: str, action: ActionTypes, handle: ServerGoalHandle) -> None:
        goal = handle.goal
        target = float(goal.target_yaw)
        self.log(name, "goal", f"target_yaw={target:.2f}")
        with self._lock:
            yaw0 = self.pose.yaw
        sign = 1.0 if target >= 0 else -1.0

        def step(elapsed: float) -> None:
            turned = min(abs(target), ANGULAR_SPEED * elapsed)
            with self._lock:
                self.pose.yaw = yaw0 + sign * turned
            handle.publish_feedback(self.types.message(action.feedback, angular_distance_traveled=float(turned)))

        self._timed(name, action, handle, abs(target) / ANGULAR_SPEED, _seconds(goal.time_allowance), step)

    def _backup(self, name: str, action: ActionTypes, handle: ServerGoalHandle) -> None:
        goal = handle.goal
        distance = abs(float(goal.target.x))
        speed = abs(float(goal.speed)) or DEFAULT_BACKUP_SPEED
        self.log(name, "goal", f"target.x={distance:.2f} speed={speed:.3f}")
        with self._lock:
            x0, y0, yaw = self.pose.x, self.pose.y, self.pose.yaw

        def step(elapsed: float) -> None:
            moved = min(distance, speed * elapsed)
            with self._lock:
                self.pose.x, self.pose.y = x0 - moved * math.cos(yaw), y0 - moved * math.sin(yaw)
            handle.publish_feedback(self.types.message(action.feedback, distance_traveled=float(moved)))

        self._timed(name, action, handle, distance / speed, _seconds(goal.time_allowance), step)

    def _wait(self, name: str, action: ActionTypes, handle: ServerGoalHandle) -> None:
        seconds = max(0.0, _seconds(handle.goal.time))
        self.log(name, "goal", f"time={seconds:.2f}")

        def step(elapsed: float) -> None:
            handle.publish_feedback(self.types.message(action.feedback, time_left=self._duration(seconds - elapsed)))

        self._timed(name, action, handle, seconds, 0.0, step)

    def _timed(
        self,
        name: str,
        action: ActionTypes,
        handle: ServerGoalHandle,
        needed: float,
        allowance: float,
        step: Callable[[float], None],
    ) -> None:
        """Run a behavior for ``needed`` simulated seconds, aborting after ``allowance`` (0: no limit)."""
        limited = 0.0 < allowance < needed
        started = self.clock.now()
        why = self._run_for(name, handle, allowance if limited else needed, step)
        result = self.types.default(action.result)
        result.total_elapsed_time = self._duration(self.clock.now() - started)
        if why == "done" and limited:
            self.log(name, "aborted", f"time_allowance of {allowance:g} s exceeded")
            handle.abort(result)
            return
        self._end(name, handle, why, result)

    # --- services

    def _clearer(self, name: str, response_type: str) -> Callable[[Any, Reply], None]:
        def clear(_request: Any, reply: Reply) -> None:
            self.clock.start()
            self.log(name, "called")
            reply(self.types.default(response_type))

        return clear

    def close(self, timeout: float = 2.0) -> None:
        """End the running goals (aborted) and wait up to ``timeout`` s for their threads."""
        self.stop.set()
        for server in self.servers.values():
            server.join(timeout / max(1, len(self.servers)))


def _along(points: list[tuple[float, float]], segments: list[float], distance: float) -> tuple[float, float]:
    """The point ``distance`` m along the polyline ``points`` (whose segment lengths are ``segments``)."""
    left = distance
    for (a, b), length in zip(zip(points, points[1:], strict=False), segments, strict=False):
        if left <= length and length > 0:
            f = left / length
            return a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])
        left -= length
    return points[-1]


def _print_line(line: str) -> None:
    print(line, flush=True)


def main(argv: list[str] | None = None) -> int:
    """The command line (the module docstring); 1 with a message on a bad ``$ROS_DOMAIN_ID``, 2 on bad flags."""
    parser = argparse.ArgumentParser(
        prog="python examples/nav2/fake_nav2.py",
        description="A fake Nav2: planner, controller, behaviors and costmap services for Nav2 trees.",
    )
    parser.add_argument("--fail-planning", type=int, default=0, metavar="N", help="the first N planning goals abort")
    parser.add_argument("--speed", type=float, default=1.0, help="simulated seconds per wall second (default 1)")
    args = parser.parse_args(argv)
    if args.fail_planning < 0:
        parser.error(f"--fail-planning must be 0 or more, got {args.fail_planning}")
    if not 0.0 < args.speed <= MAX_SPEED:  # also false for NaN
        parser.error(f"--speed must be > 0 and at most {MAX_SPEED:g}, got {args.speed}")
    try:
        domain_id = domain_id_from_env()
    except ValueError as exc:
        print(f"fake_nav2: {exc}", file=sys.stderr)
        return 1
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    node = Ros2Node("fake_nav2", types=load_types(paths=[INTERFACES]), domain_id=domain_id)
    try:
        nav2 = FakeNav2(node, args.fail_planning, args.speed)
        print(f"fake Nav2 on domain {domain_id}: {', '.join([*ACTIONS, *SERVICES])}", flush=True)
        print("ready", flush=True)
        try:
            while not stop.wait(0.2):
                pass
        except KeyboardInterrupt:
            pass
        nav2.close()
    finally:
        node.close()
    return 0


if __name__ == "__main__":
    try:
        raise SystemExit(main())
    except KeyboardInterrupt:  # before the servers run: no traceback
        raise SystemExit(130) from None
