"""A ROS 2 robot process made of the simulated cell: ``python -m costbt_backends.ros2.robot``.

::

    python -m costbt_backends.ros2.robot --tree trees/paper/experiment.xml \\
        --scenario trees/paper/cooperative.scenario.yaml --speed 10
    costbt run trees/paper/experiment.xml --backend ros2          # in another shell

It serves ``costbt_interfaces/action/ExecuteTask`` on ``costbt/execute_task`` (in its namespace:
``/costbt/execute_task`` by default; ``--ros-args -r __ns:=/robot1`` makes it ``/robot1/costbt/execute_task``
and its pose ``/robot1/costbt/robot/pose``, as the ``ros2`` backend resolves them) with the sim's
:class:`~costbt_backends.sim.cell.Cell` (``action_type`` ``PickAndPlace``/``MoveTo``/``Pick``/``Place``
→ the cell's ``pick_and_place``/``move``/``pick``/``place`` on ``task_id``) and publishes what the
cell shows: ``/costbt/human/present`` and the poses (sensor data QoS, every step), and every task
event of the cell, the workers' and the robot's own (``worker_id`` ``robot``), on
``/costbt/human/intention`` (reliable, in the cell's order: ``claim`` → ``CLAIM``, ``start`` →
``START``, ``abandon`` → ``RELEASE``, ``done`` → ``DONE``), so the tree's ``tasks_done`` and
``task_claims`` include the robot's work and its trace gets the sim's ``task`` events. A ``CLAIM`` or
``RELEASE`` another node publishes there (``costbt serve``'s page, say) is handed to the cell's
worker of that id at the next step, as a scripted claim would be (a release gives the task back:
the cell's ``abandon``). The process does not hear its own samples (the subscription ignores its
participant); an unknown worker or task is a warning. The cell's clock
starts with the first goal (so the scenario's timeline lines up with the tree's first tick, as in
the sim); then the cell steps every ``--period`` wall seconds by ``period × --speed`` virtual
seconds (``--period`` defaults to the scenario's). The tasks' positions come from the tree
(``--tree``), with the scenario's overrides, as the sim backend places them. Goals are accepted at
any time; the cell is touched only by the stepping thread. Ctrl-C or SIGTERM stops it (running
goals are aborted). Every task event of the cell is printed as a line ``<virtual time> <phase>
<agent> <task>`` (phases ``claim``, ``start``, ``done``, ``abandon``).
"""

from __future__ import annotations

import argparse
import queue
import signal
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.action_common import stamp_now
from costbt_backends.ros2.action_server import ActionServer, ServerGoalHandle
from costbt_backends.ros2.node import Ros2Node, domain_id_from_env
from costbt_backends.ros2.world import PHASES, Intention, WorldTopics
from costbt_backends.sim.cell import CANCELLED, FAILED, RUNNING, SUCCEEDED, Cell, CellError
from costbt_backends.sim.scenario import Scenario

__all__ = ["KINDS", "RobotProcess", "main"]

#: ExecuteTask ``action_type`` → the cell's action kind.
KINDS: dict[str, str] = {"PickAndPlace": "pick_and_place", "MoveTo": "move", "Pick": "pick", "Place": "place"}
#: The cell's task event phases → HumanIntention codes.
_PHASES: dict[str, int] = {phase: code for code, phase in PHASES.items()}


@dataclass
class _Ticket:
    """A goal handed from its executor thread to the stepping thread, and its end."""

    handle: ServerGoalHandle
    kind: str
    target: str
    action: int | None = None
    cancel: bool = False
    outcome: tuple[str, str] | None = None  # (cell status, message)
    ended: threading.Event = field(default_factory=threading.Event)

    def end(self, status: str, message: str) -> None:
        self.outcome = (status, message)
        self.ended.set()


