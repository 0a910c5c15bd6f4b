"""Leaves for any ROS 2 interface: action, service, topic publisher and topic subscriber base classes.

Subclass one, set the class attributes, fill the hooks; the base class owns the protocol and never
blocks a tick::

    class NavigateToPose(RosActionNode):
        node_id = "NavigateToPose"
        action_type = "nav2_msgs/action/NavigateToPose"
        action_name = "navigate_to_pose"            # the default of the input port ``action_name``
        provided_ports = (InputPort("x", float), InputPort("y", float), OutputPort("error_code"))

        def set_goal(self, goal):                    # a rosbags message at the type's defaults
            goal.pose.pose.position.x = self.get_input("x")
            goal.pose.pose.position.y = self.get_input("y")
            return True                              # False: FAILURE, nothing sent

        def on_result(self, result, status):         # status: the GoalStatus it ended with
            self.set_output("error_code", int(result.error_code))
            return NodeStatus.SUCCESS if status == GoalStatus.SUCCEEDED else NodeStatus.FAILURE

=================== ====================== ==============================================================
class               kind                   hooks (and their defaults)
=================== ====================== ==============================================================
``RosActionNode``   stateful action        ``set_goal(goal) -> bool`` (True); ``on_feedback(feedback)``
                                           (RUNNING; SUCCESS/FAILURE end the node and cancel the goal);
                                           ``on_result(result, status)`` (SUCCESS when SUCCEEDED);
                                           ``on_failure(reason)`` (FAILURE)
``RosServiceNode``  stateful action        ``set_request(request) -> bool``; ``on_response(response)``
                                           (SUCCESS); ``on_failure(reason)``
``RosTopicPubNode`` synchronous action     ``set_message(message) -> bool``: SUCCESS once published
``RosTopicSubNode`` condition              ``on_message(message or None)`` (SUCCESS when there is one)
=================== ====================== ==============================================================

Each class adds the input port ``action_name`` / ``service_name`` / ``topic_name`` whose default is
the class's attribute of that name, so a tree can retarget an instance. Names are resolved against
the node's namespace (``Ros2Node.resolve_name``). Every failure that is not a hook's verdict (no
server discovered within ``server_timeout``, no answer within ``accept_timeout``, a rejection, no
result within ``result_timeout``, the server lost, a hook returning False) goes through
``on_failure(reason)`` and is reported as a ``goal`` trace event with the reason; a hook that returns
FAILURE may set ``self.reason`` to say why. Halting an action leaf cancels its goal and waits up to
``cancel_timeout`` s for the acknowledgement. A subscriber's subscription is made when the tree is
built, so messages published before the first tick count; it keeps the latest message (``max_age``
s: older ones do not count; 0: any age).

The leaves share one client per action or service name, one publisher and one subscription per
topic (:class:`RosEndpoints`, which the backend keeps in its ``Ros2Services``). Hooks run on the
tick thread; messages arrive on Cyclone's threads and are handed over under a lock.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from typing import TYPE_CHECKING, Any, ClassVar

from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.action_client import ActionClient, GoalOutcome
from costbt_backends.ros2.action_common import GoalStatus
from costbt_backends.ros2.goal_tracker import GoalTracker, Verdict, cancel_all, ended_how
from costbt_dsl import ConditionNode, InputPort, NodeStatus, StatefulActionNode, SyncActionNode, TreeNode
from costbt_dsl.runtime import status as st

if TYPE_CHECKING:
    from costbt_backends.ros2.leaves import Ros2Services
    from costbt_backends.ros2.node import Publisher, Ros2Node, ServiceClient
    from costbt_dsl.ir.catalogue import PortSpec

__all__ = [
    "LatestMessage",
    "RosActionNode",
    "RosEndpoints",
    "RosServiceNode",
    "RosTopicPubNode",
    "RosTopicSubNode",
    "as_status",
]


def as_status(value: object) -> int:
    """A hook's result as a runtime status: a NodeStatus, a runtime int, or True/False (SUCCESS/FAILURE)."""
    if value is True:
        return st.SUCCESS
    if value is False or value is None:
        return st.FAILURE
    if isinstance(value, int) and value in (st.RUNNING, st.SUCCESS, st.FAILURE):  # NodeStatus is an int
        return int(value)
    raise TypeError(f"a ROS leaf hook returned {value!r}, not RUNNING, SUCCESS or FAILURE")


