"""An action server and client over plain DDS, as rcl_action lays an action out.

An action's structs come as an :class:`ActionIdl` (:data:`EXECUTE_TASK`, :data:`FIBONACCI`); what
the server does with a goal is a :data:`Behaviour`. The default, :func:`execute_task`, follows the
ExecuteTask goal, so a test chooses it by what it sends:

* ``task_id == "reject"``: the goal is rejected;
* ``action_type == "Fail"``: feedback, then ABORTED with ``message = "failed <task_id>"``;
* ``action_type == "Hold"``: feedback, then it waits for a cancel (CANCELED, ``"canceled <task_id>"``)
  for at most :data:`HOLD` seconds (then ABORTED);
* anything else: feedback (progress 0.5, phase ``"working"``), then SUCCEEDED with ``message`` =
  ``"done <task_id> <action_type>"`` followed by `` key=value`` per parameter, so a test sees what
  the server decoded.

:func:`fibonacci` answers ``order`` numbers with one feedback per number (a negative order is
rejected, an order above 46 aborts: it would overflow int32). Every state change republishes the
status array (transient local, so a late reader gets it).
"""

from __future__ import annotations

import secrets
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from . import idl
from .dds import DEFAULT, STATUS, WAIT, ActionTopics, Peer, topic, wait_for
from .service import Reply, ServiceClient, ServiceServer

#: Seconds a held goal waits for its cancel before it aborts.
HOLD = 30.0
#: Ended goals a server remembers (for late get_result requests and the status array); oldest go first.
KEEP_ENDED = 256
_TERMINAL = (idl.STATUS_SUCCEEDED, idl.STATUS_CANCELED, idl.STATUS_ABORTED)


@dataclass(frozen=True)
class ActionIdl:
    """The structs of one action type (rosidl's derived types, header members flat)."""

    goal: type
    result: type
    feedback: type
    send_goal_request: type
    send_goal_response: type
    get_result_request: type
    get_result_response: type
    feedback_message: type


EXECUTE_TASK = ActionIdl(
    idl.ExecuteTaskGoal,
    idl.ExecuteTaskResult,
    idl.ExecuteTaskFeedback,
    idl.SendGoalRequest,
    idl.SendGoalResponse,
    idl.GetResultRequest,
    idl.GetResultResponse,
    idl.FeedbackMessage,
)
FIBONACCI = ActionIdl(
    idl.FibonacciGoal,
    idl.FibonacciResult,
    idl.FibonacciFeedback,
    idl.FibonacciSendGoalRequest,
    idl.FibonacciSendGoalResponse,
    idl.FibonacciGetResultRequest,
    idl.FibonacciGetResultResponse,
    idl.FibonacciFeedbackMessage,
)


@dataclass
class Goal:
    """A goal the server accepted: id, request, state, and the get_result requests waiting for it."""

    goal_id: bytes
    goal: Any
    stamp: idl.Time
    result: Any
    status: int = idl.STATUS_ACCEPTED
    waiting: list[Reply] = field(default_factory=list)
    cancel: threading.Event = field(default_factory=threading.Event)


@dataclass(frozen=True)
class Behaviour:
    """What a server does: ``accept(goal)``, and ``run(goal, feedback, cancel) -> (status, result)``.

    ``run`` is called on the goal's own thread; ``feedback(message)`` publishes a feedback message,
    ``cancel`` is set when a cancel request was accepted for the goal.
    """

    accept: Callable[[Any], bool]
    run: Callable[[Any, Callable[[Any], None], threading.Event], tuple[int, Any]]


def _execute_task_run(goal: Any, feedback: Callable[[Any], None], cancel: threading.Event) -> tuple[int, Any]:
    feedback(idl.ExecuteTaskFeedback(progress=0.5, phase="working"))
    task, kind = goal.task_id, goal.action_type
    if kind == "Hold":
        if cancel.wait(HOLD):
            return idl.STATUS_CANCELED, idl.ExecuteTaskResult(False, f"canceled {task}")
        return idl.STATUS_ABORTED, idl.ExecuteTaskResult(False, f"never canceled {task}")
    if kind == "Fail":
        return idl.STATUS_ABORTED, idl.ExecuteTaskResult(False, f"failed {task}")
    words = [f"done {task} {kind}", *(f"{p.key}={p.value}" for p in goal.parameters)]
    return idl.STATUS_SUCCEEDED, idl.ExecuteTaskResult(True, " ".join(words))