class RobotProcess:
    """Serves ExecuteTask with ``cell`` and publishes the cell's world on ``node``.

    Args:
        node: the node to serve and publish on.
        cell: the simulated cell (only :meth:`step` touches it).
        speed: virtual seconds per wall second.
        action: the action's name.
    """

    def __init__(
        self,
        node: Ros2Node,
        cell: Cell,
        speed: float = 1.0,
        action: str = "costbt/execute_task",
        report: Callable[[str], None] | None = None,
        topics: WorldTopics | None = None,
    ) -> None:
        """Create the action server and the publishers; ``report`` gets one line per task event.

        ``action`` and ``topics`` (default :class:`~costbt_backends.ros2.world.WorldTopics`) are
        resolved by ``node``: in its namespace, with its remappings.
        """
        self.node = node
        self.topics = t = (topics or WorldTopics()).resolved(node)
        self.action = node.resolve_name(action)
        self.report = report
        self.cell = cell
        self.speed = speed
        self.types = node.types
        self._inbox: queue.SimpleQueue[_Ticket] = queue.SimpleQueue()
        self._active: list[_Ticket] = []
        self._events: list[tuple[str, str, str]] = []  # (task, agent, phase) from the cell's sink
        self._claims_heard: queue.SimpleQueue[tuple[int, str, str]] = queue.SimpleQueue()  # (code, worker, task)
        cell.sink = self._on_cell_event
        self.present = node.publisher(t.human_present, "std_msgs/msg/Bool", ros_qos.SENSOR_DATA)
        self.human_pose = node.publisher(t.human_pose, "geometry_msgs/msg/PoseStamped", ros_qos.SENSOR_DATA)
        self.robot_pose = node.publisher(t.robot_pose, "geometry_msgs/msg/PoseStamped", ros_qos.SENSOR_DATA)
        self.intentions = node.publisher(t.human_intention, "costbt_interfaces/msg/HumanIntention", ros_qos.DEFAULT)
        self.server = ActionServer(node, self.action, self.types.execute_task, self._execute, accept=self._accept)
        self.claims = node.subscription(
            t.human_intention,
            "costbt_interfaces/msg/HumanIntention",
            self._on_intention,
            ros_qos.DEFAULT,
            ignore_own=True,
        )

    def _on_intention(self, message: Any) -> None:
        """Cyclone's thread: queue another node's CLAIM for the stepping thread (this process's own are not
        delivered: the subscription ignores its own participant's samples)."""
        code = int(message.intention)
        if code not in (Intention.CLAIM, Intention.RELEASE):
            return
        self._claims_heard.put((code, str(message.worker_id), str(message.task_id)))

    # --- goals (executor threads)

    def _accept(self, goal: Any) -> bool:
        return str(goal.action_type) in KINDS

    def _execute(self, handle: ServerGoalHandle) -> None:
        a = self.types.execute_task
        goal = handle.goal
        ticket = _Ticket(handle, KINDS[str(goal.action_type)], str(goal.task_id))
        self._inbox.put(ticket)
        handle.publish_feedback(self.types.message(a.feedback, progress=0.0, phase=ticket.kind))
        while not ticket.ended.wait(0.005):
            if handle.cancel_requested.is_set():
                ticket.cancel = True
        status, message = ticket.outcome or (FAILED, "no outcome")
        result = self.types.message(a.result, success=status == SUCCEEDED, message=message)
        if status == SUCCEEDED:
            handle.succeed(result)
        elif status == CANCELLED and handle.cancel_requested.is_set():
            handle.canceled(result)
        else:
            handle.abort(result)

    # --- the cell (the stepping thread only)

    def _on_cell_event(self, event: str, **fields: Any) -> None:
        if event == "task":
            task, agent, phase = str(fields.get("task")), str(fields.get("agent")), str(fields.get("phase"))
            self._events.append((task, agent, phase))
            if self.report is not None:
                self.report(f"{self.cell.time:.2f} {phase} {agent} {task}")

    def step(self, dt: float) -> None:
        """Take new goals and cancels, step the cell by ``dt`` virtual seconds, end goals, publish."""
        cell = self.cell
        while True:
            try:
                code, worker, task = self._claims_heard.get_nowait()
            except queue.Empty:
                break
            what = "claim" if code == Intention.CLAIM else "release"
            try:
                if code == Intention.CLAIM:
                    cell.claim(worker, task)
                else:  # the worker gives it back (the page's "give back" or "undo"): the cell's abandon
                    cell.release(worker, task)
            except CellError as exc:
                self.node.warn(f"{self.topics.human_intention}: ignored a {what} of {task!r} by {worker!r}: {exc}")
        while True:
            try:
                ticket = self._inbox.get_nowait()
            except queue.Empty:
                break
            try:
                ticket.action = cell.start_action(ticket.kind, ticket.target)
            except CellError as exc:
                ticket.end(FAILED, str(exc))
                continue
            self._active.append(ticket)
        for ticket in self._active:
            if ticket.cancel and ticket.action is not None and cell.action_status(ticket.action) == RUNNING:
                cell.cancel(ticket.action)
        cell.step(dt)
        still: list[_Ticket] = []
        for ticket in self._active:
            assert ticket.action is not None
            status = cell.action_status(ticket.action)
            if status == RUNNING:
                still.append(ticket)
            elif status == FAILED:
                ticket.end(FAILED, cell.failure(ticket.action))
            elif status == CANCELLED:
                ticket.end(CANCELLED, "canceled" if ticket.cancel else "replaced by a newer goal")
            else:
                ticket.end(SUCCEEDED, f"{ticket.kind} {ticket.target} done")
        self._active = still
        self.publish()

    def publish(self) -> None:
        """Publish presence, poses and the cell's new task events (the workers' and the robot's)."""
        cell, types = self.cell, self.types
        self.present.publish(types.message("std_msgs/msg/Bool", data=bool(cell.human_present)))
        self.robot_pose.publish(self._pose(cell.robot_position))
        human = cell.human_position
        if human is not None:
            self.human_pose.publish(self._pose(human))
        events, self._events = self._events, []
        for task, agent, phase in events:
            code = _PHASES.get(phase)
            if code is None:
                continue
            self.intentions.publish(
                types.message(
                    "costbt_interfaces/msg/HumanIntention",
                    stamp=stamp_now(types),
                    worker_id=agent,
                    task_id=task,
                    intention=code,
                )
            )

    def _pose(self, position: list[float]) -> Any:
        types = self.types
        return types.message(
            "geometry_msgs/msg/PoseStamped",
            header=types.message("std_msgs/msg/Header", stamp=stamp_now(types), frame_id="cell"),
            pose=types.message(
                "geometry_msgs/msg/Pose",
                position=types.message(
                    "geometry_msgs/msg/Point", x=float(position[0]), y=float(position[1]), z=float(position[2])
                ),
                orientation=types.message("geometry_msgs/msg/Quaternion", x=0.0, y=0.0, z=0.0, w=1.0),
            ),
        )

    def run(self, period: float, duration: float, stop: threading.Event) -> None:
        """Step every ``period`` wall seconds until ``stop`` or the cell's time passes ``duration``.

        The cell's clock starts with the first goal (as the sim's starts with the tree's first tick);
        until then the world is published every period with time standing still.
        """
        try:
            while not stop.is_set() and self._inbox.empty():
                self.publish()
                stop.wait(period)
            start = time.monotonic()
            k = 0
            while not stop.is_set() and self.cell.time < duration:
                k += 1
                self.step(period * self.speed if k > 1 else 0.0)
                stop.wait(max(0.0, start + k * period - time.monotonic()))
        finally:
            for ticket in self._active:
                ticket.end(FAILED, "the robot process stopped")
            self._active = []