def resolve(node: Ros2Node, name: str) -> str:
    """``name`` resolved against ``node``'s namespace and remappings (:meth:`Ros2Node.resolve_name`)."""
    return node.resolve_name(name)


class LatestMessage:
    """The latest message of one subscription and when it came (monotonic s), kept under a lock."""

    def __init__(self, clock: Callable[[], float] = time.monotonic) -> None:
        self._lock = threading.Lock()
        self._clock = clock
        self._message: Any = None
        self._at = 0.0
        self.count = 0

    def put(self, message: Any) -> None:
        """Keep ``message`` (Cyclone's thread)."""
        now = self._clock()
        with self._lock:
            self._message, self._at = message, now
            self.count += 1

    def get(self, max_age: float = 0.0) -> Any:
        """The latest message, or None when there is none or it is older than ``max_age`` s (0: any age)."""
        with self._lock:
            message, at = self._message, self._at
        if message is None or (max_age > 0.0 and self._clock() - at > max_age):
            return None
        return message


class FeedbackRouter:
    """An action client's feedback, handed to the trackers of the goals it belongs to."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._trackers: list[GoalTracker] = []

    def add(self, tracker: GoalTracker) -> None:
        with self._lock:
            self._trackers.append(tracker)

    def remove(self, tracker: GoalTracker) -> None:
        with self._lock:
            if tracker in self._trackers:
                self._trackers.remove(tracker)

    def __call__(self, goal_id: bytes, feedback: Any) -> None:
        with self._lock:
            trackers = list(self._trackers)
        for tracker in trackers:
            tracker.offer_feedback(goal_id, feedback)


class RosEndpoints:
    """The ROS clients, publishers and subscriptions of one run, shared by its leaves (one per name)."""

    def __init__(self, node: Ros2Node) -> None:
        self.node = node
        self._lock = threading.Lock()
        self._actions: dict[tuple[str, str], tuple[ActionClient, FeedbackRouter]] = {}
        self._services: dict[tuple[str, str], ServiceClient] = {}
        self._publishers: dict[tuple[str, str], Publisher] = {}
        self._subscriptions: dict[tuple[str, str], LatestMessage] = {}

    def resolve(self, name: str) -> str:
        """``name`` resolved against the node's namespace."""
        return resolve(self.node, name)

    def action(self, name: str, action_type: str) -> tuple[ActionClient, FeedbackRouter]:
        """The client of action ``name`` (resolved) of type ``action_type``, and its feedback router."""
        types = self.node.types.action(action_type)
        key = (self.resolve(name), types.name)
        with self._lock:
            found = self._actions.get(key)
            if found is None:
                router = FeedbackRouter()
                found = (ActionClient(self.node, key[0], types, feedback=router), router)
                self._actions[key] = found
            return found

    def service(self, name: str, service_type: str) -> ServiceClient:
        """The client of service ``name`` (resolved) of type ``service_type``."""
        types = self.node.types.service(service_type)
        key = (self.resolve(name), types.name)
        with self._lock:
            found = self._services.get(key)
            if found is None:
                found = self.node.client(key[0], types.request, types.response)
                self._services[key] = found
            return found

    def publisher(self, name: str, message_type: str, profile: ros_qos.Profile) -> Publisher:
        """The publisher of topic ``name`` (resolved); the first leaf's QoS profile is the topic's."""
        key = (self.resolve(name), self.node.types.message_name(message_type))
        with self._lock:
            found = self._publishers.get(key)
            if found is None:
                found = self.node.publisher(key[0], key[1], profile)
                self._publishers[key] = found
            return found

    def subscription(self, name: str, message_type: str, profile: ros_qos.Profile) -> LatestMessage:
        """The latest message of topic ``name`` (resolved), subscribed once with the first leaf's profile."""
        key = (self.resolve(name), self.node.types.message_name(message_type))
        with self._lock:
            found = self._subscriptions.get(key)
            if found is None:
                found = LatestMessage()
                self.node.subscription(key[0], key[1], found.put, profile, ignore_own=key in self._publishers)
                self._subscriptions[key] = found
            return found

    def action_clients(self) -> list[ActionClient]:
        """Every action client made so far."""
        with self._lock:
            return [client for client, _router in self._actions.values()]

    def cancel_all(self, bound: float) -> list[bytes]:
        """Cancel every goal still running on any action client (see ``goal_tracker.cancel_all``)."""
        missed: list[bytes] = []
        for client in self.action_clients():
            missed.extend(cancel_all(client, bound))
        return missed