def _fibonacci_run(goal: Any, feedback: Callable[[Any], None], cancel: threading.Event) -> tuple[int, Any]:
    if goal.order > 46:
        return idl.STATUS_ABORTED, idl.FibonacciResult()
    numbers: list[int] = []
    for _ in range(goal.order):
        if cancel.is_set():
            return idl.STATUS_CANCELED, idl.FibonacciResult(list(numbers))
        numbers.append(1 if len(numbers) < 2 else numbers[-1] + numbers[-2])
        feedback(idl.FibonacciFeedback(list(numbers)))
    return idl.STATUS_SUCCEEDED, idl.FibonacciResult(numbers)


#: ExecuteTask's test behaviour (the module docstring).
execute_task = Behaviour(lambda goal: goal.task_id != "reject", _execute_task_run)
#: Fibonacci numbers, one feedback each.
fibonacci = Behaviour(lambda goal: goal.order >= 0, _fibonacci_run)


def _now() -> idl.Time:
    ns = time.time_ns()
    return idl.Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def _uuid(goal_id: bytes) -> idl.UUID:
    return idl.UUID(uuid=list(goal_id))


def _id_of(uuid: idl.UUID) -> bytes:
    return bytes(uuid.uuid)


class ActionServer:
    """Serves action ``name`` of type ``action`` as ``behaviour`` says; :attr:`goals` holds what came."""

    def __init__(
        self, peer: Peer, name: str, action: ActionIdl = EXECUTE_TASK, behaviour: Behaviour = execute_task
    ) -> None:
        """Create the three services and the two topics."""
        names = ActionTopics(name)
        self.action = action
        self.behaviour = behaviour
        self.goals: dict[bytes, Goal] = {}
        self._lock = threading.Lock()
        self._feedback = peer.writer(topic(names.feedback), action.feedback_message, DEFAULT)
        self._status = peer.writer(topic(names.status), idl.GoalStatusArray, STATUS)
        a = action
        self._services = [
            ServiceServer(
                peer, names.service("send_goal"), a.send_goal_request, a.send_goal_response, self._on_send_goal
            ),
            ServiceServer(
                peer, names.service("get_result"), a.get_result_request, a.get_result_response, self._on_get_result
            ),
            ServiceServer(
                peer, names.service("cancel_goal"), idl.CancelGoalRequest, idl.CancelGoalResponse, self._on_cancel
            ),
        ]
        self._publish_status()

    def matched(self) -> bool:
        """Whether a client is matched on every service."""
        return all(s.matched() for s in self._services)

    def _on_send_goal(self, request: Any, reply: Reply) -> None:
        goal_id = _id_of(request.goal_id)
        accepted = goal_id not in self.goals and bool(self.behaviour.accept(request.goal))
        stamp = _now()
        if accepted:
            with self._lock:
                self.goals[goal_id] = Goal(goal_id, request.goal, stamp, self.action.result())
                ended = [gid for gid, g in self.goals.items() if g.status in _TERMINAL]
                for gid in ended[: max(0, len(ended) - KEEP_ENDED)]:
                    del self.goals[gid]
        reply(self.action.send_goal_response(accepted=accepted, stamp=stamp))
        if accepted:
            self._publish_status()
            threading.Thread(target=self._execute, args=(self.goals[goal_id],), daemon=True).start()

    def _on_get_result(self, request: Any, reply: Reply) -> None:
        with self._lock:
            goal = self.goals.get(_id_of(request.goal_id))
            if goal is not None and goal.status not in _TERMINAL:
                goal.waiting.append(reply)
                return
        if goal is None:
            reply(self.action.get_result_response(status=idl.STATUS_UNKNOWN))
        else:
            reply(self.action.get_result_response(status=goal.status, result=goal.result))

    def _on_cancel(self, request: idl.CancelGoalRequest, reply: Reply) -> None:
        wanted = _id_of(request.goal_info.goal_id)
        with self._lock:
            if any(wanted):
                targets = [self.goals[wanted]] if wanted in self.goals else []
            else:
                targets = list(self.goals.values())
            active = [g for g in targets if g.status not in _TERMINAL]
            for goal in active:
                goal.status = idl.STATUS_CANCELING
                goal.cancel.set()
        if not targets and any(wanted):
            code = idl.CANCEL_UNKNOWN_GOAL
        elif targets and not active:
            code = idl.CANCEL_TERMINATED
        else:
            code = idl.CANCEL_NONE
        infos = [idl.GoalInfo(goal_id=_uuid(g.goal_id), stamp=g.stamp) for g in active]
        reply(idl.CancelGoalResponse(return_code=code, goals_canceling=infos))
        if active:
            self._publish_status()

    def _execute(self, goal: Goal) -> None:
        with self._lock:
            if goal.status == idl.STATUS_ACCEPTED:
                goal.status = idl.STATUS_EXECUTING
        self._publish_status()
        wait_for(self._feedback.get_matched_subscriptions, WAIT)  # so the asking client sees the feedback

        def feedback(message: Any) -> None:
            self._feedback.write(self.action.feedback_message(goal_id=_uuid(goal.goal_id), feedback=message))

        status, result = self.behaviour.run(goal.goal, feedback, goal.cancel)
        self._finish(goal, status, result)

    def _finish(self, goal: Goal, status: int, result: Any) -> None:
        with self._lock:
            goal.status, goal.result = status, result
            waiting, goal.waiting = goal.waiting, []
        self._publish_status()
        for reply in waiting:
            reply(self.action.get_result_response(status=status, result=result))

    def _publish_status(self) -> None:
        with self._lock:
            entries = [
                idl.GoalStatus(goal_info=idl.GoalInfo(goal_id=_uuid(g.goal_id), stamp=g.stamp), status=g.status)
                for g in self.goals.values()
            ]
            self._status.write(idl.GoalStatusArray(status_list=entries))


