"""A ROS 2 action server over :class:`~costbt_backends.ros2.node.Ros2Node`, as rcl_action behaves.

A goal request is accepted or rejected by ``accept(goal)`` (default: accept). An accepted goal is
executed on its own thread by ``execute(handle)``, which publishes feedback and ends the goal with
:meth:`ServerGoalHandle.succeed`, :meth:`~ServerGoalHandle.abort` or
:meth:`~ServerGoalHandle.canceled`; returning without doing so (or raising) aborts it. A cancel
request moves accepted goals to CANCELING (``accept_cancel(handle)`` may refuse) and sets
:attr:`ServerGoalHandle.cancel_requested`; the executor then ends the goal as canceled. A
``get_result`` request is answered when the goal ends (at once if it has ended; status UNKNOWN for
an id the server does not know). Every state change republishes the status array.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable
from typing import Any

from costbt_backends.ros2 import qos as ros_qos
from costbt_backends.ros2.action_common import (
    CANCEL_ERROR_GOAL_TERMINATED,
    CANCEL_ERROR_NONE,
    CANCEL_ERROR_REJECTED,
    CANCEL_ERROR_UNKNOWN_GOAL_ID,
    ActionNames,
    GoalStatus,
    stamp_now,
    stamp_ns,
    uuid_bytes,
    uuid_message,
)
from costbt_backends.ros2.cdr import encode_status_array
from costbt_backends.ros2.interfaces import CANCEL_GOAL_REQUEST, CANCEL_GOAL_RESPONSE, GOAL_STATUS_ARRAY, ActionTypes
from costbt_backends.ros2.node import Reply, Ros2Node

__all__ = ["ActionServer", "ServerGoalHandle"]

#: Ended goals kept for late get_result requests (oldest dropped first).
KEEP_ENDED_GOALS = 256


class ServerGoalHandle:
    """One goal on the server: its id, request, state, and the means to report on it."""

    def __init__(self, server: ActionServer, goal_id: bytes, goal: Any, stamp: Any) -> None:
        """Create an accepted goal (the server does this)."""
        self.goal_id = goal_id
        self.goal = goal
        self.stamp = stamp
        self.status = GoalStatus.ACCEPTED
        self.result: Any = None
        #: Set when a cancel request was accepted for this goal.
        self.cancel_requested = threading.Event()
        self._server = server
        self._waiting: list[Reply] = []

    def publish_feedback(self, feedback: Any) -> None:
        """Publish ``feedback`` (an ``<A>_Feedback`` message) for this goal."""
        self._server.publish_feedback(self, feedback)

    def succeed(self, result: Any) -> None:
        """End the goal as SUCCEEDED with ``result``."""
        self._server.finish(self, GoalStatus.SUCCEEDED, result)

    def abort(self, result: Any) -> None:
        """End the goal as ABORTED with ``result``."""
        self._server.finish(self, GoalStatus.ABORTED, result)

    def canceled(self, result: Any) -> None:
        """End the goal as CANCELED with ``result`` (after a cancel request)."""
        self._server.finish(self, GoalStatus.CANCELED, result)


class ActionServer:
    """Serves action ``name`` of type ``action`` on ``node``.

    Args:
        node: the node to serve on.
        name: the action's absolute name (``/costbt/execute_task``).
        action: the derived type names (``RosTypes.execute_task``).
        execute: runs a goal on its own thread (see the module docstring).
        accept: whether to accept a goal request (default: all).
        accept_cancel: whether to accept a cancel request for a goal (default: all).
        lease: the liveliness lease (s) offered on every writer (replies, status, feedback), so a
            client sees this process gone within it (default ``qos.SERVER_LEASE``; None: infinite).
    """

    def __init__(
        self,
        node: Ros2Node,
        name: str,
        action: ActionTypes,
        execute: Callable[[ServerGoalHandle], None],
        accept: Callable[[Any], bool] | None = None,
        accept_cancel: Callable[[ServerGoalHandle], bool] | None = None,
        lease: float | None = ros_qos.SERVER_LEASE,
    ) -> None:
        """Create the three services and two topics."""
        self.node = node
        self.action = action
        self.names = ActionNames(name)
        self._execute = execute
        self._accept = accept if accept is not None else (lambda _goal: True)
        self._accept_cancel = accept_cancel if accept_cancel is not None else (lambda _handle: True)
        self._lock = threading.Lock()
        self._status_lock = threading.Lock()  # snapshot and write together: the last write is the newest
        self._goals: OrderedDict[bytes, ServerGoalHandle] = OrderedDict()
        self._threads: list[threading.Thread] = []
        topics, services, status = ros_qos.DEFAULT, ros_qos.SERVICES, ros_qos.ACTION_STATUS
        if lease is not None:
            topics, services, status = topics.with_lease(lease), services.with_lease(lease), status.with_lease(lease)
        self._feedback = node.publisher(self.names.feedback, action.feedback_message, topics)
        self._status = node.publisher(self.names.status, GOAL_STATUS_ARRAY, status)
        names = self.names
        node.service(names.send_goal, action.send_goal_request, action.send_goal_response, self._on_send_goal, services)
        node.service(
            names.get_result, action.get_result_request, action.get_result_response, self._on_get_result, services
        )
        node.service(names.cancel_goal, CANCEL_GOAL_REQUEST, CANCEL_GOAL_RESPONSE, self._on_cancel, services)

    # --- services (on Cyclone's listener thread: quick, no waiting)

    def _on_send_goal(self, request: Any, reply: Reply) -> None:
        types = self.node.types
        goal_id = uuid_bytes(request.goal_id)
        with self._lock:
            known = goal_id in self._goals
        accepted = not known and bool(self._accept(request.goal))
        stamp = stamp_now(types)
        reply(types.message(self.action.send_goal_response, accepted=accepted, stamp=stamp))
        if not accepted:
            return
        handle = ServerGoalHandle(self, goal_id, request.goal, stamp)
        with self._lock:
            self._goals[goal_id] = handle
            self._forget_old()
        self._publish_status()
        thread = threading.Thread(target=self._run, args=(handle,), name=f"goal-{goal_id.hex()[:8]}", daemon=True)
        with self._lock:
            self._threads = [t for t in self._threads if t.is_alive()] + [thread]
        thread.start()

    def _on_get_result(self, request: Any, reply: Reply) -> None:
        goal_id = uuid_bytes(request.goal_id)
        with self._lock:
            handle = self._goals.get(goal_id)
            if handle is not None and not handle.status.terminal:
                handle._waiting.append(reply)
                return
        if handle is None:
            reply(self._result_response(GoalStatus.UNKNOWN, self.node.types.default(self.action.result)))
        else:
            reply(self._result_response(handle.status, handle.result))

    def _on_cancel(self, request: Any, reply: Reply) -> None:
        types = self.node.types
        goal_id = uuid_bytes(request.goal_info.goal_id)
        before = stamp_ns(request.goal_info.stamp)
        everything = not any(goal_id)
        with self._lock:
            if everything:
                candidates = [h for h in self._goals.values() if before == 0 or stamp_ns(h.stamp) <= before]
            else:
                target = self._goals.get(goal_id)
                candidates = [target] if target is not None else []
                if before:
                    candidates += [h for h in self._goals.values() if stamp_ns(h.stamp) <= before and h is not target]
            active = [h for h in candidates if not h.status.terminal]
        if not candidates and not everything:
            code = CANCEL_ERROR_UNKNOWN_GOAL_ID
            canceling: list[ServerGoalHandle] = []
        elif candidates and not active:
            code, canceling = CANCEL_ERROR_GOAL_TERMINATED, []
        else:
            canceling = [h for h in active if h.status == GoalStatus.CANCELING or self._accept_cancel(h)]
            code = CANCEL_ERROR_NONE if canceling or not active else CANCEL_ERROR_REJECTED
        with self._lock:
            for handle in canceling:
                if not handle.status.terminal:
                    handle.status = GoalStatus.CANCELING
                    handle.cancel_requested.set()
        infos = [
            types.message("action_msgs/msg/GoalInfo", goal_id=uuid_message(types, h.goal_id), stamp=h.stamp)
            for h in canceling
        ]
        reply(types.message(CANCEL_GOAL_RESPONSE, return_code=code, goals_canceling=infos))
        if canceling:
            self._publish_status()

    # --- goal life

    def _run(self, handle: ServerGoalHandle) -> None:
        with self._lock:
            if handle.status == GoalStatus.ACCEPTED:
                handle.status = GoalStatus.EXECUTING
        self._publish_status()
        try:
            self._execute(handle)
        except Exception as exc:  # an executor bug aborts its goal; the server goes on
            self.node.warn(f"{self.names.name}: goal {handle.goal_id.hex()} raised {type(exc).__name__}: {exc}")
        if not handle.status.terminal:
            message = "the executor returned without ending the goal"
            self.finish(handle, GoalStatus.ABORTED, self._abort_result(message))

    def _abort_result(self, message: str) -> Any:
        """The result type at its defaults (any result type), with ``message`` in a string field of that name."""
        result = self.node.types.default(self.action.result)
        if isinstance(getattr(result, "message", None), str):
            result.message = message
        return result

    def finish(self, handle: ServerGoalHandle, status: GoalStatus, result: Any) -> None:
        """End ``handle``'s goal with ``status`` and ``result``; answer waiting get_result requests.

        Raises:
            ValueError: the goal has already ended, or ``status`` is not terminal.
        """
        if not status.terminal:
            raise ValueError(f"{status.name} is not a terminal goal status")
        with self._lock:
            if handle.status.terminal:
                raise ValueError(f"goal {handle.goal_id.hex()} has already ended as {handle.status.name}")
            handle.status = status
            handle.result = result
            waiting, handle._waiting = handle._waiting, []
        self._publish_status()
        response = self._result_response(status, result)
        for reply in waiting:
            reply(response)

    def publish_feedback(self, handle: ServerGoalHandle, feedback: Any) -> None:
        """Publish ``feedback`` for ``handle``'s goal."""
        types = self.node.types
        message = types.message(
            self.action.feedback_message, goal_id=uuid_message(types, handle.goal_id), feedback=feedback
        )
        self._feedback.publish(message)

    def goals(self) -> list[ServerGoalHandle]:
        """The goals the server knows (running and recently ended), oldest first."""
        with self._lock:
            return list(self._goals.values())

    def join(self, timeout: float) -> bool:
        """Wait up to ``timeout`` seconds in all for the goal threads; whether all have ended."""
        with self._lock:
            threads = list(self._threads)
        per = timeout / max(1, len(threads))
        for thread in threads:
            thread.join(per)
        return not any(t.is_alive() for t in threads)

    def _result_response(self, status: GoalStatus, result: Any) -> Any:
        return self.node.types.message(self.action.get_result_response, status=int(status), result=result)

    def _forget_old(self) -> None:
        ended = [gid for gid, h in self._goals.items() if h.status.terminal]
        for gid in ended[: max(0, len(ended) - KEEP_ENDED_GOALS)]:
            del self._goals[gid]

    def _publish_status(self) -> None:
        with self._status_lock:
            self._publish_status_locked()

    def _publish_status_locked(self) -> None:
        with self._lock:
            entries = [(h.goal_id, int(h.stamp.sec), int(h.stamp.nanosec), int(h.status)) for h in self._goals.values()]
        # written directly: the array holds every kept goal and is republished on each state change
        self._status.publish_raw(encode_status_array(entries))