def _services(node: TreeNode) -> Ros2Services:
    from costbt_backends.ros2.leaves import SERVICE, Ros2Services
    from costbt_dsl.compile.build import leaf_service

    return leaf_service(node, SERVICE, Ros2Services, "ros2")


def _with_name_port(cls: type, port_name: str) -> None:
    """Give ``cls`` the input port ``port_name`` (default: the class attribute of that name), first."""
    own: tuple[PortSpec, ...] = tuple(p for p in getattr(cls, "provided_ports", ()) if p.name != port_name)
    default = getattr(cls, port_name, "")
    port = InputPort(port_name, str, default=default or None, description=f"the ROS name (default {default!r})")
    cls.provided_ports = (port, *own)  # type: ignore[attr-defined]


class _RosLeaf(TreeNode):
    """What every ROS leaf has: the run's endpoints, its ROS name, the failure reporting."""

    #: The input port naming the ROS entity (``action_name`` …).
    name_port: ClassVar[str] = ""
    #: Why the last FAILURE happened (a hook may set it before returning FAILURE).
    reason: str = ""

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """Add the name port to the subclass's ports."""
        super().__init_subclass__(**kwargs)
        if cls.name_port:
            _with_name_port(cls, cls.name_port)

    def _ros_setup(self) -> None:
        self.services = _services(self)
        self.endpoints = self.services.endpoints()

    def _literal_name(self) -> str | None:
        """The ROS name when the tree gives it as a literal (or leaves the default), else None (a ``{key}``)."""
        port = self.ports.get(self.name_port)
        if port is None:
            return str(getattr(type(self), self.name_port, "")) or None
        if port.key is not None:
            return None
        return str(port.get()) if port.is_set else None

    def _ros_name(self) -> str:
        name = self.get_input(self.name_port, None) if self.name_port in self.ports else None
        name = name or getattr(type(self), self.name_port, "")
        if not name:
            raise self.fail(f"'{self.name}' has no {self.name_port}: set the port or the class attribute")
        return str(name)

    def on_failure(self, reason: str) -> NodeStatus | bool:
        """A failure that is not a hook's verdict (see the module docstring); default FAILURE."""
        return NodeStatus.FAILURE

    def _failure(self, reason: str) -> int:
        self.reason = reason
        return as_status(self.on_failure(reason))

    def _report(self, status: int, reason: str = "") -> int:
        if status == st.FAILURE:
            reason = reason or self.reason or "FAILURE"
            self._event("failed", reason)
            self.services.failures.record(reason)
        return status

    def _event(self, what: str, reason: str) -> None:
        events = self.ctx.events
        if events is not None:
            events("goal", node=self.path, outcome=what, reason=reason)


