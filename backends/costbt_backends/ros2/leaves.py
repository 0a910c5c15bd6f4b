"""The ros2 backend's leaves: robot actions as ExecuteTask goals, and conditions on the world topics.

=================== ========= ===================================================================
``PickAndPlace``    action    port ``task``; the goal's ``task_id`` is the port's value.
``MoveTo``          action    port ``target`` (a task id or a named location).
``Pick``            action    port ``object`` (a task id).
``Place``           action    port ``object`` (a task id).
``IsHumanDoing``    condition port ``task``: a worker claimed it (``/costbt/human/intention``).
``IsTaskDone``      condition port ``task``: someone finished it.
``IsHumanPresent``  condition ``/costbt/human/present`` said true last.
=================== ========= ===================================================================

An action sends one ``costbt_interfaces/action/ExecuteTask`` goal when first ticked (``action_type``
is the leaf's type, ``parameters`` every port that is set, as text) and is RUNNING until the
result (see :class:`~costbt_backends.ros2.goal_tracker.GoalTracker` for the FAILURE reasons, which
are reported as ``goal`` run events, and on the terminal by :class:`GoalFailures`: the first
failure of each reason at once, the count of each at the end of the run). Halting it cancels the
goal and waits, up to the backend's bound, for the acknowledgement. Conditions read the world
snapshot the backend takes before every root tick, so every leaf of one tick sees the same world.
Every leaf finds the backend's :class:`Ros2Services` in ``ctx.services["ros2"]``.
"""

from __future__ import annotations

import sys
import threading
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

from costbt_backends.ros2.action_client import ActionClient, GoalOutcome
from costbt_backends.ros2.action_common import GoalStatus
from costbt_backends.ros2.goal_tracker import cancel_all, judge_execute_task
from costbt_backends.ros2.ros_nodes import FeedbackRouter, RosActionNode
from costbt_backends.ros2.world import WorldSnapshot
from costbt_dsl import ConditionNode, InputPort, TreeNode
from costbt_dsl.compile.build import leaf_service, required_port
from costbt_dsl.runtime import status as st

if TYPE_CHECKING:
    from costbt_backends.ros2.ros_nodes import RosEndpoints
    from costbt_dsl.ir.catalogue import PortSpec

__all__ = ["LEAVES", "NODE_TYPES", "SERVICE", "GoalFailures", "Ros2Services"]

#: The key of the backend's services in ``TreeContext.services``.
SERVICE = "ros2"
#: The agent id of the robot in ``task_claims`` (claims by it are not a worker's).
ROBOT_ID = "robot"


def _stderr(line: str) -> None:
    print(line, file=sys.stderr, flush=True)


class GoalFailures:
    """Says on the terminal why goals fail: once per reason when it first happens, with the counts at the end.

    A tree that retries a failing goal (``KeepRunningUntilSuccess`` against a robot that is gone)
    fails it every few seconds; each failure is a ``goal`` trace event, but the terminal gets one
    line per reason (``ros2: a goal failed: <reason> ...``) and, from :meth:`summary`, one line per
    reason with how often it happened.

    Args:
        say: where a line goes (default: standard error).
    """

    def __init__(self, say: Callable[[str], None] = _stderr) -> None:
        self.say = say
        self.counts: Counter[str] = Counter()
        self._lock = threading.Lock()

    def record(self, reason: str) -> None:
        """Count a failure; the first of its reason is said at once."""
        with self._lock:
            self.counts[reason] += 1
            first = self.counts[reason] == 1
        if first:
            self.say(f"ros2: a goal failed: {reason} (further failures for this reason are counted)")

    def summary(self) -> None:
        """One line per reason with its count (nothing when no goal failed); the counts start again."""
        with self._lock:
            counts, self.counts = self.counts, Counter()
        for reason, n in counts.items():
            self.say(f"ros2: {n} goal(s) failed: {reason}")


@dataclass
class Ros2Services:
    """What the leaves share: the action client, the timeouts, the world as of this tick, the failure log.

    :meth:`endpoints` holds the clients, publishers and subscriptions of the leaves for any ROS
    interface (:mod:`~costbt_backends.ros2.ros_nodes`), made on the action client's node.
    """

    client: ActionClient
    answer_timeout: float
    halt_bound: float
    world: WorldSnapshot = field(default_factory=WorldSnapshot)
    failures: GoalFailures = field(default_factory=GoalFailures)
    _endpoints: RosEndpoints | None = field(default=None, repr=False)

    def endpoints(self) -> RosEndpoints:
        """The run's :class:`~costbt_backends.ros2.ros_nodes.RosEndpoints` (made on first use)."""
        if self._endpoints is None:
            from costbt_backends.ros2.ros_nodes import RosEndpoints

            self._endpoints = RosEndpoints(self.client.node)
        return self._endpoints

    def cancel_all(self, bound: float) -> list[bytes]:
        """Cancel every goal still running, on the ExecuteTask client and every other action client."""
        missed = cancel_all(self.client, bound)
        if self._endpoints is not None:
            missed.extend(self._endpoints.cancel_all(bound))
        return missed


def _services(node: TreeNode) -> Ros2Services:
    return leaf_service(node, SERVICE, Ros2Services, "ros2")


