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

__all__ = ["COST_HISTORY", "TRACE_TAIL", "LiveState"]

#: ``costs`` events kept for the chart (the oldest are dropped first).
COST_HISTORY = 2000
#: Trace events kept for a page that connects late.
TRACE_TAIL = 400

ROBOT = "robot"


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
        self.cost_history: deque[dict[str, Any]] = deque(maxlen=COST_HISTORY)
        self.trace_tail: deque[dict[str, Any]] = deque(maxlen=TRACE_TAIL)
        self.pending_claims: dict[str, str] = {}

    # -- writing (the tree's thread) ---------------------------------------------------------
    def apply(self, events: Iterable[Mapping[str, Any]], seq: int = 0) -> None:
        """Fold trace events into the state, in order; ``seq`` numbers the batch (see events.py)."""
        with self._lock:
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
            self.cost_history.append({"tick": self.tick, "time": self.time, "costs": self.costs})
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
            if agent == ROBOT and self.robot_task == task:
                self.robot_task = None

    # -- claims from the page (the server's thread) ------------------------------------------
    def claim_refusal(self, task: str) -> str | None:
        """Why ``task`` cannot be claimed now (an error code of :mod:`costbt_dsl.gui.api_errors`), or None."""
        with self._lock:
            if task not in self.tasks:
                return "unknown-task"
            if self._over():
                return "run-over"
            if task in self.done:
                return "task-done"
            holder = self.claims.get(task)
            if holder is not None and holder != ROBOT:
                return "already-claimed"
            if task in self.pending_claims:
                return "already-claimed"
            if self.robot_carrying() == task:
                return "robot-holds"
            return None

    def _over(self) -> bool:
        """The run ended: an ``end`` event, or the root finished (a live session stops ticking then)."""
        return self.finished is not None or self.root in ("SUCCESS", "FAILURE")

    def note_pending(self, task: str, worker: str) -> None:
        """Remember a claim handed to the session that the trace has not shown yet."""
        with self._lock:
            self.pending_claims[task] = worker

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
                snap["cost_history"] = list(self.cost_history)
                snap["trace_tail"] = list(self.trace_tail)
            return snap