class RosActionNode(_RosLeaf, StatefulActionNode):
    """A ROS 2 action client leaf (see the module docstring). Set ``action_type`` and ``action_name``."""

    name_port = "action_name"
    #: The action type, e.g. ``nav2_msgs/action/NavigateToPose``.
    action_type: ClassVar[str] = ""
    #: The default action name (absolute, or relative to the node's namespace).
    action_name: ClassVar[str] = ""
    #: Seconds to wait for the server to be discovered before the goal is sent.
    server_timeout: ClassVar[float] = 5.0
    #: Seconds for the server to accept or reject the goal.
    accept_timeout: ClassVar[float] = 5.0
    #: Seconds for the result once accepted (0: no limit).
    result_timeout: ClassVar[float] = 0.0
    #: Seconds a halt waits for the cancel's acknowledgement.
    cancel_timeout: ClassVar[float] = 2.0

    tracker: GoalTracker | None = None
    _router: FeedbackRouter | None = None

    def setup(self) -> None:
        """Find the run's endpoints; with a literal name, make the client now (discovery starts before the tick)."""
        self._ros_setup()
        self.tracker = None
        name = self._literal_name()
        if name:
            self._client(name)

    def _client(self, name: str) -> tuple[ActionClient, FeedbackRouter]:
        try:
            return self.endpoints.action(name, self.action_type)
        except LookupError as exc:
            raise self.fail(f"'{self.id}': {exc}") from None

    # -- hooks ------------------------------------------------------------------------------------
    def set_goal(self, goal: Any) -> bool:
        """Fill ``goal`` (the goal message at its defaults) from the ports; False fails the node unsent."""
        return True

    def on_feedback(self, feedback: Any) -> NodeStatus | bool:
        """A feedback message: RUNNING goes on; SUCCESS or FAILURE ends the node and cancels the goal."""
        return NodeStatus.RUNNING

    def on_result(self, result: Any, status: GoalStatus) -> NodeStatus | bool:
        """The goal ended with ``status`` (SUCCEEDED, ABORTED, CANCELED); default SUCCESS when it succeeded."""
        return NodeStatus.SUCCESS if status == GoalStatus.SUCCEEDED else NodeStatus.FAILURE

    # -- the protocol -----------------------------------------------------------------------------
    def on_start(self) -> int:  # type: ignore[override]
        """Make the goal, send it when the server is there; RUNNING (or the verdict at once)."""
        self.reason = ""
        client, router = self._client(self._ros_name())
        goal = client.node.types.default(client.action.goal)
        if not self.set_goal(goal):
            reason = self.reason or f"{client.names.name}: set_goal() refused to send the goal"
            return self._report(self._failure(reason), reason)
        server_timeout, accept_timeout, result_timeout = self._goal_timeouts()
        tracker = GoalTracker(
            client,
            accept_timeout,
            server_timeout=server_timeout,
            result_timeout=result_timeout,
            judge=self._judge,
            on_failure=self._failure,
        )
        self.tracker, self._router = tracker, router
        router.add(tracker)
        return self._verdict(tracker.start(goal))

    def on_running(self) -> int:  # type: ignore[override]
        """Hand the feedback to ``on_feedback``; RUNNING until the verdict."""
        tracker = self.tracker
        if tracker is None:
            raise self.fail(f"'{self.name}' is RUNNING without a goal")
        for feedback in tracker.drain_feedback():
            status = as_status(self.on_feedback(feedback))
            if status != st.RUNNING:
                reason = self.reason or f"{tracker.name}: on_feedback() ended the goal"
                return self._verdict(tracker.end_early(status, reason))
        return self._verdict(tracker.poll())

    def on_halted(self) -> None:
        """Cancel the goal and wait up to ``cancel_timeout`` s for the acknowledgement."""
        tracker = self.tracker
        if tracker is not None:
            acknowledged = tracker.halt(self.cancel_bound())
            verdict = tracker.verdict
            self._event("canceled" if acknowledged else "cancel_unacknowledged", verdict.reason if verdict else "")
            self._forget()

    def _goal_timeouts(self) -> tuple[float, float, float]:
        """The server, accept and result timeouts of the next goal (the class attributes)."""
        return self.server_timeout, self.accept_timeout, self.result_timeout

    def cancel_bound(self) -> float:
        """Seconds a halt waits for the cancel's acknowledgement (``cancel_timeout``)."""
        return self.cancel_timeout

    def _judge(self, outcome: GoalOutcome) -> Verdict:
        self.reason = ""
        status = as_status(self.on_result(outcome.result, outcome.status))
        if status == st.RUNNING:
            raise self.fail(f"'{self.name}': on_result() returned RUNNING")
        if status == st.FAILURE and not self.reason:
            name = self.tracker.name if self.tracker is not None else self.action_name
            if outcome.status == GoalStatus.SUCCEEDED:
                self.reason = f"{name}: on_result() judged the result a failure"
            else:
                self.reason = f"{name}: the goal was {ended_how(outcome.status)} by the server"
        return Verdict(status, self.reason if status == st.FAILURE else "")

    def _verdict(self, verdict: Verdict) -> int:
        if verdict.status != st.RUNNING:
            self._forget(keep=True)
        return self._report(verdict.status, verdict.reason)

    def _forget(self, keep: bool = False) -> None:
        if self._router is not None and self.tracker is not None:
            self._router.remove(self.tracker)
        self._router = None
        if not keep:
            self.tracker = None


