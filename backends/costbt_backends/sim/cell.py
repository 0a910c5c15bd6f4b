"""The simulated work cell: a mobile manipulator, workers, objects and named locations on a virtual clock.

The cell knows nothing about behavior trees: the sim leaves drive it, and so can any other program
(the ROS 2 robot process serves ExecuteTask goals with it). Its small API:

* ``Cell(scenario, tasks, human_tasks, seed)`` builds it; ``cell.sink`` receives ``task`` events
  (``sink("task", task=…, agent=…, phase=…)``, phases ``claim``/``start``/``done``/``abandon``);
  the sim's :class:`~costbt_backends.sim.leaves.SimWorld` sends the ``agent`` events of
  :meth:`agent_changes` through it too.
* ``start_action(kind, target)`` starts a robot action and returns its id; kinds: ``move`` (to a
  task's object or a named location such as ``box``), ``pick`` / ``place`` (a task id: its
  object), ``pick_and_place`` (move to the object, pick, move to ``box``, place). A new action
  replaces a running one (which then reads ``cancelled``). An action on a task that is done or
  that a worker holds fails at once.
* ``action_status(id)`` is ``running``, ``succeeded``, ``failed`` or ``cancelled``;
  ``failure(id)`` says why an action failed; ``cancel(id)`` stops it: the robot stops where it is,
  and if it was working on a task it abandons it (puts the object down where it stands).
* ``step(dt)`` moves time on by ``dt`` seconds: the robot's action and every worker progress, the
  presence schedules and intentions apply.
* ``claim(worker, task)``, ``release(worker, task)`` and ``set_present(worker, present)`` are a
  worker's own decisions (the phone, the camera); they apply at once. ``check_intention(worker, task)``
  only checks the ids.
* Read-only state: ``time``, ``robot_position``, ``robot_carrying``, ``robot_task``, ``claims``
  (task id → agent id, the robot's own task included), ``done`` (task ids in the order they were
  finished), ``human_present``, ``human_position``, ``human_landmarks`` (of the first worker
  present, in scenario order), and :meth:`agent_states`.

Motion is in the floor plane at the agent's speed (an agent keeps its height ``z``); an agent at a
target's ``x, y`` is there. Picking needs the object within ``reach`` (robot) in the floor plane
and not held by anyone else; the robot reserves the object when it starts to pick. Placing needs
the agent to carry the object and stand at the box. A worker walks to their claimed object, waits
while the robot holds it, picks, walks to the box and places. A worker who leaves the cell
abandons their current task (the object is put down where they stand) and withdraws the claims
they have not started (an ``abandon`` event each), and waits at ``enters_at``;
an idle worker walks back to ``enters_at`` (their station).

Determinism: the cell uses no wall clock and all randomness comes from ``random.Random(seed)``
(only used when the scenario's ``noise`` is > 0: pick and place times are scaled by
``max(0, 1 + gauss(0, noise))``).
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from costbt_backends.sim.scenario import ROBOT_ID, Scenario, Vec3, WorkerSpec

#: The robot action kinds of :meth:`Cell.start_action`.
ACTION_KINDS: tuple[str, ...] = ("move", "pick", "place", "pick_and_place")
RUNNING = "running"
SUCCEEDED = "succeeded"
FAILED = "failed"
CANCELLED = "cancelled"

TaskSink = Callable[..., None]


class CellError(ValueError):
    """A call the cell cannot serve: an unknown kind, task, location or worker."""


@dataclass
class _Object:
    """A task's object: where it is, who holds it, whether it is in the box."""

    home: Vec3
    position: list[float]
    holder: str | None = None
    boxed: bool = False


@dataclass
class _Phase:
    """One step of an agent's plan: ``move`` to a target, ``pick`` or ``place`` a task's object."""

    kind: str
    target: str
    remaining: float = -1.0  # for pick/place: seconds left; -1 before the phase began
    xy: tuple[float, float] | None = None  # for move: a fixed point instead of a named target


class _Agent:
    """An agent that walks or drives in the floor plane and picks and places objects."""

    def __init__(self, agent_id: str, position: Vec3, speed: float, pick_time: float, place_time: float) -> None:
        self.id = agent_id
        self.position = [position[0], position[1], position[2]]
        self.speed = speed
        self.pick_time = pick_time
        self.place_time = place_time
        self.carrying: str | None = None
        self.task: str | None = None
        self.phases: list[_Phase] = []


