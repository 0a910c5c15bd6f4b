"""What the page shows, folded from the trace as it is written (SPEC.md §7 events, plus ``agent``).

The server never reaches into the running tree for its state: every fact on the page comes from a
trace event, so any backend that writes the trace (sim, ros2) drives the page the same way.
:class:`LiveState` is fed on the tree's thread and read on the server's; a lock guards it.
"""

from __future__ import annotations

import threading
from collections import deque
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

__all__ = ["COST_HISTORY", "TRACE_TAIL", "CostHistory", "LiveState"]

#: Points of cost history kept for the chart of a page that connects late, spanning the whole run.
COST_HISTORY = 300
#: Trace events kept for a page that connects late.
TRACE_TAIL = 200

ROBOT = "robot"


class CostHistory:
    """At most ``limit`` cost points spanning the whole run: when full, every other point is dropped
    and only every ``stride``-th evaluation is kept from then on (the stride doubles each time).

    A page that connects late gets the run's shape at a coarser resolution, in a size that does not
    grow with the run's length; the live batches after it carry every evaluation.
    """

    def __init__(self, limit: int = COST_HISTORY) -> None:
        self.limit = max(2, limit)
        self.points: list[dict[str, Any]] = []
        self.stride = 1
        self._seen = 0

    def add(self, point: dict[str, Any]) -> None:
        """Offer one evaluation's point."""
        self._seen += 1
        if (self._seen - 1) % self.stride:
            return
        self.points.append(point)
        if len(self.points) >= self.limit:
            self.points = self.points[::2]
            self.stride *= 2

    def __len__(self) -> int:
        return len(self.points)


