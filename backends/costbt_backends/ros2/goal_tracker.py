"""One action leaf's goal, as the tree sees it: RUNNING until the result, FAILURE with a reason.

A :class:`GoalTracker` turns the asynchronous :class:`~costbt_backends.ros2.action_client.ActionClient`
into what a stateful action leaf needs on every tick, never blocking a tick:

* :meth:`GoalTracker.start` sends the goal (or, with a ``server_timeout``, waits for the server to
  be discovered first, RUNNING meanwhile, and sends it once it is) and returns RUNNING;
* :meth:`GoalTracker.poll` returns RUNNING while the goal is pending or running; the ``judge``'s
  verdict on the outcome when it ends (default :func:`judge_execute_task`: SUCCESS when it
  succeeded with ``success`` true); FAILURE with a :attr:`Verdict.reason` when no server was
  discovered within ``server_timeout``, none answered within ``answer_timeout`` (unreachable), the
  goal was rejected, no result came within ``result_timeout`` (the goal is then canceled), or the
  server went away while the goal ran;
* :meth:`GoalTracker.drain_feedback` hands over the feedback received for the goal since the last
  call (it arrives on Cyclone's threads; the tick thread takes it);
* :meth:`GoalTracker.halt` cancels the goal and waits, up to a bound, for the cancel to be
  acknowledged (the only call that waits; the tree halts a leaf outside its tick budget anyway).

A failure that is not the judge's (a timeout, a rejection, the server lost) goes through
``on_failure(reason) -> status`` when one is given (a leaf may turn it into SUCCESS, as
BehaviorTree.ROS2's ``onFailure`` may); the reason stays in the verdict. Time comes from an
injected monotonic clock (transport timeouts are wall time, not tree time).
"""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from concurrent.futures import Future
from concurrent.futures import TimeoutError as FutureTimeoutError
from dataclasses import dataclass
from typing import Any

from costbt_backends.ros2.action_client import ActionClient, ClientGoalHandle, GoalOutcome
from costbt_backends.ros2.action_common import GoalStatus, new_goal_id
from costbt_dsl.runtime.status import FAILURE, RUNNING, SUCCESS

__all__ = ["GoalTracker", "Judge", "Verdict", "cancel_all", "judge_execute_task"]


@dataclass(frozen=True)
class Verdict:
    """A tick's answer: ``RUNNING``, ``SUCCESS`` or ``FAILURE`` (runtime status codes) and why."""

    status: int
    reason: str = ""


#: Turns a goal's outcome (its final status and result) into the leaf's verdict.
Judge = Callable[[GoalOutcome], Verdict]


def judge_execute_task(outcome: GoalOutcome) -> Verdict:
    """ExecuteTask's reading of an outcome: SUCCEEDED with ``success`` true is SUCCESS (with the ``message``)."""
    message = str(getattr(outcome.result, "message", ""))
    if outcome.status == GoalStatus.SUCCEEDED:
        if bool(getattr(outcome.result, "success", True)):
            return Verdict(SUCCESS, message)
        return Verdict(FAILURE, f"the robot reports failure: {message}" if message else "the robot reports failure")
    detail = f": {message}" if message else ""
    return Verdict(FAILURE, f"the goal was {ended_how(outcome.status)} by the robot{detail}")


def ended_how(status: GoalStatus) -> str:
    """``aborted``, ``canceled`` or ``ended`` for a goal's final status."""
    return {GoalStatus.ABORTED: "aborted", GoalStatus.CANCELED: "canceled"}.get(status, "ended")


