"""A ROS 2 action client over :class:`~costbt_backends.ros2.node.Ros2Node`, as rcl_action behaves.

Everything is asynchronous with futures, so a behavior-tree leaf can poll without blocking a tick:
:meth:`ActionClient.send_goal_async` resolves to a :class:`ClientGoalHandle` once the server has
answered (accepted or not); an accepted handle asks for the result at once and
:attr:`ClientGoalHandle.result` resolves when the goal ends; :meth:`ClientGoalHandle.cancel_async`
resolves to whether the cancel was acknowledged. Feedback and status arrive on their topics and are
routed to the goal by its UUID. Nothing here waits without a timeout.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from concurrent.futures import Future
from concurrent.futures import TimeoutError as FutureTimeoutError
from dataclasses import dataclass
from typing import Any

from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.action_common import (
    CANCEL_ERROR_NONE,
    ActionNames,
    GoalStatus,
    new_goal_id,
    uuid_bytes,
    uuid_message,
)
from costbt_backends.ros2.cdr import StatusEntry, decode_status_array
from costbt_backends.ros2.interfaces import CANCEL_GOAL_REQUEST, CANCEL_GOAL_RESPONSE, GOAL_STATUS_ARRAY, ActionTypes
from costbt_backends.ros2.node import Ros2Node, ServiceUnavailable

__all__ = ["ActionClient", "ClientGoalHandle", "GoalOutcome"]


@dataclass(frozen=True)
class GoalOutcome:
    """How a goal ended: its final status and the result message."""

    status: GoalStatus
    result: Any


class ClientGoalHandle:
    """A goal sent by this client: whether it was accepted, its last known status, its result."""

    def __init__(self, client: ActionClient, goal_id: bytes, accepted: bool, stamp: Any) -> None:
        """Made by :meth:`ActionClient.send_goal_async`."""
        self.goal_id = goal_id
        self.accepted = accepted
        self.stamp = stamp
        #: The status last seen on the status topic (or from the result).
        self.status = GoalStatus.ACCEPTED if accepted else GoalStatus.UNKNOWN
        #: Resolves to the :class:`GoalOutcome` when the goal ends.
        self.result: Future[GoalOutcome] = Future()
        self._client = client

    def cancel_async(self) -> Future[bool]:
        """Ask the server to cancel this goal; the future resolves to whether it agreed to."""
        return self._client.cancel_goal_async(self.goal_id)

    def cancel(self, timeout: float) -> bool:
        """Cancel and wait up to ``timeout`` seconds for the acknowledgement; whether it came and agreed."""
        try:
            return self.cancel_async().result(timeout=timeout)
        except FutureTimeoutError:
            return False


class ActionClient:
    """A client of action ``name`` of type ``action`` on ``node``.

    Args:
        node: the node to call from.
        name: the action's absolute name (``/costbt/execute_task``).
        action: the derived type names (``RosTypes.execute_task``).
        feedback: called with ``(goal_id, feedback message)`` for this client's goals.
    """

    def __init__(
        self,
        node: Ros2Node,
        name: str,
        action: ActionTypes,
        feedback: Callable[[bytes, Any], None] | None = None,
    ) -> None:
        """Create the three service clients and the two subscriptions."""
        self.node = node
        self.action = action
        self.names = ActionNames(name)
        self._on_feedback_cb = feedback
        self._lock = threading.Lock()
        self._goals: dict[bytes, ClientGoalHandle] = {}
        self._last_status: dict[bytes, GoalStatus] = {}  # from the newest status array
        self._sent: set[bytes] = set()  # goals sent and not known to have ended (feedback may beat the answer)
        self._send_goal = node.client(self.names.send_goal, action.send_goal_request, action.send_goal_response)
        self._get_result = node.client(self.names.get_result, action.get_result_request, action.get_result_response)
        self._cancel = node.client(self.names.cancel_goal, CANCEL_GOAL_REQUEST, CANCEL_GOAL_RESPONSE)
        node.subscription(self.names.feedback, action.feedback_message, self._on_feedback, ros_qos.DEFAULT)
        node.subscription(
            self.names.status, GOAL_STATUS_ARRAY, self._on_status, ros_qos.ACTION_STATUS, decode=decode_status_array
        )

    def is_ready(self) -> bool:
        """Whether a server is matched on all three services."""
        return self._send_goal.is_ready() and self._get_result.is_ready() and self._cancel.is_ready()

    def wait_for_server(self, timeout: float, stop: threading.Event | None = None) -> bool:
        """Wait up to ``timeout`` seconds (or until ``stop`` is set) for :meth:`is_ready`."""
        services = (self._send_goal, self._get_result, self._cancel)
        return all(s.wait_for_service(timeout, stop) for s in services) and self.is_ready()

    def send_goal_async(self, goal: Any, goal_id: bytes | None = None) -> Future[ClientGoalHandle]:
        """Send ``goal`` (an ``<A>_Goal`` message); resolves to its handle once the server answers.

        ``goal_id``: the goal's UUID (16 bytes; default a fresh one), so a caller can route the
        feedback that may come before the answer. The future does not time out on its own: wait on
        it with a timeout.
        """
        types = self.node.types
        goal_id = goal_id if goal_id is not None else new_goal_id()
        request = types.message(self.action.send_goal_request, goal_id=uuid_message(types, goal_id), goal=goal)
        handle_future: Future[ClientGoalHandle] = Future()
        handle_future.set_running_or_notify_cancel()
        with self._lock:
            self._sent.add(goal_id)

        def answered(response_future: Future[Any]) -> None:
            if response_future.cancelled():
                with self._lock:
                    self._sent.discard(goal_id)
                handle_future.cancel()
                return
            response = response_future.result()
            handle = ClientGoalHandle(self, goal_id, bool(response.accepted), response.stamp)
            if not handle.accepted:
                with self._lock:
                    self._sent.discard(goal_id)
            else:
                with self._lock:  # the status array may have come before this answer
                    self._goals[goal_id] = handle
                    handle.status = self._last_status.get(goal_id, handle.status)
                self._request_result(handle)
            handle_future.set_result(handle)

        self._send_goal.call_async(request).add_done_callback(answered)
        return handle_future

    def send_goal(self, goal: Any, timeout: float) -> ClientGoalHandle:
        """Send ``goal`` and wait up to ``timeout`` seconds for the server's answer.

        Raises:
            ServiceUnavailable: no answer in time (no server, or it did not respond).
        """
        future = self.send_goal_async(goal)
        try:
            return future.result(timeout=timeout)
        except FutureTimeoutError:
            raise ServiceUnavailable(f"{self.names.name}: the goal was not answered within {timeout:g} s") from None

    def cancel_goal_async(self, goal_id: bytes) -> Future[bool]:
        """Ask to cancel goal ``goal_id``; resolves to whether the server is canceling it."""
        types = self.node.types
        info = types.message(
            "action_msgs/msg/GoalInfo",
            goal_id=uuid_message(types, goal_id),
            stamp=types.message("builtin_interfaces/msg/Time", sec=0, nanosec=0),
        )
        acknowledged: Future[bool] = Future()
        acknowledged.set_running_or_notify_cancel()

        def answered(response_future: Future[Any]) -> None:
            if response_future.cancelled():
                acknowledged.cancel()
                return
            response = response_future.result()
            ids = {uuid_bytes(g.goal_id) for g in response.goals_canceling}
            acknowledged.set_result(response.return_code == CANCEL_ERROR_NONE and goal_id in ids)

        self._cancel.call_async(types.message(CANCEL_GOAL_REQUEST, goal_info=info)).add_done_callback(answered)
        return acknowledged

    def goals(self) -> list[ClientGoalHandle]:
        """The accepted goals of this client that have not ended yet (as far as it knows)."""
        with self._lock:
            return [h for h in self._goals.values() if not h.result.done()]

    def _request_result(self, handle: ClientGoalHandle) -> None:
        types = self.node.types
        request = types.message(self.action.get_result_request, goal_id=uuid_message(types, handle.goal_id))

        def answered(response_future: Future[Any]) -> None:
            if response_future.cancelled():
                return
            response = response_future.result()
            status = GoalStatus(int(response.status))
            handle.status = status
            with self._lock:
                self._goals.pop(handle.goal_id, None)
                self._sent.discard(handle.goal_id)
            if not handle.result.done():
                handle.result.set_result(GoalOutcome(status, response.result))

        self._get_result.call_async(request).add_done_callback(answered)

    def _on_feedback(self, message: Any) -> None:
        goal_id = uuid_bytes(message.goal_id)
        with self._lock:
            mine = goal_id in self._sent
        if mine and self._on_feedback_cb is not None:
            self._on_feedback_cb(goal_id, message.feedback)

    def _on_status(self, entries: list[StatusEntry]) -> None:
        """A status array (decoded directly: it lists every goal the server keeps, and comes often)."""
        latest: dict[bytes, GoalStatus] = {}
        for goal_id, _sec, _nanosec, status in entries:
            try:
                latest[goal_id] = GoalStatus(status)
            except ValueError:
                self.node.warn(f"{self.names.status}: unknown goal status {status}")
        with self._lock:
            self._last_status = latest
            for goal_id, status in latest.items():
                handle = self._goals.get(goal_id)
                if handle is not None and not handle.result.done():
                    handle.status = status