class LiveState:
    """The run as the page sees it.

    Args:
        tasks: the document's task ids, in document order.
        workers: the workers who may claim tasks from the page.
        tree: the main tree's ID.
        backend: the backend's name.
    """

    def __init__(self, tasks: Sequence[str], workers: Sequence[str], tree: str, backend: str) -> None:
        self.tasks = tuple(tasks)
        self.workers = tuple(workers)
        self.tree = tree
        self.backend = backend
        self._lock = threading.Lock()
        #: Bumped by every change (a batch, or an intention the page sent): a cached snapshot of an
        #: older version is stale.
        self.version = 0
        self.seq = 0
        self.tick = 0
        self.time = 0.0
        self.weights: dict[str, Any] = {}
        self.costs: dict[str, Any] = {}
        self.plan: list[str] = []
        self.plans: dict[str, list[str]] = {}
        self.claims: dict[str, str] = {}
        self.done: list[str] = []
        self.robot_task: str | None = None
        self.agents: dict[str, dict[str, Any]] = {}
        self.human_present: bool | None = None
        self.statuses: dict[str, str] = {}
        self.root: str | None = None
        self.finished: dict[str, Any] | None = None
        self.error: str | None = None
        self.cost_history = CostHistory()
        self.trace_tail: deque[dict[str, Any]] = deque(maxlen=TRACE_TAIL)
        self.pending_claims: dict[str, str] = {}
        self.pending_releases: dict[str, str] = {}
        #: The presence the page last asked for, per worker (the sim keeps it from then on).
        self.presence_set: dict[str, bool] = {}
        #: Whether the page sets presence (sim); False when it comes from sensors (ros2).
        self.presence_settable = True

    # -- writing (the tree's thread) ---------------------------------------------------------
    def apply(self, events: Iterable[Mapping[str, Any]], seq: int = 0) -> None:
        """Fold trace events into the state, in order; ``seq`` numbers the batch (see events.py)."""
        with self._lock:
            self.version += 1
            self.seq = seq
            for ev in events:
                self._apply(ev)

    def _apply(self, ev: Mapping[str, Any]) -> None:
        kind = ev.get("event")
        if "tick" in ev:
            self.tick = int(ev["tick"])
            self.time = float(ev.get("time", self.time))
        self.trace_tail.append(dict(ev))
        if kind == "costs":
            self.weights = dict(ev.get("weights") or {})
            self.costs = dict(ev.get("costs") or {})
            self.cost_history.add({"tick": self.tick, "time": self.time, "costs": self.costs})
        elif kind == "plan":
            order = [str(t) for t in ev.get("order") or []]
            self.plans[str(ev.get("path"))] = order
            self.plan = order
        elif kind == "task":
            self._task(str(ev.get("task")), str(ev.get("agent")), str(ev.get("phase")))
        elif kind == "agent":
            self.agents[str(ev.get("agent"))] = {"position": ev.get("position"), "carrying": ev.get("carrying")}
        elif kind == "status":
            self.statuses[str(ev.get("path"))] = str(ev.get("to"))
        elif kind == "root":
            self.root = str(ev.get("status"))
        elif kind == "blackboard":
            values = ev.get("values") or {}
            if "human_present" in values:
                present = values["human_present"]
                self.human_present = bool(present) if present is not None else None
        elif kind == "error":
            self.error = str(ev.get("message"))
        elif kind == "end":
            self.finished = {"ticks": ev.get("ticks"), "status": ev.get("status")}
            self.pending_claims.clear()  # nothing queued is applied after the end
            self.pending_releases.clear()

    def _task(self, task: str, agent: str, phase: str) -> None:
        if phase in ("claim", "start"):
            self.claims[task] = agent
            if self.pending_claims.get(task) == agent:
                del self.pending_claims[task]
            if agent == ROBOT and phase == "start":
                self.robot_task = task
        elif phase == "done":
            if task not in self.done:
                self.done.append(task)
            self.claims.setdefault(task, agent)
            if self.robot_task == task:
                self.robot_task = None
        elif phase == "abandon":
            if self.claims.get(task) == agent:
                del self.claims[task]
            if self.pending_releases.get(task) == agent:
                del self.pending_releases[task]
            if agent == ROBOT and self.robot_task == task:
                self.robot_task = None

    # -- intentions from the page (the server's thread) --------------------------------------
    def claim_refusal(self, task: str, worker: str) -> str | None:
        """Why ``worker`` cannot claim ``task`` now (an error code of :mod:`costbt_dsl.gui.api_errors`), or None.

        A worker must be in the cell to claim: a claim from outside would be held with nobody to do
        the task (the robot leaves it out of its plan), so it is refused (``not-present``).
        """
        with self._lock:
            common = self._task_refusal(task)
            if common is not None:
                return common
            holder = self.claims.get(task)
            if holder is not None and holder != ROBOT:
                return "already-claimed"
            if task in self.pending_claims:
                return "already-claimed"
            if self.robot_carrying() == task:
                return "robot-holds"
            if not self._present(worker):
                return "not-present"
            return None

    def release_refusal(self, task: str, worker: str) -> str | None:
        """Why ``worker`` cannot give ``task`` back now (an error code), or None."""
        with self._lock:
            common = self._task_refusal(task)
            if common is not None:
                return common
            if task in self.pending_releases:
                return "not-holder"
            if self.claims.get(task) != worker and self.pending_claims.get(task) != worker:
                return "not-holder"
            return None

    def _task_refusal(self, task: str) -> str | None:
        """What refuses any intention about ``task``: unknown, the run over, the task done (lock held)."""
        if task not in self.tasks:
            return "unknown-task"
        if self._over():
            return "run-over"
        if task in self.done:
            return "task-done"
        return None

    def presence_refusal(self) -> str | None:
        """Why presence cannot be switched now (an error code), or None."""
        with self._lock:
            return "run-over" if self._over() else None

    def worker_present(self, worker: str) -> bool:
        """Whether ``worker`` counts as in the cell (see :meth:`_present`)."""
        with self._lock:
            return self._present(worker)

    def _present(self, worker: str) -> bool:
        """Whether ``worker`` counts as in the cell.

        The presence the page last set for them (queued intentions apply in order, and the sim keeps
        a set presence from then on); else the cell's ``human_present`` (any worker in the cell) when
        that can only mean them: one worker, or presence read from sensors that do not say who.
        With several workers whose presence the page sets, one it never set counts as outside: a
        claim is refused (they switch in first) rather than held for a worker who may be away.
        """
        if worker in self.presence_set:
            return self.presence_set[worker]
        if len(self.workers) > 1 and self.presence_settable:
            return False
        return self.human_present is True

    def _over(self) -> bool:
        """The run ended: an ``end`` event, or the root finished (a live session stops ticking then)."""
        return self.finished is not None or self.root in ("SUCCESS", "FAILURE")

    def note_pending(self, task: str, worker: str) -> None:
        """Remember a claim handed to the session that the trace has not shown yet."""
        with self._lock:
            self.version += 1
            self.pending_claims[task] = worker

    def note_release(self, task: str, worker: str) -> None:
        """Remember a release handed to the session that the trace has not shown yet."""
        with self._lock:
            self.version += 1
            if self.pending_claims.get(task) == worker:
                del self.pending_claims[task]
                if self.claims.get(task) != worker:
                    return  # the claim and its release apply in one tick: nothing to wait for
            self.pending_releases[task] = worker

    def note_presence(self, worker: str, present: bool) -> None:
        """Remember the presence the page asked for ``worker``."""
        with self._lock:
            self.version += 1
            self.presence_set[worker] = present

    def robot_carrying(self) -> str | None:
        """The task whose object the robot carries (from ``agent`` events), or None."""
        robot = self.agents.get(ROBOT)
        carrying = robot.get("carrying") if robot else None
        return str(carrying) if carrying else None

    # -- reading -----------------------------------------------------------------------------
    def _task_rows(self) -> list[dict[str, Any]]:
        """One row per task: who holds it, whether it is done, whether the robot carries it."""
        carrying = self.robot_carrying()
        rows = []
        for t in self.tasks:
            holder = self.claims.get(t) or self.pending_claims.get(t)
            rows.append(
                {
                    "id": t,
                    "done": t in self.done,
                    "holder": holder,
                    "robot_holds": carrying == t,
                    "pending": t in self.pending_claims,
                    "releasing": t in self.pending_releases,
                    "cost": self.costs.get(t),
                }
            )
        return rows

    def snapshot(self, *, history: bool = True) -> dict[str, Any]:
        """A JSON-ready copy of everything the pages show.

        Args:
            history: include ``cost_history``, ``trace_tail`` and every node's ``statuses`` (the
                first message of a stream); without them the copy is small enough to send after
                every tick (the pages take statuses from the batch's ``status`` events).
        """
        with self._lock:
            snap: dict[str, Any] = {
                "tree": self.tree,
                "backend": self.backend,
                "seq": self.seq,
                "version": self.version,
                "tick": self.tick,
                "time": self.time,
                "workers": list(self.workers),
                "tasks": self._task_rows(),
                "plan": list(self.plan),
                "plans": {k: list(v) for k, v in self.plans.items()},
                "robot": {
                    "task": self.robot_task,
                    "carrying": self.robot_carrying(),
                    "position": (self.agents.get(ROBOT) or {}).get("position"),
                },
                "agents": {k: dict(v) for k, v in self.agents.items()},
                "human_present": self.human_present,
                "present": {w: self._present(w) for w in self.workers},
                "weights": dict(self.weights),
                "costs": dict(self.costs),
                "claims": dict(self.claims),
                "done": list(self.done),
                "root": self.root,
                "finished": self.finished,
                "over": self._over(),
                "error": self.error,
            }
            if history:
                snap["statuses"] = dict(self.statuses)
                snap["cost_history"] = list(self.cost_history.points)
                snap["trace_tail"] = list(self.trace_tail)
            return snap