class GoalTracker:
    """The goal of one leaf activation (make a new tracker per activation).

    Args:
        client: the action client.
        answer_timeout: seconds to wait for the server to accept or reject the goal.
        clock: a monotonic clock in seconds.
        server_timeout: seconds :meth:`start` may wait for the server to be discovered before the
            goal is sent (0: send at once, the answer timeout covers a missing server).
        result_timeout: seconds from acceptance to the result (0: no limit).
        judge: the verdict on the outcome (default :func:`judge_execute_task`).
        on_failure: turns a failure that is not the judge's into the status to return (default FAILURE).
    """

    def __init__(
        self,
        client: ActionClient,
        answer_timeout: float,
        clock: Callable[[], float] = time.monotonic,
        *,
        server_timeout: float = 0.0,
        result_timeout: float = 0.0,
        judge: Judge = judge_execute_task,
        on_failure: Callable[[str], int] | None = None,
    ) -> None:
        """Prepare; nothing is sent before :meth:`start`."""
        self.client = client
        self.answer_timeout = answer_timeout
        self.server_timeout = server_timeout
        self.result_timeout = result_timeout
        self._clock = clock
        self._judge_outcome = judge
        self._on_failure = on_failure
        self._started_at = 0.0
        self._sent_at = 0.0
        self._accepted_at = 0.0
        self._goal: Any = None
        self._answer: Future[ClientGoalHandle] | None = None
        self._feedback: list[Any] = []
        self._feedback_lock = threading.Lock()
        #: The id of the goal once sent.
        self.goal_id = b""
        self.handle: ClientGoalHandle | None = None
        self.verdict: Verdict | None = None

    @property
    def name(self) -> str:
        """The action's name (for reasons)."""
        return self.client.names.name

    def start(self, goal: Any) -> Verdict:
        """Send ``goal`` (once the server is there, with a ``server_timeout``); RUNNING, or the verdict at once."""
        self._started_at = self._clock()
        self._goal = goal
        if self.server_timeout <= 0.0 or self.client.is_ready():
            self._send()
        return self.poll()

    def _send(self) -> None:
        self._sent_at = self._clock()
        self.goal_id = new_goal_id()
        self._answer = self.client.send_goal_async(self._goal, goal_id=self.goal_id)

    def offer_feedback(self, goal_id: bytes, feedback: Any) -> None:
        """Keep ``feedback`` if it is this goal's (any thread)."""
        if goal_id == self.goal_id and self.verdict is None:
            with self._feedback_lock:
                self._feedback.append(feedback)

    def drain_feedback(self) -> list[Any]:
        """The feedback messages received since the last call, oldest first."""
        with self._feedback_lock:
            out, self._feedback = self._feedback, []
        return out

    def poll(self) -> Verdict:
        """The goal's state now (see the module docstring); a final verdict is kept."""
        if self.verdict is not None:
            return self.verdict
        if self._answer is None:
            if self._goal is None:
                raise RuntimeError("poll() before start()")
            if not self.client.is_ready():
                if self._clock() - self._started_at >= self.server_timeout:
                    return self._fail(f"{self.name}: no action server was discovered within {self.server_timeout:g} s")
                return Verdict(RUNNING)
            self._send()
        assert self._answer is not None
        if self.handle is None:
            if not self._answer.done():
                if self._clock() - self._sent_at >= self.answer_timeout:
                    self._answer.cancel()
                    return self._fail(f"{self.name}: no action server answered within {self.answer_timeout:g} s")
                return Verdict(RUNNING)
            self.handle = self._answer.result()
            self._accepted_at = self._clock()
            if not self.handle.accepted:
                return self._fail(f"{self.name}: the goal was rejected")
        if self.handle.result.done():
            self.verdict = self._judge_outcome(self.handle.result.result())
            return self.verdict
        if not self.client.is_ready():
            return self._fail(f"{self.name}: the action server went away while the goal ran")
        if self.result_timeout > 0.0 and self._clock() - self._accepted_at >= self.result_timeout:
            self.handle.cancel_async()  # not waited for: the tick goes on
            return self._fail(f"{self.name}: no result within {self.result_timeout:g} s (the goal was canceled)")
        return Verdict(RUNNING)

    def end_early(self, status: int, reason: str) -> Verdict:
        """End with ``status`` before the result (a feedback hook decided): the goal is canceled, not waited for."""
        if self.verdict is not None:
            return self.verdict
        if self.handle is not None and self.handle.accepted and not self.handle.result.done():
            self.handle.cancel_async()
        elif self.handle is None and self._answer is not None:
            self._answer.add_done_callback(_cancel_when_accepted)
        return self._end(status, reason)

    def halt(self, bound: float) -> bool:
        """Cancel the goal if it may be running; whether it has ended or the cancel was acknowledged in ``bound`` s."""
        if self.verdict is not None:
            return True
        if self.handle is None and self._answer is not None:
            try:
                self.handle = self._answer.result(timeout=bound)
            except FutureTimeoutError:
                self._answer.cancel()
                self._end(FAILURE, "halted before the server answered")
                return False
        if self.handle is None or not self.handle.accepted or self.handle.result.done():
            self._end(FAILURE, "halted")
            return True
        acknowledged = self.handle.cancel(timeout=bound)
        self._end(FAILURE, "halted" if acknowledged else "halted; the cancel was not acknowledged")
        return acknowledged

    def _fail(self, reason: str) -> Verdict:
        status = self._on_failure(reason) if self._on_failure is not None else FAILURE
        return self._end(status, reason)

    def _end(self, status: int, reason: str) -> Verdict:
        self.verdict = Verdict(status, reason)
        return self.verdict


def _cancel_when_accepted(answer: Future[ClientGoalHandle]) -> None:
    """Cancel a goal once its answer comes, if it was accepted (a leaf ended before the answer)."""
    if not answer.cancelled() and answer.exception() is None:
        handle = answer.result()
        if handle.accepted:
            handle.cancel_async()


def cancel_all(client: ActionClient, bound: float) -> list[bytes]:
    """Cancel every running goal of ``client`` (Ctrl-C, the end of a run) and wait up to ``bound`` s in all.

    A goal whose cancel is refused (it ended meanwhile: its result is on the way) is waited for
    until the same deadline. Returns the ids of the goals that neither acknowledged the cancel nor
    ended in time.
    """
    pending = [(h, h.cancel_async()) for h in client.goals()]
    deadline = time.monotonic() + bound
    missed: list[bytes] = []
    for handle, future in pending:
        try:
            acknowledged = future.result(timeout=max(0.0, deadline - time.monotonic()))
        except FutureTimeoutError:
            acknowledged = False
        if not acknowledged:
            try:
                handle.result.result(timeout=max(0.0, deadline - time.monotonic()))
            except FutureTimeoutError:
                missed.append(handle.goal_id)
    return missed