class RosServiceNode(_RosLeaf, StatefulActionNode):
    """A ROS 2 service client leaf (see the module docstring). Set ``service_type`` and ``service_name``."""

    name_port = "service_name"
    #: The service type, e.g. ``std_srvs/srv/Trigger``.
    service_type: ClassVar[str] = ""
    #: The default service name.
    service_name: ClassVar[str] = ""
    #: Seconds to wait for the server to be discovered before the request is sent.
    server_timeout: ClassVar[float] = 5.0
    #: Seconds for the response once sent.
    timeout: ClassVar[float] = 5.0

    _call: Future[Any] | None = None

    def setup(self) -> None:
        """Find the run's endpoints; with a literal name, make the client now."""
        self._ros_setup()
        self._client_now: ServiceClient | None = None
        name = self._literal_name()
        if name:
            self._client(name)

    def _client(self, name: str) -> ServiceClient:
        try:
            return self.endpoints.service(name, self.service_type)
        except LookupError as exc:
            raise self.fail(f"'{self.id}': {exc}") from None

    # -- hooks ------------------------------------------------------------------------------------
    def set_request(self, request: Any) -> bool:
        """Fill ``request`` (at its defaults) from the ports; False fails the node unsent."""
        return True

    def on_response(self, response: Any) -> NodeStatus | bool:
        """The response; default SUCCESS."""
        return NodeStatus.SUCCESS

    # -- the protocol -----------------------------------------------------------------------------
    def on_start(self) -> int:  # type: ignore[override]
        """Make the request; send it once the server is there; RUNNING until the response."""
        self.reason = ""
        client = self._client(self._ros_name())
        self._client_now = client
        request = self.endpoints.node.types.default(client.request_type)
        if not self.set_request(request):
            reason = self.reason or f"{client.name}: set_request() refused to send the request"
            return self._report(self._failure(reason), reason)
        self._request = request
        self._call = None
        self._started = time.monotonic()
        return self._poll()

    def on_running(self) -> int:  # type: ignore[override]
        """RUNNING until the response, the timeout or the server's loss."""
        return self._poll()

    def _poll(self) -> int:
        client = self._client_now
        assert client is not None
        now = time.monotonic()
        if self._call is None:
            if not client.is_ready():
                if now - self._started >= self.server_timeout:
                    return self._end_failure(
                        f"{client.name}: no service server was discovered within {self.server_timeout:g} s"
                    )
                return st.RUNNING
            self._call = client.call_async(self._request)
            self._sent = now
        if self._call.done():
            response = self._call.result()
            self._call = None
            self.reason = ""
            status = as_status(self.on_response(response))
            if status == st.RUNNING:
                raise self.fail(f"'{self.name}': on_response() returned RUNNING")
            reason = self.reason or f"{client.name}: on_response() judged the response a failure"
            return self._report(status, reason)
        if now - self._sent >= self.timeout:
            return self._end_failure(f"{client.name}: no response within {self.timeout:g} s")
        if not client.is_ready():
            return self._end_failure(f"{client.name}: the service server went away before responding")
        return st.RUNNING

    def _end_failure(self, reason: str) -> int:
        if self._call is not None:
            self._call.cancel()
            self._call = None
        return self._report(self._failure(reason), reason)

    def on_halted(self) -> None:
        """Forget the call (a service cannot be canceled; its late response is dropped)."""
        if self._call is not None:
            self._call.cancel()
            self._call = None