class _Worker(_Agent):
    """A worker: an agent with a presence schedule, intentions and landmarks."""

    def __init__(self, spec: WorkerSpec) -> None:
        super().__init__(spec.id, spec.enters_at, spec.speed, spec.pick_time, spec.place_time)
        self.spec = spec
        self.present = False
        self.override: bool | None = None
        self.queue: list[str] = []
        self.at_pending = sorted((i for i in spec.intentions if i.at is not None), key=lambda i: float(i.at or 0.0))
        self.after_pending = [i for i in spec.intentions if i.after is not None]

    def scheduled_presence(self, t: float) -> bool:
        """Whether the schedule has the worker in the cell at time ``t``."""
        for start, end in self.spec.presence:
            if start <= t + 1e-9 and (end is None or t < end - 1e-9):
                return True
        return False


class Cell:
    """The simulated cell; see the module docstring.

    Args:
        scenario: robot, workers, locations, noise.
        tasks: task id → object position (the document's, with the scenario's overrides).
        human_tasks: the tasks a worker's ``nearest-free`` policy may take.
        seed: the seed of the random generator (used for duration noise only).
    """

    def __init__(
        self,
        scenario: Scenario,
        tasks: Mapping[str, Vec3],
        human_tasks: set[str] | None = None,
        seed: int = 0,
    ) -> None:
        self.scenario = scenario
        self.time = 0.0
        self.rng = random.Random(seed)
        self.noise = scenario.noise
        self.locations = dict(scenario.locations)
        self.objects = {tid: _Object(pos, [pos[0], pos[1], pos[2]]) for tid, pos in tasks.items()}
        self.human_tasks = set(tasks) if human_tasks is None else set(human_tasks)
        r = scenario.robot
        self.robot = _Agent(ROBOT_ID, r.start, r.speed, r.pick_time, r.place_time)
        self.reach = r.reach
        self.workers = [_Worker(w) for w in scenario.workers]
        self._workers = {w.id: w for w in self.workers}
        self.claims: dict[str, str] = {}
        self.done: list[str] = []
        #: Bumped whenever ``claims`` or ``done`` change (publishers copy them only then).
        self.version = 0
        self.sink: TaskSink | None = None
        self._action_id = 0
        self._action_status = SUCCEEDED
        self._failure = ""
        self._emitted: dict[str, tuple[tuple[float, float, float], str | None]] = {}
        self._apply_presence()

    # -- events -------------------------------------------------------------------------------
    def _task_event(self, task: str, agent: str, phase: str) -> None:
        sink = self.sink
        if sink is not None:
            sink("task", task=task, agent=agent, phase=phase)

    # -- read-only state ------------------------------------------------------------------------
    @property
    def robot_position(self) -> list[float]:
        """The robot's ``[x, y, z]`` (a copy)."""
        return list(self.robot.position)

    @property
    def robot_carrying(self) -> str | None:
        """The task whose object the robot holds, or None."""
        return self.robot.carrying

    @property
    def robot_task(self) -> str | None:
        """The task the robot works on (started, not done nor abandoned), or None."""
        return self.robot.task

    def _first_present(self) -> _Worker | None:
        for w in self.workers:
            if w.present:
                return w
        return None

    @property
    def human_present(self) -> bool:
        """Whether any worker is in the cell."""
        return self._first_present() is not None

    @property
    def human_position(self) -> list[float] | None:
        """The first present worker's ``[x, y, z]``, or None when nobody is in the cell."""
        w = self._first_present()
        return list(w.position) if w is not None else None

    @property
    def human_landmarks(self) -> dict[str, float] | None:
        """The first present worker's shoulder, waist and knee heights, or None."""
        w = self._first_present()
        if w is None:
            return None
        s, wa, k = w.spec.landmarks
        return {"shoulder": s, "waist": wa, "knee": k}

    def worker_ids(self) -> list[str]:
        """The workers' ids, in scenario order."""
        return [w.id for w in self.workers]

    def object_position(self, task: str) -> list[float]:
        """Where a task's object is now."""
        return list(self._object(task).position)

    def agent_states(self) -> list[tuple[str, list[float], str | None]]:
        """``(agent id, [x, y, z], carrying)`` of the robot, then of every worker."""
        out = [(ROBOT_ID, list(self.robot.position), self.robot.carrying)]
        out.extend((w.id, list(w.position), w.carrying) for w in self.workers)
        return out

    def agent_changes(self) -> list[dict[str, Any]]:
        """The ``agent`` events due now: every agent whose rounded position or carrying changed.

        Positions are rounded to 1 mm (stable bytes); the first call reports every agent.
        """
        out: list[dict[str, Any]] = []
        for agent in (self.robot, *self.workers):
            p = agent.position
            pos = (round(p[0], 3) + 0.0, round(p[1], 3) + 0.0, round(p[2], 3) + 0.0)
            state = (pos, agent.carrying)
            if self._emitted.get(agent.id) != state:
                self._emitted[agent.id] = state
                out.append({"agent": agent.id, "position": list(pos), "carrying": agent.carrying})
        return out

    # -- lookups ------------------------------------------------------------------------------
    def _object(self, task: str) -> _Object:
        obj = self.objects.get(task)
        if obj is None:
            raise CellError(f"unknown task '{task}' (known: {', '.join(self.objects) or 'none'})")
        return obj

    def _worker(self, worker: str) -> _Worker:
        w = self._workers.get(worker)
        if w is None:
            raise CellError(f"unknown worker '{worker}' (known: {', '.join(self._workers) or 'none'})")
        return w

    def _target_xy(self, target: str) -> tuple[float, float]:
        obj = self.objects.get(target)
        if obj is not None:
            return obj.position[0], obj.position[1]
        loc = self.locations.get(target)
        if loc is None:
            known = ", ".join([*self.objects, *self.locations])
            raise CellError(f"unknown target '{target}' (a task id or a named location: {known})")
        return loc[0], loc[1]

    def _duration(self, base: float) -> float:
        if self.noise <= 0.0:
            return base
        return base * max(0.0, 1.0 + self.rng.gauss(0.0, self.noise))

    # -- the robot's actions ------------------------------------------------------------------
    def start_action(self, kind: str, target: str) -> int:
        """Start a robot action (see the module docstring); returns its id.

        Raises:
            CellError: unknown kind, task or location.
        """
        if kind not in ACTION_KINDS:
            raise CellError(f"unknown action kind '{kind}' (use {', '.join(ACTION_KINDS)})")
        if kind == "move":
            self._target_xy(target)
        else:
            self._object(target)
        robot = self.robot
        if self._action_status == RUNNING:
            self._action_status = CANCELLED
        robot.phases = []
        self._action_id += 1
        self._action_status = RUNNING
        self._failure = ""
        task = target if target in self.objects else robot.carrying
        if task is not None and task != robot.task:
            if robot.task is not None:
                self._robot_abandon()
            if task in self.done:
                self._fail(f"task '{task}' is already done")
                return self._action_id
            holder = self.claims.get(task)
            if holder is not None and holder != ROBOT_ID:
                self._fail(f"task '{task}' is held by '{holder}'")
                return self._action_id
            robot.task = task
            if self.claims.get(task) is None:
                self.claims[task] = ROBOT_ID
                self.version += 1
                self._task_event(task, ROBOT_ID, "claim")
            self._task_event(task, ROBOT_ID, "start")
        if kind == "move":
            robot.phases = [_Phase("move", target)]
        elif kind == "pick":
            robot.phases = [_Phase("pick", target)]
        elif kind == "place":
            robot.phases = [_Phase("place", target)]
        else:
            robot.phases = [
                _Phase("move", target),
                _Phase("pick", target),
                _Phase("move", "box"),
                _Phase("place", target),
            ]
        self._advance(robot, 0.0)
        return self._action_id

    def action_status(self, action_id: int) -> str:
        """``running``, ``succeeded``, ``failed`` or ``cancelled`` (a later action replaced it)."""
        if action_id != self._action_id:
            return CANCELLED
        return self._action_status

    def failure(self, action_id: int) -> str:
        """Why the action failed ("" when it did not)."""
        return self._failure if action_id == self._action_id and self._action_status == FAILED else ""

    def cancel(self, action_id: int) -> None:
        """Stop the action: the robot stops where it is and abandons its task, if it has one."""
        if action_id != self._action_id:
            return
        if self._action_status == RUNNING:
            self._action_status = CANCELLED
        self.robot.phases = []
        if self.robot.task is not None:
            self._robot_abandon()

    def _robot_abandon(self) -> None:
        robot = self.robot
        task = robot.task
        assert task is not None
        self._put_down(robot)
        obj = self.objects[task]
        if obj.holder == ROBOT_ID:
            obj.holder = None
        robot.task = None
        if self.claims.get(task) == ROBOT_ID:
            del self.claims[task]
            self.version += 1
        self._task_event(task, ROBOT_ID, "abandon")

    def _fail(self, why: str) -> None:
        self._action_status = FAILED
        self._failure = why
        self.robot.phases = []

    # -- workers' decisions -------------------------------------------------------------------
    def check_intention(self, worker: str, task: str | None = None) -> None:
        """Raise :class:`CellError` unless ``worker`` (and ``task``, when given) exist; changes nothing."""
        self._worker(worker)
        if task is not None:
            self._object(task)

    def claim(self, worker: str, task: str) -> bool:
        """The worker takes ``task`` (a ``task`` claim event); False when it is done or another worker's.

        Raises:
            CellError: unknown worker or task.
        """
        w = self._worker(worker)
        self._object(task)
        if task in self.done:
            return False
        holder = self.claims.get(task)
        if holder is not None and holder not in (ROBOT_ID, worker):
            return False
        if holder != worker:
            self.claims[task] = worker
            self.version += 1
            self._task_event(task, worker, "claim")
        if task not in w.queue and w.task != task:
            w.queue.append(task)
        return True

    def release(self, worker: str, task: str) -> bool:
        """The worker gives ``task`` back (a ``task`` abandon event); False when they do not hold it.

        A task in hand is put down where the worker stands, as when they leave the cell.

        Raises:
            CellError: unknown worker or task.
        """
        w = self._worker(worker)
        self._object(task)
        if task in self.done or self.claims.get(task) != worker:
            return False
        if w.task == task:
            self._worker_abandon(w)
            return True
        if task in w.queue:
            w.queue.remove(task)
        del self.claims[task]
        self.version += 1
        self._task_event(task, worker, "abandon")
        return True

    def set_present(self, worker: str, present: bool) -> None:
        """The worker enters or leaves now; from then on their presence schedule is ignored.

        Raises:
            CellError: unknown worker.
        """
        w = self._worker(worker)
        w.override = bool(present)
        self._apply_presence()

    def _apply_presence(self) -> None:
        for w in self.workers:
            want = w.override if w.override is not None else w.scheduled_presence(self.time)
            if want and not w.present:
                w.present = True
                w.position = [w.spec.enters_at[0], w.spec.enters_at[1], w.spec.enters_at[2]]
            elif not want and w.present:
                w.present = False
                if w.task is not None:
                    self._worker_abandon(w)
                for task in w.queue:  # claims not started yet are withdrawn too
                    if self.claims.get(task) == w.id:
                        del self.claims[task]
                        self.version += 1
                        self._task_event(task, w.id, "abandon")
                w.queue = []
                w.phases = []
                w.position = [w.spec.enters_at[0], w.spec.enters_at[1], w.spec.enters_at[2]]

    def _worker_abandon(self, w: _Worker) -> None:
        task = w.task
        assert task is not None
        self._put_down(w)
        obj = self.objects[task]
        if obj.holder == w.id:
            obj.holder = None
        w.task = None
        w.phases = []
        if self.claims.get(task) == w.id:
            del self.claims[task]
            self.version += 1
        self._task_event(task, w.id, "abandon")

    def _intentions(self) -> None:
        t = self.time
        for w in self.workers:
            if not w.present:
                continue
            while w.at_pending and float(w.at_pending[0].at or 0.0) <= t + 1e-9:
                self.claim(w.id, w.at_pending.pop(0).claim)
            if w.after_pending:
                keep = []
                for i in w.after_pending:
                    if i.after in self.done:
                        self.claim(w.id, i.claim)
                    else:
                        keep.append(i)
                w.after_pending = keep
            if w.task is None and (w.queue or not w.phases or w.spec.policy != "none"):
                if w.queue:
                    w.phases = []
                self._next_task(w)

    def _next_task(self, w: _Worker) -> None:
        while w.queue:
            task = w.queue.pop(0)
            if task in self.done or self.claims.get(task) != w.id:
                continue
            w.task = task
            w.phases = [_Phase("move", task), _Phase("pick", task), _Phase("move", "box"), _Phase("place", task)]
            self._task_event(task, w.id, "start")
            return
        if w.spec.policy == "nearest-free":
            best: tuple[float, str] | None = None
            for tid, obj in self.objects.items():
                if tid in self.done or tid in self.claims or tid not in self.human_tasks or obj.holder is not None:
                    continue
                d = math.dist(w.position, obj.position)
                if best is None or d < best[0]:
                    best = (d, tid)
            if best is not None:
                self.claim(w.id, best[1])
                self._next_task(w)
                return
        home = w.spec.enters_at
        if not w.phases and (w.position[0], w.position[1]) != (home[0], home[1]):
            w.phases = [_Phase("move", "station", xy=(home[0], home[1]))]

    # -- time ---------------------------------------------------------------------------------
    def step(self, dt: float) -> None:
        """Move time on by ``dt`` seconds (see the module docstring).

        Raises:
            CellError: ``dt`` is negative, infinite or NaN.
        """
        if not math.isfinite(dt):
            raise CellError(f"a time step must be a finite number of seconds, got {dt!r}")
        if dt < 0:
            raise CellError("time cannot go backwards")
        self.time += dt
        self._apply_presence()
        if self.robot.phases:
            self._advance(self.robot, dt)
        for w in self.workers:
            if w.present and w.phases:
                self._advance(w, dt)
        self._intentions()

    def _advance(self, agent: _Agent, dt: float) -> None:
        """Run ``agent``'s phases for ``dt`` seconds (a phase that ends early hands on its leftover time)."""
        is_robot = agent is self.robot
        while agent.phases:
            ph = agent.phases[0]
            if ph.kind == "move":
                tx, ty = ph.xy if ph.xy is not None else self._target_xy(ph.target)
                p = agent.position
                dx, dy = tx - p[0], ty - p[1]
                dist = math.hypot(dx, dy)
                need = dist / agent.speed
                if need <= dt:
                    p[0], p[1] = tx, ty
                    dt -= need
                    agent.phases.pop(0)
                    self._carry(agent)
                    continue
                f = agent.speed * dt / dist
                p[0] += dx * f
                p[1] += dy * f
                self._carry(agent)
                return
            if ph.remaining < 0:
                if not self._begin(agent, ph, is_robot):
                    return
            if ph.remaining <= dt:
                dt -= ph.remaining
                agent.phases.pop(0)
                self._complete(agent, ph, is_robot)
                continue
            ph.remaining -= dt
            return
        if is_robot and self._action_status == RUNNING:
            self._action_status = SUCCEEDED
        self._carry(agent)

    def _begin(self, agent: _Agent, ph: _Phase, is_robot: bool) -> bool:
        """Start a pick or place phase; False when it cannot start now (the robot fails, a worker waits)."""
        obj = self.objects[ph.target]
        if ph.kind == "pick":
            near = math.hypot(obj.position[0] - agent.position[0], obj.position[1] - agent.position[1])
            free = not obj.boxed and obj.holder in (None, agent.id)
            if is_robot and (not free or near > self.reach + 1e-9):
                why = "the object is not there" if not free else "the object is out of reach"
                self._fail(f"cannot pick '{ph.target}': {why}")
                return False
            if not is_robot and (not free or near > 1e-9):
                if obj.boxed:  # someone else boxed it: nothing left to do
                    agent.phases = []
                    agent.task = None
                elif near > 1e-9:  # walk on to where the robot put it down
                    agent.phases.insert(0, _Phase("move", ph.target))
                return False  # else wait for the robot to let go
            obj.holder = agent.id
            ph.remaining = self._duration(agent.pick_time)
            return True
        at_box = self.locations["box"]
        near = math.hypot(at_box[0] - agent.position[0], at_box[1] - agent.position[1])
        if agent.carrying != ph.target or near > self.reach + 1e-9:
            if not is_robot:
                agent.phases = []
                return False
            why = "the robot does not hold it" if agent.carrying != ph.target else "the robot is not at the box"
            self._fail(f"cannot place '{ph.target}': {why}")
            return False
        ph.remaining = self._duration(agent.place_time)
        return True

    def _complete(self, agent: _Agent, ph: _Phase, is_robot: bool) -> None:
        obj = self.objects[ph.target]
        if ph.kind == "pick":
            agent.carrying = ph.target
            self._carry(agent)
            return
        box = self.locations["box"]
        obj.position = [box[0], box[1], box[2]]
        obj.boxed = True
        obj.holder = None
        agent.carrying = None
        task = ph.target
        agent.task = None
        if task not in self.done:
            self.done.append(task)
        self.claims.pop(task, None)
        self.version += 1
        self._task_event(task, agent.id, "done")

    def _carry(self, agent: _Agent) -> None:
        if agent.carrying is not None:
            obj = self.objects[agent.carrying]
            obj.position[0], obj.position[1] = agent.position[0], agent.position[1]

    def _put_down(self, agent: _Agent) -> None:
        task = agent.carrying
        if task is None:
            return
        obj = self.objects[task]
        obj.position = [agent.position[0], agent.position[1], obj.home[2]]
        obj.holder = None
        agent.carrying = None
