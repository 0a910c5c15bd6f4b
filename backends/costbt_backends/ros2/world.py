"""The cell's world state from ROS 2 topics, kept current for the tree's blackboard.

Topics (:class:`WorldTopics`: each a setting, these names by default) and the QoS each is read with:

===================  =============================  ==================================  ==========================
setting              default name                   type                                QoS
===================  =============================  ==================================  ==========================
``human_present``    ``/costbt/human/present``      ``std_msgs/msg/Bool``               sensor data (best effort)
``human_pose``       ``/costbt/human/pose``         ``geometry_msgs/msg/PoseStamped``   sensor data (best effort)
``robot_pose``       ``costbt/robot/pose``          ``geometry_msgs/msg/PoseStamped``   sensor data (best effort)
``human_intention``  ``/costbt/human/intention``    ``costbt_interfaces/msg/            default (reliable, 10): a
                                                    HumanIntention``                    lost claim would mislead
===================  =============================  ==================================  ==========================

Names are resolved by the node (:meth:`~costbt_backends.ros2.node.Ros2Node.resolve_name`): the
robot's own pose is relative, so in namespace ``/robot1`` it is ``/robot1/costbt/robot/pose``
(``/costbt/robot/pose`` in the root namespace), while the cell's topics (the workers' presence,
pose and intentions, shared by every robot of a fleet) are absolute; ``-r from:=to`` remappings
and :meth:`WorldTopics.from_settings` (``extra["world_topics"]``) rename any of them.

Intentions are the workers' and the robot's own work alike (``worker_id`` ``robot``: the robot
process reports its claims, starts, releases and finished tasks there too), so ``task_claims`` and
``tasks_done`` cover everyone's work. Every accepted intention is also kept, in arrival order, as a
``task`` event (``claim``, ``start``, ``abandon`` for a release, ``done``) for the trace:
:meth:`WorldState.take` hands them over with the snapshot they led to.

A best-effort reader matches reliable and best-effort publishers alike; the intention reader needs a
reliable publisher, as a lost claim must not go unnoticed. Samples that do not decode, intentions
with an unknown code or task, poses with a coordinate that is not finite or beyond ±1e6 m (the
cost model's bound), and publishers of another type on these topics (reported by DDS as an
inconsistent topic) are ignored with a warning, never raised.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from typing import Any

from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.node import Ros2Node
from costbt_dsl.cost.world import MAX_COORDINATE_M

__all__ = [
    "HUMAN_INTENTION",
    "HUMAN_POSE",
    "HUMAN_PRESENT",
    "ROBOT_POSE",
    "PHASES",
    "Intention",
    "TaskEvent",
    "WorldSnapshot",
    "WorldState",
    "WorldTopics",
]

HUMAN_PRESENT = "/costbt/human/present"
HUMAN_POSE = "/costbt/human/pose"
HUMAN_INTENTION = "/costbt/human/intention"
#: Relative: the robot's own pose is in its node's namespace.
ROBOT_POSE = "costbt/robot/pose"

BOOL = "std_msgs/msg/Bool"
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
HUMAN_INTENTION_TYPE = "costbt_interfaces/msg/HumanIntention"


@dataclass(frozen=True)
class WorldTopics:
    """The world topics' names as written (resolved by the node that reads or publishes them)."""

    human_present: str = HUMAN_PRESENT
    human_pose: str = HUMAN_POSE
    robot_pose: str = ROBOT_POSE
    human_intention: str = HUMAN_INTENTION

    @classmethod
    def from_settings(cls, settings: Mapping[str, object] | None) -> WorldTopics:
        """The defaults with ``settings``' names (``{"robot_pose": "/amcl_pose", …}``).

        Raises:
            ValueError: an unknown setting, or a name that is not a non-empty string.
        """
        if not settings:
            return cls()
        known = [f.name for f in fields(cls)]
        changes: dict[str, str] = {}
        for key, value in settings.items():
            if key not in known:
                raise ValueError(f"unknown world topic {key!r} (known: {', '.join(known)})")
            if not isinstance(value, str) or not value:
                raise ValueError(f"world topic {key!r} must be a topic name, got {value!r}")
            changes[key] = value
        return replace(cls(), **changes)

    def resolved(self, node: Ros2Node) -> WorldTopics:
        """These names fully qualified for ``node`` (its namespace and remappings).

        Raises:
            RosNameError: a name is invalid.
        """
        return WorldTopics(*(node.resolve_name(getattr(self, f.name)) for f in fields(self)))