class RosTopicPubNode(_RosLeaf, SyncActionNode):
    """Publishes one message per tick (see the module docstring). Set ``topic_type`` and ``topic_name``."""

    name_port = "topic_name"
    #: The message type, e.g. ``std_msgs/msg/String``.
    topic_type: ClassVar[str] = ""
    #: The default topic name.
    topic_name: ClassVar[str] = ""
    #: The QoS profile: ``default``, ``sensor_data`` or ``transient_local``.
    qos: ClassVar[str] = "default"

    def setup(self) -> None:
        """Find the run's endpoints; with a literal name, make the publisher now (so readers match early)."""
        self._ros_setup()
        name = self._literal_name()
        if name:
            self._publisher(name)

    def _publisher(self, name: str) -> Publisher:
        try:
            return self.endpoints.publisher(name, self.topic_type, ros_qos.profile(self.qos))
        except (LookupError, ValueError) as exc:
            raise self.fail(f"'{self.id}': {exc}") from None

    def set_message(self, message: Any) -> bool:
        """Fill ``message`` (at its defaults) from the ports; False: FAILURE, nothing published."""
        return True

    def tick(self) -> NodeStatus | bool:
        """Make the message, publish it: SUCCESS."""
        self.reason = ""
        publisher = self._publisher(self._ros_name())
        message = self.endpoints.node.types.default(publisher.ros_type)
        if not self.set_message(message):
            reason = self.reason or f"{publisher.name}: set_message() refused to publish"
            return self._report(self._failure(reason), reason) == st.SUCCESS
        publisher.publish(message)
        return True


class RosTopicSubNode(_RosLeaf, ConditionNode):
    """A condition on a topic's latest message (see the module docstring). Set ``topic_type``, ``topic_name``."""

    name_port = "topic_name"
    #: The message type, e.g. ``sensor_msgs/msg/BatteryState``.
    topic_type: ClassVar[str] = ""
    #: The default topic name.
    topic_name: ClassVar[str] = ""
    #: The QoS profile: ``default``, ``sensor_data`` or ``transient_local``.
    qos: ClassVar[str] = "default"
    #: Seconds: an older message does not count (0: any age).
    max_age: ClassVar[float] = 0.0

    def setup(self) -> None:
        """Subscribe now when the name is a literal, so messages before the first tick count."""
        self._ros_setup()
        self._latest: LatestMessage | None = None
        self._latest_name = ""
        name = self._literal_name()
        if name:
            self._subscribe(name)

    def _subscribe(self, name: str) -> LatestMessage:
        if self._latest is None or self._latest_name != name:
            try:
                self._latest = self.endpoints.subscription(name, self.topic_type, ros_qos.profile(self.qos))
            except (LookupError, ValueError) as exc:
                raise self.fail(f"'{self.id}': {exc}") from None
            self._latest_name = name
        return self._latest

    def on_message(self, message: Any) -> NodeStatus | bool:
        """The latest (fresh enough) message, or None: default SUCCESS when there is one."""
        return message is not None

    def tick(self) -> NodeStatus | bool:
        """``on_message`` of the latest message."""
        latest = self._subscribe(self._ros_name())
        status = as_status(self.on_message(latest.get(self.max_age)))
        if status == st.RUNNING:
            raise self.fail(f"'{self.name}': on_message() returned RUNNING (a condition answers at once)")
        return status == st.SUCCESS
