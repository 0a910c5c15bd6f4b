"""One action leaf's goal, as the tree sees it: RUNNING until the result, FAILURE with a reason.

A :class:`GoalTracker` turns the asynchronous :class:`~costbt_backends.ros2.action_client.ActionClient`
into what a stateful action leaf needs on every tick, never blocking a tick:

* :meth:`GoalTracker.start` sends the goal and returns RUNNING;
* :meth:`GoalTracker.poll` returns RUNNING while the goal is pending or running; SUCCESS when it
  succeeded with ``success`` true; FAILURE with a :attr:`Verdict.reason` when no server answered
  within ``answer_timeout`` (unreachable), the goal was rejected, the server aborted or canceled it,
  the result says ``success`` false, or the server went away while the goal ran;
* :meth:`GoalTracker.halt` cancels the goal and waits, up to a bound, for the cancel to be
  acknowledged (the only call that waits; the tree halts a leaf outside its tick budget anyway).

Time comes from an injected monotonic clock (transport timeouts are wall time, not tree time).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from concurrent.futures import Future
from concurrent.futures import TimeoutError as FutureTimeoutError
from dataclasses import dataclass
from typing import Any

from costbt_backends.ros2.action_client import ActionClient, ClientGoalHandle
from costbt_backends.ros2.action_common import GoalStatus
from costbt_dsl.runtime.status import FAILURE, RUNNING, SUCCESS

__all__ = ["GoalTracker", "Verdict", "cancel_all"]


@dataclass(frozen=True)
class Verdict:
    """A tick's answer: ``RUNNING``, ``SUCCESS`` or ``FAILURE`` (runtime status codes) and why."""

    status: int
    reason: str = ""


class GoalTracker:
    """The goal of one leaf activation (make a new tracker per activation).

    Args:
        client: the action client.
        answer_timeout: seconds to wait for the server to accept or reject the goal.
        clock: a monotonic clock in seconds.
    """

    def __init__(
        self, client: ActionClient, answer_timeout: float, clock: Callable[[], float] = time.monotonic
    ) -> None:
        """Prepare; nothing is sent before :meth:`start`."""
        self.client = client
        self.answer_timeout = answer_timeout
        self._clock = clock
        self._sent_at = 0.0
        self._answer: Future[ClientGoalHandle] | None = None
        self.handle: ClientGoalHandle | None = None
        self.verdict: Verdict | None = None

    def start(self, goal: Any) -> Verdict:
        """Send ``goal``; RUNNING (or the verdict at once, if the answer is already there)."""
        self._sent_at = self._clock()
        self._answer = self.client.send_goal_async(goal)
        return self.poll()

    def poll(self) -> Verdict:
        """The goal's state now (see the module docstring); a final verdict is kept."""
        if self.verdict is not None:
            return self.verdict
        if self.handle is None:
            if self._answer is None:
                raise RuntimeError("poll() before start()")
            if not self._answer.done():
                if self._clock() - self._sent_at >= self.answer_timeout:
                    self._answer.cancel()
                    return self._end(
                        FAILURE,
                        f"{self.client.names.name}: no action server answered within {self.answer_timeout:g} s",
                    )
                return Verdict(RUNNING)
            self.handle = self._answer.result()
            if not self.handle.accepted:
                return self._end(FAILURE, f"{self.client.names.name}: the goal was rejected")
        if self.handle.result.done():
            return self._judge(self.handle.result.result())
        if not self.client.is_ready():
            return self._end(FAILURE, f"{self.client.names.name}: the action server went away while the goal ran")
        return Verdict(RUNNING)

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

    def _judge(self, outcome: Any) -> Verdict:
        message = str(getattr(outcome.result, "message", ""))
        if outcome.status == GoalStatus.SUCCEEDED:
            if bool(getattr(outcome.result, "success", True)):
                return self._end(SUCCESS, message)
            return self._end(
                FAILURE, f"the robot reports failure: {message}" if message else "the robot reports failure"
            )
        what = {GoalStatus.ABORTED: "aborted", GoalStatus.CANCELED: "canceled"}.get(outcome.status, "ended")
        detail = f": {message}" if message else ""
        return self._end(FAILURE, f"the goal was {what} by the robot{detail}")

    def _end(self, status: int, reason: str) -> Verdict:
        self.verdict = Verdict(status, reason)
        return self.verdict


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