def build_cell(tree: str, scenario: Scenario, seed: int) -> Cell:
    """The cell of ``scenario`` with the tasks of document ``tree`` placed as the sim backend places them.

    Raises:
        DiagnosticError: the tree or the scenario is invalid.
    """
    from costbt_backends.sim.backend import SimBackend, with_task_positions
    from costbt_dsl.backend import backend_factory
    from costbt_dsl.diagnostics import DiagnosticError

    loaded = backend_factory(SimBackend()).load(tree)
    if not loaded.ok or loaded.document is None:
        raise DiagnosticError(loaded.diagnostics)
    loaded = with_task_positions(loaded, scenario.tasks)
    assert loaded.document is not None
    tasks = loaded.document.task_list()
    positions = {t.id: t.position for t in tasks}
    human_tasks = {t.id for t in tasks if "human" in t.agents}
    return Cell(scenario, positions, human_tasks, seed)


def main(argv: list[str] | None = None) -> int:
    """The robot process's command line (the module docstring); exit 1 with located errors, 130 on an early Ctrl-C."""
    try:
        return _main(argv)
    except KeyboardInterrupt:  # before the stepping loop runs (which stops on it itself): no traceback
        return 130


def _main(argv: list[str] | None) -> int:
    from costbt_backends.ros2.names import RosNameError
    from costbt_backends.ros2.ros_args import RosArgsError, parse_ros_args, split_ros_args
    from costbt_backends.sim.scenario import load_scenario
    from costbt_dsl.diagnostics import DiagnosticError, SourceSpan, error, render_concise

    parser = argparse.ArgumentParser(
        prog="python -m costbt_backends.ros2.robot",
        description="Serve ExecuteTask and publish the cell's world from the simulated cell.",
        epilog="example: python -m costbt_backends.ros2.robot --tree trees/paper/experiment.xml "
        "--scenario trees/paper/cooperative.scenario.yaml --speed 10",
    )
    parser.add_argument("--tree", required=True, help="the tree whose costbt:Task elements place the objects")
    parser.add_argument("--scenario", required=True, help="a sim scenario (YAML)")
    parser.add_argument("--speed", type=float, default=1.0, help="virtual seconds per wall second")
    parser.add_argument("--period", type=float, default=None, help="wall seconds per step (default: the scenario's)")
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument(
        "--action", default="costbt/execute_task", help="the action's name (relative: in the node's namespace)"
    )
    rest, ros_tokens = split_ros_args(sys.argv[1:] if argv is None else argv)
    args = parser.parse_args(rest)
    try:
        node_args = parse_ros_args(ros_tokens or ()).for_node("costbt_robot")
    except RosArgsError as exc:
        parser.error(f"--ros-args: {exc}")
    # Bounded where read: NaN or inf made the first cell step raise (a traceback), a NaN period made
    # stop.wait raise, a period <= 0 busy-looped. The period bounds are `costbt run`'s and a scenario's.
    max_speed, min_period, max_period = 1000.0, 0.001, 86_400.0
    if not 0.0 < args.speed <= max_speed:  # also false for NaN
        parser.error(f"--speed must be > 0 and at most {max_speed:g} virtual seconds per wall second, got {args.speed}")
    if args.period is not None and not min_period <= args.period <= max_period:
        parser.error(f"--period must be wall seconds from {min_period:g} to {max_period:g}, got {args.period}")
    try:
        scenario = load_scenario(args.scenario)
        seed = args.seed if args.seed is not None else (scenario.seed or 0)
        cell = build_cell(args.tree, scenario, seed)
        try:
            domain_id = domain_id_from_env()
        except ValueError as exc:
            raise DiagnosticError([error("ROS101", str(exc), SourceSpan("$ROS_DOMAIN_ID", 1, 1))]) from None
        try:
            node = Ros2Node(
                node_args.name, namespace=node_args.namespace, remappings=node_args.remappings, domain_id=domain_id
            )
        except RosNameError as exc:
            raise DiagnosticError([error("ROS102", str(exc), SourceSpan("--ros-args", 1, 1))]) from None
    except DiagnosticError as exc:
        print("\n".join(render_concise(d) for d in exc.diagnostics), file=sys.stderr)
        return 1
    stop = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    try:
        try:
            robot = RobotProcess(node, cell, args.speed, args.action, report=lambda line: print(line, flush=True))
        except RosNameError as exc:
            print(render_concise(error("ROS102", str(exc), SourceSpan("--ros-args", 1, 1))), file=sys.stderr)
            return 1
        print(f"robot ready on domain {node.domain_id}: {robot.action} (node {node.full_name})", flush=True)
        try:
            robot.run(args.period if args.period is not None else scenario.period, scenario.duration, stop)
        except KeyboardInterrupt:
            stop.set()
        robot.server.join(2.0)
    finally:
        node.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