class Intention:
    """``HumanIntention`` codes."""

    CLAIM = 1
    RELEASE = 2
    DONE = 3
    START = 4


#: HumanIntention code → the ``phase`` of the trace's ``task`` event (SPEC §7), as the sim names it.
PHASES: dict[int, str] = {
    Intention.CLAIM: "claim",
    Intention.RELEASE: "abandon",
    Intention.DONE: "done",
    Intention.START: "start",
}


@dataclass(frozen=True)
class WorldSnapshot:
    """The world as last heard, in the blackboard's terms (SPEC §5); ``None`` where nothing came yet."""

    human_present: bool | None = None
    human_position: tuple[float, float, float] | None = None
    robot_position: tuple[float, float, float] | None = None
    task_claims: dict[str, str] = field(default_factory=dict)
    tasks_done: tuple[str, ...] = ()


@dataclass(frozen=True)
class TaskEvent:
    """One accepted intention as the trace's ``task`` event: ``task``, ``agent``, ``phase``."""

    task: str
    agent: str
    phase: str

    def fields(self) -> dict[str, str]:
        """The event's fields (``task``, ``agent``, ``phase``)."""
        return {"task": self.task, "agent": self.agent, "phase": self.phase}


class WorldState:
    """Subscribes to the world topics on ``node`` and keeps a :class:`WorldSnapshot` current.

    Args:
        node: the node to subscribe on.
        tasks: the tree's task ids; intentions about other tasks are ignored with a warning
            (``None`` accepts any task id).
        topics: the topics' names (default :class:`WorldTopics`' defaults); ``self.topics`` holds
            them resolved.
    """

    def __init__(self, node: Ros2Node, tasks: set[str] | None = None, topics: WorldTopics | None = None) -> None:
        """Subscribe to the four topics."""
        self.node = node
        self.tasks = tasks
        self.topics = t = (topics or WorldTopics()).resolved(node)
        self._lock = threading.Lock()
        self._present: bool | None = None
        self._human: tuple[float, float, float] | None = None
        self._robot: tuple[float, float, float] | None = None
        self._claims: dict[str, str] = {}
        self._done: list[str] = []
        self._events: list[TaskEvent] = []
        self._changed = threading.Condition(self._lock)
        self._version = 0
        self.subscriptions = [
            node.subscription(t.human_present, BOOL, self._on_present, ros_qos.SENSOR_DATA),
            node.subscription(t.human_pose, POSE_STAMPED, self._on_human_pose, ros_qos.SENSOR_DATA),
            node.subscription(t.robot_pose, POSE_STAMPED, self._on_robot_pose, ros_qos.SENSOR_DATA),
            # ignore_own: what this process publishes there it records itself (record_own), never
            # through a local delivery (a write racing the reader's listener deadlocked: Ros2Node.subscription)
            node.subscription(
                t.human_intention, HUMAN_INTENTION_TYPE, self._on_intention, ros_qos.DEFAULT, ignore_own=True
            ),
        ]
        for name, ros_type in (
            (t.human_present, BOOL),
            (t.human_pose, POSE_STAMPED),
            (t.robot_pose, POSE_STAMPED),
            (t.human_intention, HUMAN_INTENTION_TYPE),
        ):
            node.watch_inconsistent(name, ros_type, self._on_inconsistent)

    def snapshot(self) -> WorldSnapshot:
        """A copy of the current world state."""
        with self._lock:
            return WorldSnapshot(self._present, self._human, self._robot, dict(self._claims), tuple(self._done))

    def take(self) -> tuple[WorldSnapshot, list[TaskEvent]]:
        """The current world and the task events heard since the last :meth:`take` (which led to it)."""
        with self._lock:
            events, self._events = self._events, []
            return WorldSnapshot(self._present, self._human, self._robot, dict(self._claims), tuple(self._done)), events

    def settle(self, grace: float, timeout: float) -> None:
        """Give the world topics a chance before the first tick.

        Waits ``grace`` seconds for discovery, then up to ``timeout`` more until every topic that
        has a publisher has delivered a sample (a publisher that is silent just costs the wait).
        """
        pause = threading.Event()
        pause.wait(grace)
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if all(s.received > 0 for s in self.subscriptions if s.matched()):
                return
            pause.wait(0.005)

    def version(self) -> int:
        """A counter that grows with every accepted update."""
        with self._lock:
            return self._version

    def wait_for_update(self, after: int, timeout: float) -> int:
        """Wait up to ``timeout`` seconds for :meth:`version` to exceed ``after``; the version then."""
        with self._changed:
            self._changed.wait_for(lambda: self._version > after, timeout)
            return self._version

    def _bump(self) -> None:
        self._version += 1
        self._changed.notify_all()

    def _on_present(self, message: Any) -> None:
        with self._lock:
            self._present = bool(message.data)
            self._bump()

    def _on_human_pose(self, message: Any) -> None:
        position = self._position(self.topics.human_pose, message)
        if position is None:
            return
        with self._lock:
            self._human = position
            self._bump()

    def _on_robot_pose(self, message: Any) -> None:
        position = self._position(self.topics.robot_pose, message)
        if position is None:
            return
        with self._lock:
            self._robot = position
            self._bump()

    def record_own(self, message: Any) -> None:
        """An intention this process published: recorded as if heard (its own samples are not delivered)."""
        self._on_intention(message)

    def _on_intention(self, message: Any) -> None:
        task, worker, code = str(message.task_id), str(message.worker_id), int(message.intention)
        if self.tasks is not None and task not in self.tasks:
            self.node.warn(f"{self.topics.human_intention}: ignored an intention about unknown task {task!r}")
            return
        if not worker:
            self.node.warn(f"{self.topics.human_intention}: ignored an intention without a worker_id")
            return
        with self._lock:
            # An intention that changes nothing is no event: the same claim heard twice (published
            # here, then announced again by a robot process that applied it) is one `claim`.
            if code == Intention.CLAIM:
                if self._claims.get(task) == worker or task in self._done:
                    return
                self._claims[task] = worker
            elif code == Intention.RELEASE:
                if self._claims.get(task) != worker:
                    return
                del self._claims[task]
            elif code == Intention.DONE:
                if task in self._done:
                    return
                self._claims.pop(task, None)
                self._done.append(task)
            elif code != Intention.START:
                self.node.warn(f"{self.topics.human_intention}: ignored unknown intention code {code} for {task!r}")
                return
            self._events.append(TaskEvent(task, worker, PHASES[code]))
            self._bump()

    def _on_inconsistent(self, name: str) -> None:
        self.node.warn(f"{name}: ignored a publisher of another type than this topic's")

    def _position(self, topic: str, message: Any) -> tuple[float, float, float] | None:
        """The pose's position, or None (with a warning) when a coordinate is not finite or out of range."""
        p = message.pose.position
        position = (float(p.x), float(p.y), float(p.z))
        if all(-MAX_COORDINATE_M <= c <= MAX_COORDINATE_M for c in position):  # also false for NaN
            return position
        self.node.warn(f"{topic}: ignored a pose with a coordinate not finite or beyond ±{MAX_COORDINATE_M:g} m")
        return None