@dataclass
class Outcome:
    """How a goal sent by :class:`ActionClient` went: accepted, final status, result, feedback seen."""

    accepted: bool
    status: int = idl.STATUS_UNKNOWN
    result: Any = None
    feedback: list[Any] = field(default_factory=list)


class ActionClient:
    """Sends goals of type ``action`` to action ``name`` and collects feedback, status and the result."""

    def __init__(self, peer: Peer, name: str, action: ActionIdl = EXECUTE_TASK) -> None:
        """Create the three service clients and the two subscriptions."""
        names = ActionTopics(name)
        self.action = a = action
        self._send = ServiceClient(peer, names.service("send_goal"), a.send_goal_request, a.send_goal_response)
        self._result = ServiceClient(peer, names.service("get_result"), a.get_result_request, a.get_result_response)
        self._cancel = ServiceClient(peer, names.service("cancel_goal"), idl.CancelGoalRequest, idl.CancelGoalResponse)
        self.feedback: dict[bytes, list[Any]] = {}
        self.statuses: dict[bytes, int] = {}
        self._feedback_reader = peer.reader(topic(names.feedback), a.feedback_message, DEFAULT, self._on_feedback)
        self._status_reader = peer.reader(topic(names.status), idl.GoalStatusArray, STATUS, self._on_status)

    def _on_feedback(self, reader: Any) -> None:
        for message in reader.take(N=64):
            if isinstance(message, self.action.feedback_message):
                self.feedback.setdefault(_id_of(message.goal_id), []).append(message.feedback)

    def _on_status(self, reader: Any) -> None:
        for message in reader.take(N=64):
            if isinstance(message, idl.GoalStatusArray):
                for entry in message.status_list:
                    self.statuses[_id_of(entry.goal_info.goal_id)] = entry.status

    def wait_for_server(self, timeout: float = WAIT) -> bool:
        """Whether a server matched all three services (and the feedback topic) within ``timeout``."""
        services = (self._send, self._result, self._cancel)
        return all(s.wait_for_service(timeout) for s in services) and wait_for(
            self._feedback_reader.get_matched_publications, timeout
        )

    def send_goal(self, goal: Any, timeout: float = WAIT) -> tuple[bytes, bool]:
        """Send ``goal``; its new id and whether the server accepted it."""
        goal_id = secrets.token_bytes(16)
        response = self._send.call(self.action.send_goal_request(goal_id=_uuid(goal_id), goal=goal), timeout)
        return goal_id, bool(response.accepted)

    def result(self, goal_id: bytes, timeout: float = WAIT) -> tuple[int, Any]:
        """Ask for goal ``goal_id``'s result (answered when it ends): status and result."""
        response = self._result.call(self.action.get_result_request(goal_id=_uuid(goal_id)), timeout)
        return int(response.status), response.result

    def cancel(self, goal_id: bytes, timeout: float = WAIT) -> idl.CancelGoalResponse:
        """Ask to cancel goal ``goal_id``; the server's answer."""
        return self._cancel.call(idl.CancelGoalRequest(goal_info=idl.GoalInfo(goal_id=_uuid(goal_id))), timeout)

    def run(self, goal: Any, timeout: float = WAIT) -> Outcome:
        """Send ``goal`` and, if accepted, wait for its result."""
        goal_id, accepted = self.send_goal(goal, timeout)
        if not accepted:
            return Outcome(False)
        status, result = self.result(goal_id, timeout)
        return Outcome(True, status, result, list(self.feedback.get(goal_id, [])))
