"""What a run achieved, computed from its trace (and the document's tasks): :func:`run_metrics`.

Definitions (all times in the backend's seconds, distances in metres):

* **makespan**: the time of the last ``done`` task event (None when no task was finished).
* **worker ergonomic load**: the sum, over the tasks a worker (any agent but the robot) finished,
  of the task's WISHA lifting index LI = w / (u · a · l), the object's weight over its adjusted
  weight limit (SPEC.md §5's tables, :mod:`costbt_dsl.cost.wisha`), with the worker's landmarks
  from the last ``blackboard`` event that has ``human_landmarks`` (else SPEC.md's defaults).
  It needs the document's tasks (weights, heights, frequencies); the trace's E terms cannot give
  it because they are normalized per tick. Without the document it is None.
* **travel**: each agent's path length, the sum of the distances between its consecutive
  positions (``agent`` events; without them the blackboard's ``robot_position`` and
  ``human_position``, see :meth:`~costbt_dsl.plot.trace_model.Trace.paths`).
* **idle time**: the time in the agent's window with no task started and not yet finished or
  abandoned. The window ends at the makespan (the end of the trace when nothing was finished);
  it begins at 0 for the robot and, for a worker, when the worker is first present
  (``human_present``; 0 when the trace does not say).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from costbt_dsl.cost.tables import WishaTables, wisha_tables
from costbt_dsl.cost.wisha import DEFAULT_LANDMARKS, Landmarks, limit_reduction, twist_factor, unadjusted_limit
from costbt_dsl.cost.world import CostInputError, parse_landmarks
from costbt_dsl.ir.tasks import Task
from costbt_dsl.plot.trace_model import ROBOT, Trace, WorkInterval

__all__ = ["RunMetrics", "lifting_index", "run_metrics"]


@dataclass(frozen=True)
class RunMetrics:
    """The figures of one run (see the module docstring for their definitions).

    Attributes:
        makespan: time of the last finished task, or None.
        robot_tasks: tasks the robot finished, in order.
        worker_tasks: tasks any worker finished, in order.
        ergonomic_load: sum of the lifting indices of ``worker_tasks``; None without the document.
        travel: agent id → path length.
        idle: agent id → idle time.
        intervals: who worked on what when.
    """

    makespan: float | None
    robot_tasks: tuple[str, ...]
    worker_tasks: tuple[str, ...]
    ergonomic_load: float | None
    travel: Mapping[str, float]
    idle: Mapping[str, float]
    intervals: tuple[WorkInterval, ...] = field(default=())

    @property
    def robot_travel(self) -> float:
        """The robot's path length."""
        return _robots(self.travel)

    @property
    def worker_travel(self) -> float:
        """The workers' path lengths, summed."""
        return _workers(self.travel)

    @property
    def robot_idle(self) -> float:
        """The robot's idle time."""
        return _robots(self.idle)

    @property
    def worker_idle(self) -> float:
        """The workers' idle times, summed."""
        return _workers(self.idle)


def _robots(by_agent: Mapping[str, float]) -> float:
    """The robot's figure of a per-agent table (0 when it has none)."""
    return by_agent.get(ROBOT, 0.0)


def _workers(by_agent: Mapping[str, float]) -> float:
    """The sum of the workers' figures (every agent but the robot) of a per-agent table."""
    return sum(v for k, v in by_agent.items() if k != ROBOT)


def lifting_index(task: Task, landmarks: Landmarks, tables: WishaTables) -> float:
    """WISHA's lifting index of ``task`` for a worker with ``landmarks``: w / (u · a · l); inf when the limit is 0."""
    limit = (
        unadjusted_limit(task.position[2], task.horizontal, landmarks, tables)
        * twist_factor(task.twist, tables)
        * limit_reduction(task.lifts_per_minute, task.hours_per_day, tables)
    )
    return task.weight / limit if limit > 0 else math.inf


def _path_length(points: Sequence[tuple[float, tuple[float, float, float]]]) -> float:
    return sum(math.dist(a[1], b[1]) for a, b in zip(points, points[1:], strict=False))


def _busy(intervals: Sequence[WorkInterval], begin: float, end: float) -> float:
    """Length of the union of the intervals clipped to [begin, end]."""
    spans = sorted(
        (max(w.start, begin), min(w.end if w.end is not None else end, end))
        for w in intervals
        if (w.end if w.end is not None else end) > begin and w.start < end
    )
    total = 0.0
    cur_a: float | None = None
    cur_b = 0.0
    for a, b in spans:
        if cur_a is None or a > cur_b:
            if cur_a is not None:
                total += cur_b - cur_a
            cur_a, cur_b = a, b
        else:
            cur_b = max(cur_b, b)
    if cur_a is not None:
        total += cur_b - cur_a
    return total


def _landmarks(trace: Trace) -> Landmarks:
    for w in reversed(trace.world):
        if w.human_landmarks is not None:
            try:
                return parse_landmarks(w.human_landmarks, DEFAULT_LANDMARKS)
            except CostInputError:
                return DEFAULT_LANDMARKS
    return DEFAULT_LANDMARKS


def run_metrics(trace: Trace, tasks: Sequence[Task] | None = None, tables: WishaTables | None = None) -> RunMetrics:
    """The metrics of the run recorded in ``trace``.

    Args:
        trace: the parsed trace.
        tasks: the document's tasks (for the ergonomic load); None leaves the load None.
        tables: WISHA tables; the shipped ones by default.
    """
    intervals = trace.intervals()
    done = [w for w in intervals if w.outcome == "done"]
    makespan = max((w.end for w in done if w.end is not None), default=None)
    robot_tasks = tuple(w.task for w in done if w.agent == ROBOT)
    worker_tasks = tuple(w.task for w in done if w.agent != ROBOT)
    load: float | None = None
    if tasks is not None:
        by_id = {t.id: t for t in tasks}
        marks = _landmarks(trace)
        wisha = tables if tables is not None else wisha_tables()
        load = sum(lifting_index(by_id[t], marks, wisha) for t in worker_tasks if t in by_id)
    paths = trace.paths()
    agents = list(dict.fromkeys([*trace.agent_ids(), *paths]))
    travel = {a: _path_length(paths.get(a, [])) for a in agents}
    end = makespan if makespan is not None else trace.end_time
    presence = trace.presence_start()
    idle: dict[str, float] = {}
    for a in agents:
        begin = 0.0 if a == ROBOT or presence is None else min(presence, end)
        mine = [w for w in intervals if w.agent == a]
        idle[a] = max(0.0, (end - begin) - _busy(mine, begin, end))
    return RunMetrics(makespan, robot_tasks, worker_tasks, load, travel, idle, tuple(intervals))