class ExecuteTaskNode(RosActionNode):
    """A robot action: one ExecuteTask goal per activation, its task id read from port ``port_name``.

    A :class:`~costbt_backends.ros2.ros_nodes.RosActionNode` of ``costbt_interfaces/action/ExecuteTask``
    whose client, timeouts and halt bound are the backend's (``extra["action"]``, ``answer_timeout``,
    ``halt_bound``) rather than ports and class attributes. Attributes the tree gives beyond the
    declared port are ports too (``free_ports``): every port that is set goes into the goal's
    ``parameters``.
    """

    name_port = ""  # the backend names the action, not a port
    action_type = "costbt_interfaces/action/ExecuteTask"
    provided_ports: ClassVar[Sequence[PortSpec]] = ()
    port_name: ClassVar[str] = "task"
    free_ports = True

    def setup(self) -> None:
        """Find the services and the task port."""
        self._ros_setup()
        self.task_port = required_port(self, self.port_name)
        self.tracker = None
        self._no_feedback = FeedbackRouter()

    def _ros_name(self) -> str:
        return self.services.client.names.name

    def _client(self, name: str) -> tuple[ActionClient, FeedbackRouter]:
        return self.services.client, self._no_feedback

    def _goal_timeouts(self) -> tuple[float, float, float]:
        """Sent at once (a missing server is "no action server answered"); no result limit."""
        return 0.0, self.services.answer_timeout, 0.0

    def cancel_bound(self) -> float:
        """The backend's ``halt_bound``."""
        return self.services.halt_bound

    def set_goal(self, goal: Any) -> bool:
        """The task id, the leaf's type as ``action_type``, every set port as a parameter."""
        types = self.services.client.node.types
        goal.task_id = _text(self.task_port.get())
        goal.action_type = self.id
        goal.parameters = [
            types.message("costbt_interfaces/msg/KeyValue", key=name, value=_text(port.get()))
            for name, port in sorted(self.ports.items())
            if port.is_set
        ]
        return True

    def on_result(self, result: Any, status: GoalStatus) -> int:  # type: ignore[override]
        """SUCCESS when the goal succeeded with ``success`` true (:func:`judge_execute_task`)."""
        verdict = judge_execute_task(GoalOutcome(status, result))
        self.reason = verdict.reason if verdict.status == st.FAILURE else ""
        return verdict.status


_TASK = "a task id"


class PickAndPlaceNode(ExecuteTaskNode):
    """An ExecuteTask goal: the whole pick-and-place of the task's object."""

    node_id = "PickAndPlace"
    provided_ports = (InputPort("task", str, description=_TASK),)
    port_name = "task"


class MoveToNode(ExecuteTaskNode):
    """An ExecuteTask goal: drive to a task's object or a named location."""

    node_id = "MoveTo"
    provided_ports = (InputPort("target", str, description="a task id (its object) or a named location"),)
    port_name = "target"


class PickNode(ExecuteTaskNode):
    """An ExecuteTask goal: pick a task's object."""

    node_id = "Pick"
    provided_ports = (InputPort("object", str, description=_TASK),)
    port_name = "object"


class PlaceNode(ExecuteTaskNode):
    """An ExecuteTask goal: place the held object into the box."""

    node_id = "Place"
    provided_ports = (InputPort("object", str, description=_TASK),)
    port_name = "object"


class _WorldCondition(ConditionNode):
    """A condition on the tick's world snapshot."""

    def setup(self) -> None:
        """Find the services."""
        self.services = _services(self)


class _TaskCondition(_WorldCondition):
    """A condition about the task named by port ``task``."""

    provided_ports = (InputPort("task", str, description=_TASK),)

    def setup(self) -> None:
        """Also find the task port."""
        super().setup()
        self.task_port = required_port(self, "task")


class IsHumanDoingNode(_TaskCondition):
    """SUCCESS while a worker holds a claim on the task (``/costbt/human/intention``)."""

    node_id = "IsHumanDoing"

    def tick(self) -> bool:
        """A claim by someone other than the robot."""
        agent = self.services.world.task_claims.get(_text(self.task_port.get()))
        return agent is not None and agent != ROBOT_ID


class IsTaskDoneNode(_TaskCondition):
    """SUCCESS once someone finished the task."""

    node_id = "IsTaskDone"

    def tick(self) -> bool:
        """The task is in ``tasks_done``."""
        return _text(self.task_port.get()) in self.services.world.tasks_done


class IsHumanPresentNode(_WorldCondition):
    """SUCCESS while the last presence message (``/costbt/human/present``) said true."""

    node_id = "IsHumanPresent"

    def tick(self) -> bool:
        """``human_present`` is true."""
        return self.services.world.human_present is True


def _text(value: Any) -> str:
    return value if isinstance(value, str) else str(value)


#: The ros2 backend's node types, written with the public API.
NODE_TYPES: tuple[type[TreeNode], ...] = (
    PickAndPlaceNode,
    MoveToNode,
    PickNode,
    PlaceNode,
    IsHumanDoingNode,
    IsTaskDoneNode,
    IsHumanPresentNode,
)
#: Leaf type ID → node class.
LEAVES: dict[str, type[TreeNode]] = {cls.node_id or cls.__name__: cls for cls in NODE_TYPES}
